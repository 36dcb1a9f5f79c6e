#!/usr/bin/env bash
# The feedback's stability edge on the section 4 example (docs/reliability.md "Stability
# edge"): the example as shipped (CFL 0.8: its start-up steps hold |feedback_a| dt^2 above
# the edge) against the same case with fluid.dt = 0.0024 (the step the CFL rule settles
# to: |a| dt^2 = 1.15 in every step), to t = 40, each analysed from its detected window.
# Writes CSV on stdout (fixed_fluid_dt 0: the CFL rule); about 15 minutes on 2 cores. Usage:
#   scripts/feedback_edge_study.sh build/piezoflag runs/edge > docs/data/feedback_edge_section4.csv
set -euo pipefail
exe=${1:-build/piezoflag}
out=${2:-runs/feedback_edge}
case_file="$(dirname "$0")/../examples/inverted_piezo_flag_re200.toml"
"$exe" run "$case_file" --out "$out/cfl08" --overwrite -q >/dev/null 2>"$out.cfl08.log" || true
"$exe" run "$case_file" --out "$out/dt0024" --overwrite -q --set fluid.dt=0.0024 >/dev/null \
  2>"$out.dt0024.log" || true
/usr/bin/python3 - "$out" <<'PY'
import json, sys
print("fixed_fluid_dt,fluid_steps,steps_above_edge,max_a_dt2,window_start,window_end,periods,omega,p2p,cp,cp_stderr")
for name, dt in (("cfl08", 0), ("dt0024", 0.0024)):
    d = f"{sys.argv[1]}/{name}"
    s, a = json.load(open(f"{d}/summary.json")), json.load(open(f"{d}/analysis.json"))
    e = s.get("feedback_edge", {})
    print(",".join(str(v) for v in (dt, s["cost"]["fluid_steps"], e.get("steps_above", ""),
          e.get("max_a_dt2", ""), a["window"][0], a["window"][1], a["periods"], a["omega"],
          a["amplitude"], a["cp"], a["cp_stderr"])))
PY
