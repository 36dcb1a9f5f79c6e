#!/usr/bin/env bash
# `piezoflag sweep` end to end on a tiny structure-only sweep (6 cases of ~1 s, 2 jobs):
# (a) the full sweep; (b) a sweep killed (kill -9, whole process group) after a few cases
# and run again: the complete cases are skipped and untouched, the rest run, and the table
# is (a)'s; (c) under mpirun -n 2 the same table again; and bad sweep files: exit 2, a
# message naming the key and the case, and no sweep directory. Tables are compared without
# their last column (wall_time). About 15 s on 2 cores.
set -u
exe=$1
examples=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
# One thread per case keeps every run bit for bit repeatable (and 2 jobs fit 2 cores).
export OMP_NUM_THREADS=1 OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fails=0
checks=0
pass() { checks=$((checks + 1)); echo "ok   $1"; }
fail() { checks=$((checks + 1)); fails=$((fails + 1)); echo "FAIL $1"; }
strip_wall_time() { # sweep.csv without its wall_time column
  python3 -c "import csv,sys; r=list(csv.reader(open(sys.argv[1]))); k=r[0].index('wall_time')
for row in r: print(','.join(row[:k]+row[k+1:]))" "$1"
}

cat >tiny.toml <<EOF
[sweep]
base = "$examples/heave_cantilever_rc.toml"
jobs = 2
[sweep.set]
"run.t_end" = 60.0
"run.field_dt" = 0.0
"flag.n_segments" = 16
[sweep.vary]
"circuit.omega0" = [0.0, 15.0]
"flag.heave.omega" = { from = 1.0, to = 4.0, count = 3, spacing = "log" }
EOF

# --- (a) the full sweep
"$exe" sweep tiny.toml --out a 2>a.err
rc=$?
rows=$(tail -n +2 a/sweep.csv 2>/dev/null | wc -l)
complete=$(awk -F, 'NR > 1 && $4 == "complete"' a/sweep.csv 2>/dev/null | wc -l)
header=$(head -1 a/sweep.csv 2>/dev/null)
if [ $rc -eq 0 ] && [ "$rows" -eq 6 ] && [ "$complete" -eq 6 ] &&
  [[ $header == case,circuit.omega0,flag.heave.omega,status,omega,amplitude,* ]] &&
  [[ $header == *,wall_time,settling,* ]]; then
  pass "full sweep: exit 0, 6 complete rows, header $header"
else
  fail "full sweep: exit $rc, $rows rows, $complete complete, header '$header'"; cat a.err
fi
if cmp -s tiny.toml a/sweep.toml && [ "$(wc -l <a/cases.csv)" -eq 7 ] &&
  [ "$(sed -n 6p a/cases.csv)" = "4,15.0,2.0" ]; then
  pass "sweep.toml is the sweep file; cases.csv maps case 4 to omega0 = 15, omega = 2"
else
  fail "sweep.toml or cases.csv"; cat a/cases.csv
fi
# The child ran exactly the case: its resolved config is that of a direct run.
"$exe" run "$examples/heave_cantilever_rc.toml" --out direct -q --set run.t_end=60.0 \
  --set run.field_dt=0.0 --set flag.n_segments=16 --set circuit.omega0=15.0 \
  --set flag.heave.omega=2.0 >/dev/null 2>&1
if diff <(grep -v '^out = ' a/case_0004/config.toml) <(grep -v '^out = ' direct/config.toml) \
  >/dev/null; then
  pass "case_0004/config.toml = a direct run's with the same --set values"
else
  fail "case_0004/config.toml differs from the direct run's"
fi

# --- (b) kill -9 the whole sweep after 2 cases, then run it again
setsid "$exe" sweep tiny.toml --out b 2>b1.err &
pid=$!
finished() { grep -l '"status": "complete"' b/case_*/sweep_case.json 2>/dev/null | wc -l; }
for _ in $(seq 600); do
  [ "$(finished)" -ge 2 ] && break
  sleep 0.05
done
kill -9 -- "-$pid" 2>/dev/null
wait "$pid" 2>/dev/null
done_before=$(grep -l '"status": "complete"' b/case_*/sweep_case.json 2>/dev/null |
  xargs -r -n1 dirname | sort)
