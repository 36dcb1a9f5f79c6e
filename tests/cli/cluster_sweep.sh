#!/bin/bash
# Cluster sweeps with the commands a SLURM job runs (examples/slurm/*.sbatch, run here by
# bash with the SLURM_* variables a job array sets): --case, --shard, --collect, two sweeps
# on one directory, a case lock held elsewhere, mpirun -n 2 with dynamic hand-out, and a
# coupled case killed mid-run that continues from its checkpoint.
#   cluster_sweep.sh PIEZOFLAG EXAMPLES_DIR SLURM_DIR
set -u
exe=$(realpath "$1"); examples=$(realpath "$2"); slurm=$(realpath "$3")
export PIEZOFLAG=$exe OMP_NUM_THREADS=1
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
cd "$work"
fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1 ($2)"; fail=1; fi; }
col() { # column $2 of case $3 in sweep.csv $1
  python3 -c "import csv,sys; r=list(csv.DictReader(open(sys.argv[1]))); print(r[int(sys.argv[3])][sys.argv[2]])" "$@"
}

# Four structure-only cases of about 0.1 s each.
cat > s.toml <<TOML
[sweep]
base = "$examples/heave_cantilever_rc.toml"
out = "unused"
[sweep.set]
"run.t_end" = 0.5
"run.field_dt" = 0.0
"flag.n_segments" = 10
[sweep.vary]
"flag.heave.omega" = [3.0, 4.0, 5.0, 6.0]
TOML

# --- one case, bad selections, collect of a part
"$exe" sweep s.toml --out a --case 1 2> a.log; rc=$?
check "--case 1 exits 0" "[ $rc = 0 ]"
check "--case 1 ran case 1 only" "[ -f a/case_0001/summary.json ] && [ ! -e a/case_0000/summary.json ] && [ ! -e a/case_0002 ]"
check "--case writes no sweep.csv" "[ ! -e a/sweep.csv ]"
"$exe" sweep s.toml --out a --case 4 2> bad.log; rc=$?
check "--case 4 of 4 is exit 2 naming the range" "[ $rc = 2 ] && grep -q 'allowed 0..3' bad.log"
"$exe" sweep s.toml --out a --shard 4/4 2> bad.log; rc=$?
check "--shard 4/4 is exit 2" "[ $rc = 2 ] && grep -q 'shard' bad.log"
"$exe" sweep s.toml --out a --shard x 2> bad.log; rc=$?
check "--shard x is exit 2" "[ $rc = 2 ]"
"$exe" sweep s.toml --out a --collect 2> c.log; rc=$?
check "collect of a part exits 3" "[ $rc = 3 ]"
check "collect lists case 1 complete" "[ \"\$(col a/sweep.csv status 1)\" = complete ]"
check "collect lists case 0 pending" "[ \"\$(col a/sweep.csv status 0)\" = pending ]"
check "collect has 4 rows" "[ \$(tail -n +2 a/sweep.csv | wc -l) = 4 ]"

# --- the array script: two shards at once, as two tasks of one array; then collect
for k in 0 1; do
  SLURM_ARRAY_TASK_ID=$k SLURM_ARRAY_TASK_MIN=0 SLURM_ARRAY_TASK_COUNT=2 \
    bash "$slurm/sweep_array.sbatch" s.toml b > shard$k.log 2>&1 &
done
wait
check "shard 0/2 ran cases 0 and 2" "grep -q 'case_0000' shard0.log && grep -q 'case_0002' shard0.log && ! grep -q 'case_0001' shard0.log"
bash "$slurm/collect.sbatch" s.toml b 2> collect.log; rc=$?
check "collect after both shards exits 0" "[ $rc = 0 ]"
for i in 0 1 2 3; do
  check "case $i complete in sweep.csv" "[ \"\$(col b/sweep.csv status $i)\" = complete ]"
done
MODE=case SLURM_ARRAY_TASK_ID=3 SLURM_ARRAY_TASK_MIN=0 SLURM_ARRAY_TASK_COUNT=4 \
  bash "$slurm/sweep_array.sbatch" s.toml b 2> again.log; rc=$?
check "a resubmitted task skips its complete case" "[ $rc = 0 ] && grep -q 'skipped (complete)' again.log"

# --- two whole sweeps on one directory at once: neither destroys the other's cases
"$exe" sweep s.toml --out d -j 2 2> d1.log & p1=$!
"$exe" sweep s.toml --out d -j 2 2> d2.log & p2=$!
wait $p1; r1=$?; wait $p2; r2=$?
check "two sweeps: no failure" "[ $r1 != 1 ] && [ $r2 != 1 ]"
"$exe" sweep s.toml --out d --collect 2> /dev/null; rc=$?
check "two sweeps: every case complete afterwards" "[ $rc = 0 ]"
check "two sweeps: no case deleted under a run" "! grep -q 'No such file' d1.log d2.log d/case_*/run.log"

