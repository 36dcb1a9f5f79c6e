#!/usr/bin/env bash
# Run directories and inputs received from elsewhere (docs/reliability.md "Received run
# directories"): links, FIFOs and devices where files belong, sweeps that share an out,
# sizes beyond the machine, requests a study cannot meet. Each is refused with exit 2
# naming what is wrong, and nothing outside what piezoflag wrote is touched.
set -u
exe=$1
examples=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1
cd "$work" || exit 1
fails=0
ok() { echo "ok   $1"; }
fail() { echo "FAIL $1"; [ -f stderr ] && head -c 600 stderr; fails=$((fails + 1)); }
# expect_refusal NAME PATTERN CMD...: exit 2 and PATTERN on stderr (within 60 s: a FIFO
# must not hang it).
expect_refusal() {
  local name=$1 pattern=$2
  shift 2
  timeout 60 "$@" >/dev/null 2>stderr
  local rc=$?
  if [ $rc -eq 2 ] && grep -qE -- "$pattern" stderr; then ok "$name: $(grep -oE 'error: .{0,140}' stderr | head -1)"
  else fail "$name: exit $rc"; fi
}

# A short structure run to receive.
"$exe" run "$examples/heave_cantilever_rc.toml" --out run --set run.t_end=4 -q >/dev/null 2>&1 ||
  fail "the structure run"

# .lock a link to a file of someone else's: refused, the file untouched.
echo precious >victim
cp -r run lock_link && rm -f lock_link/.lock && ln -s "$work/victim" lock_link/.lock
expect_refusal lock_link "symbolic link" "$exe" analyze lock_link
[ "$(cat victim)" = precious ] && ok "lock_link: the link's target is untouched" ||
  fail "lock_link: the target was written"

# .reserve a link: the lock holder makes no reserve through it, and leaves the link.
cp -r run reserve_link && rm -f reserve_link/.reserve && ln -s "$work/victim" reserve_link/.reserve
"$exe" analyze reserve_link >/dev/null 2>stderr
if [ "$(cat victim)" = precious ] && [ -L reserve_link/.reserve ]; then
  ok "reserve_link: analyzed, the link and its target untouched"
else fail "reserve_link: target or link changed"; fi

# FIFOs and devices where a file belongs.
mkfifo fifo.toml
expect_refusal fifo_case "not a regular file" "$exe" run fifo.toml --out fifo_run
expect_refusal fifo_sweep "not a regular file" "$exe" sweep fifo.toml
expect_refusal dev_zero_sweep "not a regular file" "$exe" sweep /dev/zero
cp -r run fifo_csv && rm fifo_csv/timeseries.csv && mkfifo fifo_csv/timeseries.csv
expect_refusal fifo_timeseries "not a regular file" "$exe" analyze fifo_csv

# A summary.json that is a FIFO is no summary: analyze reads past it, never waits on it.
cp -r run fifo_summary && rm fifo_summary/summary.json && mkfifo fifo_summary/summary.json
timeout 60 "$exe" analyze fifo_summary >/dev/null 2>stderr; rc=$?
[ $rc -ne 124 ] && [ -p fifo_summary/summary.json ] && ok "fifo_summary: exit $rc, did not wait" ||
  fail "fifo_summary: exit $rc"

# Records that disagree: a column named twice.
cp -r run dup_col && sed -i '1s/,tip_y,/,tip_x,/' dup_col/timeseries.csv
expect_refusal duplicate_column "names column 'tip_x' twice" "$exe" analyze dup_col

# A fields.h5 whose curvature has fewer rows than its times (it was read out of bounds):
# analysed without the fields, with a note naming the file.
if /usr/bin/python3 -c "import h5py" 2>/dev/null; then
  cp -r run short_fields
  /usr/bin/python3 - short_fields/fields.h5 <<'PY'
import sys, h5py
with h5py.File(sys.argv[1], "r+") as f:
    c = f["curvature"][...]
    del f["curvature"]
    f.create_dataset("curvature", data=c[: c.shape[0] // 2])
PY
  "$exe" analyze short_fields >/dev/null 2>stderr; rc=$?
  if [ $rc -eq 0 ] && grep -q "fields.h5 not usable: .*curvature is" short_fields/analysis.json; then
    ok "short_fields: exit 0, noted: $(grep -o 'fields.h5 not usable[^"]\{0,100\}' short_fields/analysis.json)"
  else fail "short_fields: exit $rc"; fi
else echo "skip short_fields: no h5py"; fi

# Requests a study cannot meet.
expect_refusal dmd_rank "exact_dmd: rank = 500" "$exe" analyze run --dmd-rank 500
expect_refusal converge_physical "not a resolution or tolerance key" \
  "$exe" converge "$examples/heave_cantilever_rc.toml" --vary circuit.beta=1,2,3
expect_refusal bench_spinup "step budget" "$exe" bench fsi --spinup 1e12
expect_refusal grid_memory "of this machine's memory" \
  "$exe" run "$examples/inverted_piezo_flag_re200.toml" --out big \
  --set fluid.x.cells=20000 --set fluid.y.cells=20000 --set fluid.x.spacing=0 \
  --set fluid.y.spacing=0
[ ! -e big ] && ok "grid_memory: no directory written" || fail "grid_memory: wrote big/"

# Sweeps: a case directory that is a link is never cleared through; a second sweep of
# other cases with the same out is refused and the first sweep's results stay.
cat >base.toml <<TOML
[run]
t_end = 0.5
sample_dt = 0.01
[flag]
n_segments = 10
[flag.heave]
amplitude = 0.01
omega = 3.0
[circuit]
alpha = 0.3
beta = 1.0
TOML
printf '[sweep]\nbase = "base.toml"\nout = "sw"\n[sweep.vary]\n"circuit.beta" = [1.0, 2.0]\n' >a.toml
printf '[sweep]\nbase = "base.toml"\nout = "sw"\n[sweep.vary]\n"circuit.beta" = [3.0]\n' >b.toml
"$exe" sweep a.toml >/dev/null 2>stderr || fail "sweep a"
cp sw/sweep.csv a_table.csv
expect_refusal second_sweep "holds another sweep" "$exe" sweep b.toml
cmp -s sw/sweep.csv a_table.csv && [ -f sw/case_0000/summary.json ] &&
  ok "second_sweep: the first sweep's table and cases are whole" || fail "second_sweep: changed"

mkdir elsewhere && echo keep >elsewhere/summary.json
"$exe" sweep a.toml --out sw_link --dry-run >/dev/null 2>&1
mkdir -p sw_link && ln -s "$work/elsewhere" sw_link/case_0000
"$exe" sweep a.toml --out sw_link >/dev/null 2>stderr; rc=$?
if [ "$(cat elsewhere/summary.json)" = keep ] && grep -q "is a symbolic link" stderr; then
  ok "linked_case_dir: exit $rc, not cleared: $(grep -o 'sweep case directory[^:]*' stderr | head -1)"
else fail "linked_case_dir: exit $rc, elsewhere/ changed"; fi

mkdir -p sw_foreign/case_0000 && echo mine >sw_foreign/case_0000/notes.txt
"$exe" sweep a.toml --out sw_foreign >/dev/null 2>stderr
[ "$(cat sw_foreign/case_0000/notes.txt 2>/dev/null)" = mine ] &&
  ok "foreign_file: a file the sweep did not write stays" || fail "foreign_file: removed"

echo "$fails failure(s)"
exit $((fails > 0))