n_before=$(echo "$done_before" | grep -c case_)
stamps_before=$(for d in $done_before; do stat -c '%n %y' "$d/summary.json"; done)
if [ "$n_before" -ge 2 ] && [ "$n_before" -lt 6 ] && [ ! -e b/sweep.csv ]; then
  pass "killed sweep: $n_before of 6 cases complete, no sweep.csv"
else
  fail "killed sweep: $n_before cases complete (want 2..5), or a sweep.csv was written"
fi
"$exe" sweep tiny.toml --out b 2>b2.err
rc=$?
skipped=$(grep -c 'skipped (complete)' b2.err)
ran=$(grep -c ': complete in ' b2.err)
stamps_after=$(for d in $done_before; do stat -c '%n %y' "$d/summary.json"; done)
all_named=1
for d in $done_before; do
  grep -q "$(basename "$d") .*skipped (complete)" b2.err || all_named=0
done
same_stamps=no
[ "$stamps_before" = "$stamps_after" ] && same_stamps=yes
if [ $rc -eq 0 ] && [ "$skipped" -eq "$n_before" ] && [ "$ran" -eq $((6 - n_before)) ] &&
  [ $all_named -eq 1 ] && [ $same_stamps = yes ]; then
  pass "resumed sweep: $skipped skipped (summary.json untouched), $ran run"
else
  fail "resumed sweep: exit $rc, $skipped skipped, $ran run, named $all_named, same $same_stamps"
  cat b2.err
fi
if diff <(strip_wall_time a/sweep.csv) <(strip_wall_time b/sweep.csv); then
  pass "resumed sweep.csv = the full sweep's (but wall_time)"
else
  fail "resumed sweep.csv differs from the full sweep's"
fi

# --- (c) two MPI ranks
if command -v mpirun >/dev/null; then
  mpirun -n 2 --oversubscribe "$exe" sweep tiny.toml --out c >c.out 2>&1
  rc=$?
  if [ $rc -eq 0 ] && grep -q '^rank 0: \[' c.out && grep -q '^rank 1: \[' c.out &&
    diff <(strip_wall_time a/sweep.csv) <(strip_wall_time c/sweep.csv) >/dev/null; then
    pass "mpirun -n 2: both ranks ran cases; sweep.csv = the full sweep's (but wall_time)"
  else
    fail "mpirun -n 2: exit $rc"; cat c.out
  fi
else
  echo "skip mpirun -n 2: no mpirun on PATH"
fi

# --- bad sweep files: exit 2, the message, and nothing written
expect_input_error() { # name, expected message fragment, [sweep] body
  local name=$1 frag=$2
  printf '[sweep]\nbase = "%s/heave_cantilever_rc.toml"\nout = "bad_%s"\n%b\n' \
    "$examples" "$name" "$3" >"$name.toml"
  "$exe" sweep "$name.toml" >/dev/null 2>"$name.err"
  local rc=$?
  if [ $rc -ne 2 ]; then fail "$name: exit $rc, expected 2"; return; fi
  if ! grep -qF -- "$frag" "$name.err"; then
    fail "$name: message lacks '$frag':"; cat "$name.err"; return
  fi
  if [ -e "bad_$name" ]; then fail "$name: a sweep directory was created"; return; fi
  pass "$name: $(head -c 150 "$name.err")"
}
vary='[sweep.vary]\n"flag.stiffness" = [1.0]'
expect_input_error unknown_key "unknown key sweep.jbos" "jbos = 2\n$vary"
expect_input_error empty_list 'flag.stiffness = [] is empty' '[sweep.vary]\n"flag.stiffness" = []'
expect_input_error bad_case "case 1 (flag.stiffness=-1.0): flag.stiffness = -1.0 is out of range" \
  '[sweep.vary]\n"flag.stiffness" = [1.0, -1.0, 2.0]'
expect_input_error log_from_zero "log spacing needs from > 0" \
  '[sweep.vary]\n"flag.heave.omega" = { from = 0.0, to = 30.0, count = 4, spacing = "log" }'
expect_input_error list_with_vary 'sweep.vary is for mode = "product"' "mode = \"list\"\n$vary"

echo "$((checks - fails)) of $checks checks passed"
[ $fails -eq 0 ]
