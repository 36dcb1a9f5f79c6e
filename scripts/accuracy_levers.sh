#!/usr/bin/env bash
# Runs the section 4 point (examples/inverted_piezo_flag_re200.toml) once per line of a lever
# file and appends omega, tip p2p, Cp and the cost to a CSV (docs/convergence.md, "Where the
# coupled error comes from"). A lever file has one run per line: a label, then the --set
# overrides (KEY=VALUE, blank separated); '#' starts a comment. A label already in the CSV is
# skipped, so a second call resumes. One run at a time, one thread. cpu_s is the run's user
# + system CPU time (/usr/bin/time): on a shared machine it varies less than the wall time.
#   scripts/accuracy_levers.sh LEVERS.txt OUT.csv [RUNDIR] [BIN]
set -euo pipefail
levers=$1 out=$2 rundir=${3:-runs/levers} bin=${4:-build/piezoflag}
case=${CASE:-examples/inverted_piezo_flag_re200.toml}
export OMP_NUM_THREADS=1
mkdir -p "$rundir"
[[ -f $out ]] || echo "label,omega,tip_p2p,Cp,mode,wall_s,wall_s_per_time,cpu_s,cpu_s_per_time,fluid_steps,ms_fluid,ms_structure,ms_forcing,overrides" >"$out"
while read -r label rest; do
  [[ -z ${label:-} || $label == \#* ]] && continue
  grep -q "^$label," "$out" && continue
  sets=()
  for kv in $rest; do sets+=(--set "$kv"); done
  dir=$rundir/$label
  if ! /usr/bin/time -f "%U %S" -o "$rundir/$label.cpu" \
      "$bin" run "$case" --out "$dir" "${sets[@]}" >"$rundir/$label.log" 2>&1; then
    echo "$label,,,,failed,,,,,,,,,\"$rest\"" >>"$out"
    continue
  fi
  python3 - "$dir/summary.json" "$label" "$rest" "$rundir/$label.cpu" >>"$out" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
cpu = sum(float(x) for x in open(sys.argv[4]).read().split()[-2:])
f = s.get("flag", s)
c = s.get("cost", {})
t = f.get("t_reached", 0) or 1
w = s.get("wall_time", 0)
print(",".join(str(v) for v in [sys.argv[2], f.get("omega"), f.get("tip_amplitude_p2p"), f.get("Cp"),
      f.get("response_mode"), round(w, 1), round(w / t, 3), round(cpu, 1), round(cpu / t, 3),
      c.get("fluid_steps"),
      round(c.get("ms_per_step_fluid", 0), 3), round(c.get("ms_per_step_structure", 0), 3),
      round(c.get("ms_per_step_forcing", 0), 3), '"' + sys.argv[3] + '"']))
PY
done <"$levers"
