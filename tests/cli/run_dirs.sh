#!/usr/bin/env bash
# Run directories through the real command line: a run owns its directory (a second run,
# an analysis or a restart on it is refused, exit 2, naming the holder's pid), a finished
# run is not overwritten without --overwrite (and `run DIR/config.toml` does not write into
# DIR), --overwrite clears the earlier run's derived files, a torn last row is dropped by
# analyze, and a killed run's summary reads as interrupted.
set -u
exe=$1
examples=$(cd "$2" && pwd)
work=$(mktemp -d)
bg=
trap '[ -n "$bg" ] && kill -9 "$bg" 2>/dev/null; rm -rf "$work"' EXIT
fails=0
base="$examples/pinned_pinned_free_vibration.toml"
fail() { echo "FAIL $1"; [ -f "$work/stderr" ] && cat "$work/stderr"; fails=$((fails + 1)); }

# A finished run.
out="$work/done"
"$exe" run "$base" --out "$out" -q --set run.t_end=0.5 >/dev/null 2>"$work/stderr" || fail "first run"
cp "$out/config.toml" "$work/config.before"

# The same --out again: refused, the run untouched.
"$exe" run "$base" --out "$out" -q --set run.t_end=0.3 >/dev/null 2>"$work/stderr"
rc=$?
if [ $rc -eq 2 ] && grep -qF "already holds a run" "$work/stderr" && grep -qF -- "--overwrite" "$work/stderr" &&
   grep -qF "$out" "$work/stderr" && cmp -s "$out/config.toml" "$work/config.before" &&
   grep -q '"status": "complete"' "$out/summary.json"; then
  echo "ok   refuse_overwrite: $(head -c 160 "$work/stderr")"
else fail "refuse_overwrite: exit $rc"; fi

# `run DIR/config.toml` (its [run] out is DIR): refused too, DIR untouched.
"$exe" run "$out/config.toml" -q >/dev/null 2>"$work/stderr"
rc=$?
if [ $rc -eq 2 ] && grep -qF -- "--out" "$work/stderr" && cmp -s "$out/config.toml" "$work/config.before"; then
  echo "ok   rerun_config_in_place: $(head -c 160 "$work/stderr")"
else fail "rerun_config_in_place: exit $rc"; fi

# --overwrite: replaced; the earlier run's derived files are gone.
echo stale >"$out/analysis_dmd.csv"
echo stale >"$out/line_old.csv"
if "$exe" run "$base" --out "$out" -q --overwrite --set run.t_end=0.3 >/dev/null 2>"$work/stderr" &&
   [ ! -e "$out/analysis_dmd.csv" ] && [ ! -e "$out/line_old.csv" ] &&
   grep -q '^t_end = 0.3' "$out/config.toml" && grep -q '"status": "complete"' "$out/summary.json"; then
  echo "ok   overwrite"
else fail "overwrite"; fi

# A torn last row (a run killed while writing it): analyze drops it and says so.
printf '0.31,1.2' >>"$out/timeseries.csv"
"$exe" analyze "$out" >"$work/stdout" 2>"$work/stderr"
rc=$?
if [ $rc -eq 0 ] && grep -qF "torn last row" "$work/stdout"; then echo "ok   torn_row"
else fail "torn_row: exit $rc"; cat "$work/stdout"; fi

# Two runs on one --out at once: the second is refused naming the first one's pid, and
# so are analyze and --restart; the first's files stay its own.
out="$work/busy"
"$exe" run "$base" --out "$out" -q --set run.t_end=100000 >/dev/null 2>&1 &
bg=$!
for _ in $(seq 100); do
  grep -q "run in progress (pid $bg)" "$out/summary.json" 2>/dev/null && break
  sleep 0.1
done
cp "$out/config.toml" "$work/config.busy" 2>/dev/null
"$exe" run "$base" --out "$out" -q --overwrite --set run.t_end=0.2 >/dev/null 2>"$work/stderr"
rc=$?
if [ $rc -eq 2 ] && grep -qF "in use by pid $bg" "$work/stderr" && grep -qF "$out" "$work/stderr" &&
   cmp -s "$out/config.toml" "$work/config.busy"; then
  echo "ok   second_run_refused: $(head -c 160 "$work/stderr")"
else fail "second_run_refused: exit $rc"; fi
"$exe" analyze "$out" >/dev/null 2>"$work/stderr"
rc=$?
if [ $rc -eq 2 ] && grep -qF "in use by pid $bg" "$work/stderr"; then echo "ok   analyze_while_writing"
else fail "analyze_while_writing: exit $rc"; fi

# kill -9: the summary then reads as interrupted (analyze resolves it), not in progress.
kill -9 "$bg"
wait "$bg" 2>/dev/null
bg=
"$exe" analyze "$out" >/dev/null 2>"$work/stderr"
if grep -q '"reason": "interrupted' "$out/summary.json" && grep -q '"status": "partial"' "$out/summary.json"; then
  echo "ok   killed_reads_interrupted: $(grep '"reason"' "$out/summary.json" | head -c 160)"
else fail "killed_reads_interrupted"; cat "$out/summary.json"; fi

# A sweep case whose directory a process holds: that case fails naming the directory and
# is left alone; the other case runs.
cat >"$work/sweep.toml" <<EOS
[sweep]
base = "$examples/heave_cantilever_rc.toml"
jobs = 1
[sweep.set]
"run.t_end" = 5.0
"run.field_dt" = 0.0
"flag.n_segments" = 16
[sweep.vary]
"circuit.omega0" = [0.0, 15.0]
EOS
mkdir -p "$work/sw/case_0000"
echo keep >"$work/sw/case_0000/mine.txt"
# This shell holds the lock (no child process that could outlive the script).
exec 9>"$work/sw/case_0000/.lock"
flock -x 9
OMP_NUM_THREADS=1 "$exe" sweep "$work/sweep.toml" --out "$work/sw" >/dev/null 2>"$work/stderr" 9>&-
rc=$?
exec 9>&-
if [ $rc -ne 0 ] && grep -qF "in use by" "$work/stderr" && grep -qF "case_0000" "$work/stderr" &&
   [ -e "$work/sw/case_0000/mine.txt" ] && grep -q '"status": "complete"' "$work/sw/case_0001/summary.json"; then
  echo "ok   sweep_case_held: $(grep -F "in use by" "$work/stderr" | head -c 160)"
else fail "sweep_case_held: exit $rc"; fi

if [ $fails -ne 0 ]; then echo "$fails check(s) failed"; exit 1; fi
echo "all run-directory checks passed"