# --- a case whose sweep lock another process holds is left alone
mkdir -p e/.locks/case_0002 e/case_0002
echo precious > e/case_0002/keep.txt
flock e/.locks/case_0002/.lock sleep 3 & holder=$!
sleep 0.3
"$exe" sweep s.toml --out e --case 2 2> e.log; rc=$?
check "a locked case is left alone (exit 3)" "[ $rc = 3 ] && grep -q 'left alone' e.log"
check "a locked case's files survive" "[ -f e/case_0002/keep.txt ]"
kill $holder 2>/dev/null; wait $holder 2>/dev/null

# --- mpirun -n 2: rank 0 hands out cases as ranks become free; both ranks work
if command -v mpirun > /dev/null; then
  mpirun --oversubscribe --allow-run-as-root -n 2 "$exe" sweep s.toml --out m -j 1 2> m.log; rc=$?
  check "mpirun -n 2 exits 0" "[ $rc = 0 ]"
  check "mpirun: rank 1 ran cases" "grep -q 'rank 1: .*complete in' m.log"
  check "mpirun: rank 0 ran cases" "grep -q 'rank 0: .*complete in' m.log"
  check "mpirun: every case once" "[ \$(grep -c 'complete in' m.log) = 4 ]"
  check "mpirun: sweep.csv all complete" "[ \$(grep -c ',complete,' m/sweep.csv) = 4 ]"
else
  echo "skip: no mpirun"
fi

# --- a coupled case killed mid-run continues from its checkpoint (on by default)
cat > k.toml <<TOML
[sweep]
base = "$examples/inverted_piezo_flag_re200.toml"
out = "unused"
[sweep.set]
"run.t_end" = 0.4
"run.sample_dt" = 0.01
"fluid.dt" = 0.0001
"run.field_dt" = 0.1
"flag.n_segments" = 10
"fluid.x.range" = [-2.0, 4.0]
"fluid.x.cells" = 40
"fluid.x.uniform" = [-0.2, 1.2]
"fluid.x.spacing" = 0.1
"fluid.y.range" = [-2.0, 2.0]
"fluid.y.cells" = 32
"fluid.y.uniform" = [-0.6, 0.6]
"fluid.y.spacing" = 0.1
[sweep.vary]
"circuit.beta" = [0.3]
TOML
setsid "$exe" sweep k.toml --out k --case 0 2> k1.log & sweeper=$!
# fluid.dt 1e-4 (4000 steps) takes about 2 s on an idle core: long enough that the kill,
# sent as soon as the first checkpoint (t = 0.02) exists, lands before the end (with the
# CFL step the case took 0.25 s and often ended first). A longer t_end diverges on this
# coarse grid.
for _ in $(seq 1 1500); do [ -f k/case_0000/checkpoint.h5 ] && break; sleep 0.02; done
check "a coupled sweep case writes checkpoints" "[ -f k/case_0000/checkpoint.h5 ]"
kill -KILL -- -$sweeper 2>/dev/null; wait $sweeper 2>/dev/null
check "the case was killed before it ended" "! grep -q '\"status\": \"complete\"' k/case_0000/summary.json"
"$exe" sweep k.toml --out k --case 0 2> k2.log; rc=$?
check "the killed case completes on the next sweep" "[ $rc = 0 ]"
check "... restarted from its checkpoint" "grep -q 'restarted from its checkpoint' k2.log"
check "... summary says restarted_at" "grep -q restarted_at k/case_0000/summary.json"
check "... the config has the sweep's checkpoint interval t_end / 20" "grep -q 'checkpoint_dt = 0.02' k/case_0000/config.toml"

# --- a case whose checkpoint another build wrote (an array of another name) starts over:
# its restart is refused with exit 2, which the sweep reads as "start over", not "failed"
setsid "$exe" sweep k.toml --out kb --case 0 2> kb1.log & sweeper=$!
for _ in $(seq 1 1500); do [ -f kb/case_0000/checkpoint.h5 ] && break; sleep 0.02; done
kill -KILL -- -$sweeper 2>/dev/null; wait $sweeper 2>/dev/null
if [ -f kb/case_0000/checkpoint.h5 ] && ! grep -q '"status": "complete"' kb/case_0000/summary.json &&
   /usr/bin/python3 -c "import h5py,sys; f=h5py.File(sys.argv[1],'r+'); f.move('flow.u','flow.u_other')" \
     kb/case_0000/checkpoint.h5 2>/dev/null; then
  "$exe" sweep k.toml --out kb --case 0 2> kb2.log; rc=$?
  check "a refused restart starts the case over" "[ $rc = 0 ] && grep -q 'was refused' kb2.log"
  check "... and it completes" "grep -q '\"status\": \"complete\"' kb/case_0000/summary.json"
  check "... the refusal is said, naming the array" "grep -q \"refused (.*'u' is missing\" kb2.log"
else
  echo "skip: the killed case ended first or h5py is missing"
fi

exit $fail
