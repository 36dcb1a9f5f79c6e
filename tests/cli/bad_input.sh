#!/usr/bin/env bash
# Bad input through the real command line: exit code 2, a message naming the key and the
# allowed range, and no run directory. A solver that gives up mid-run: exit 3, results
# kept, summary.json and fields.h5 marked partial.
set -u
exe=$1
examples=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fails=0
checks=3 # the validate, partial and complete checks below; expect_input_error counts itself
base="$examples/pinned_pinned_free_vibration.toml"

expect_input_error() { # name, expected message fragment, args...
  local name=$1 frag=$2
  shift 2
  checks=$((checks + 1))
  local out="$work/$name"
  "$exe" run "$@" --out "$out" -q >"$work/stdout" 2>"$work/stderr"
  local rc=$?
  if [ $rc -ne 2 ]; then echo "FAIL $name: exit $rc, expected 2"; fails=$((fails + 1)); return; fi
  if ! grep -qF -- "$frag" "$work/stderr"; then
    echo "FAIL $name: message lacks '$frag':"; cat "$work/stderr"; fails=$((fails + 1)); return
  fi
  if [ -e "$out" ]; then echo "FAIL $name: a run directory was created"; fails=$((fails + 1)); return; fi
  echo "ok   $name: $(head -c 160 "$work/stderr")"
}

printf '[flag]\nstifness = 1.0\n' >"$work/typo.toml"
expect_input_error unknown_key "flag.stifness" "$work/typo.toml"
printf '[flag]\nstiffness = "soft"\n' >"$work/type.toml"
expect_input_error wrong_type "flag.stiffness" "$work/type.toml"
expect_input_error n_too_small "4 <= n_segments" "$base" --set flag.n_segments=2
expect_input_error negative_k "flag.stiffness" "$base" --set flag.stiffness=-1
expect_input_error beta_zero "circuit.beta" "$base" --set circuit.beta=0
expect_input_error t_end_zero "run.t_end" "$base" --set run.t_end=0
expect_input_error bad_method "fixed_step" "$base" --set solver.method=rk4
# [[electrode]] (docs/circuits.md): a bad bridge and a continuous rectifier exit 2 naming the key
printf '[flag]\n[[electrode]]\nkind = "segment"\nload = "rectifier"\nstorage = 0\n' >"$work/bridge.toml"
expect_input_error bridge_storage "electrode[0].storage" "$work/bridge.toml"
printf '[flag]\n[[electrode]]\nload = "rectifier"\n' >"$work/bridge_kind.toml"
expect_input_error bridge_kind "electrode[0].kind" "$work/bridge_kind.toml"
expect_input_error bad_model "fluid.model" "$base" --set fluid.model=potential
expect_input_error missing_file "cannot open case file" "$work/nope.toml"

# The navier_stokes fluid's keys (bad input only: the cases are rejected before any run).
cavity="$examples/cavity_re100.toml"
stream="$examples/freestream_empty.toml"
expect_input_error ns_cells_too_small "8 <= cells <= 20000" "$cavity" --set fluid.x.cells=4
expect_input_error ns_cells_too_few_for_box "fluid.x.cells = 100 is out of range: fluid.x.uniform" \
  "$stream" --set fluid.x.cells=100
expect_input_error ns_uniform_outside "fluid.x.uniform = [-9, 1] is out of range" \
  "$stream" --set "fluid.x.uniform=[-9, 1]"
expect_input_error ns_re_zero "fluid.re = 0 is out of range: allowed 0.001 <= re <= 100000000" "$cavity" --set fluid.re=0
expect_input_error ns_cfl_above_one "0 < cfl <= 1" "$cavity" --set fluid.cfl=1.5
expect_input_error ns_cfl_zero "fluid.cfl = 0" "$cavity" --set fluid.cfl=0
expect_input_error ns_bad_boundary 'fluid.boundary.top = "wall" is not allowed' \
  "$cavity" --set fluid.boundary.top=wall
printf '[fluid]\nmodel = "navier_stokes"\n[fluid.x]\nrange = [0, 1]\nspacing = 0\n[fluid.y]\nrange = [0, 1]\nspacing = 0\n[[fluid.lines]]\nname = "cut"\nfrom = [0.5, 0]\nto = [0.5, 1.5]\n' >"$work/line.toml"
expect_input_error ns_line_outside "fluid.lines[0].to = [0.5, 1.5] lies outside the domain" "$work/line.toml"
expect_input_error ns_key_without_model 'applies only to fluid.model = "navier_stokes"' \
  "$base" --set fluid.re=100
expect_input_error ns_circuit_without_flag "[circuit] needs a [flag]" "$cavity" --set circuit.alpha=0.5

# Bodies and flags in the flow (rejected before any step).
cyl="$examples/cylinder_re100.toml"
piezo="$examples/inverted_piezo_flag_re200.toml"
printf '[fluid]\nmodel = "navier_stokes"\n[[body]]\ncenter = [2.4, 0]\ndiameter = 0.5\n' >"$work/body_out.toml"
expect_input_error fsi_body_outside_box "is not inside the uniform block" "$work/body_out.toml"
printf '[fluid]\nmodel = "navier_stokes"\n[[body]]\ncenter = [1, 0]\ndiameter = 0.5\n[[body]]\ncenter = [1.3, 0]\ndiameter = 0.5\n' >"$work/overlap.toml"
expect_input_error fsi_bodies_overlap "overlap" "$work/overlap.toml"
expect_input_error fsi_flag_too_long "the flag is too long for this domain" "$piezo" \
  --set "fluid.y.range=[-0.9, 0.9]" --set "fluid.y.uniform=[-0.8, 0.8]" --set fluid.y.cells=160
expect_input_error fsi_flag_outside_box "outside the uniform block" "$piezo" --set "flag.position=[2, 0]"
expect_input_error fsi_positive_gain "coupling.feedback_b" "$piezo" --set coupling.feedback_b=5
expect_input_error fsi_unknown_coupling_key "coupling.gain" "$piezo" --set coupling.gain=5
printf '[[body]]\ndiameter = 1\n' >"$work/body_nofluid.toml"
expect_input_error fsi_body_without_fluid "needs fluid.model" "$work/body_nofluid.toml"
expect_input_error fsi_stop_without_checkpoints "needs checkpoints" "$piezo" --stop-at 1
checks=$((checks + 1))
"$exe" run --restart "$work/never_ran" -q >/dev/null 2>"$work/stderr"
rc=$?
if [ $rc -eq 2 ] && grep -qF "no such run directory" "$work/stderr"; then
  echo "ok   fsi_restart_missing: $(head -c 120 "$work/stderr")"
else
  echo "FAIL fsi_restart_missing: exit $rc"; cat "$work/stderr"; fails=$((fails + 1))
fi

"$exe" validate no-such-case >/dev/null 2>"$work/stderr"
rc=$?
if [ $rc -eq 2 ] && grep -qF "pinned-pinned" "$work/stderr"; then echo "ok   validate_unknown: $(cat "$work/stderr")"
else echo "FAIL validate_unknown: exit $rc"; fails=$((fails + 1)); fi

# A run that fails mid-way keeps what it wrote and says it is partial.
out="$work/partial"
"$exe" run "$base" --out "$out" -q --set solver.max_steps=300 >/dev/null 2>"$work/stderr"
rc=$?
if [ $rc -ne 3 ]; then echo "FAIL partial: exit $rc, expected 3"; fails=$((fails + 1))
elif ! grep -q '"status": "partial"' "$out/summary.json"; then echo "FAIL partial: summary not partial"; fails=$((fails + 1))
elif ! grep -q '"reason"' "$out/summary.json"; then echo "FAIL partial: no reason"; fails=$((fails + 1))
elif [ "$(wc -l <"$out/timeseries.csv")" -lt 2 ]; then echo "FAIL partial: no samples kept"; fails=$((fails + 1))
elif [ ! -s "$out/config.toml" ] || [ ! -s "$out/fields.h5" ]; then echo "FAIL partial: files missing"; fails=$((fails + 1))
else echo "ok   partial: $(grep '"reason"' "$out/summary.json" | head -c 160)"; fi

# IDA that gives up (tolerances below round-off: its corrector fails at t = 0 in 0.2 s)
# says its own reason, flag name and step, on stderr once and in summary.json; exit 3.
checks=$((checks + 1))
out="$work/ida_fail"
"$exe" run "$examples/heave_cantilever_rc.toml" --out "$out" -q --set run.t_end=1 \
  --set solver.rtol=1e-14 --set solver.atol=1e-20 >/dev/null 2>"$work/stderr"
rc=$?
why='IDASolve failed at t = 0 (step h = '
if [ $rc -ne 3 ]; then echo "FAIL ida_fail: exit $rc, expected 3"; fails=$((fails + 1))
elif [ "$(grep -cF "stopped before run.t_end: $why" "$work/stderr")" -ne 1 ] ||
     ! grep -qF 'IDA_CONV_FAIL, the Newton iteration did not converge' "$work/stderr"; then
  echo "FAIL ida_fail: stderr lacks IDA's reason (once): $(cat "$work/stderr")"; fails=$((fails + 1))
elif ! grep -qF "\"reason\": \"$why" "$out/summary.json" || ! grep -qF 'IDA_CONV_FAIL' "$out/summary.json"; then
  echo "FAIL ida_fail: summary.json lacks IDA's reason"; fails=$((fails + 1))
else echo "ok   ida_fail: $(head -1 "$work/stderr" | head -c 160)"; fi

# A coupled run that blows up (a fixed fluid dt at CFL ~5) stops at once with where and
# when, exit 3, its files kept and marked partial. Its |a| dt^2 = 2e5 x 0.05^2 = 500 is
# warned about before it starts, on stderr and in summary.json.
checks=$((checks + 1))
out="$work/fsi_blowup"
"$exe" run "$piezo" --out "$out" -q --set fluid.dt=0.05 --set run.t_end=1 >/dev/null 2>"$work/stderr"
rc=$?
if [ $rc -ne 3 ]; then echo "FAIL fsi_blowup: exit $rc, expected 3"; fails=$((fails + 1))
elif ! grep -q '"status": "partial"' "$out/summary.json" || ! grep -q 'blew up at t = ' "$out/summary.json"; then
  echo "FAIL fsi_blowup: summary lacks the partial status or the reason"; fails=$((fails + 1))
elif ! grep -qF 'warning: stability edge: |coupling.feedback_a| dt^2 = 200000 x 0.05^2 = 500' "$work/stderr" ||
     ! grep -qF 'stability edge: |coupling.feedback_a|' "$out/summary.json"; then
  echo "FAIL fsi_blowup: no stability-edge warning on stderr and in summary.json"; fails=$((fails + 1))
elif ! grep -qF 'stopped before run.t_end: ' "$work/stderr"; then
  echo "FAIL fsi_blowup: stderr lacks the reason"; fails=$((fails + 1))
elif [ ! -s "$out/timeseries.csv" ] || [ ! -s "$out/fields.h5" ]; then echo "FAIL fsi_blowup: files missing"; fails=$((fails + 1))
else echo "ok   fsi_blowup: $(grep '"reason"' "$out/summary.json" | head -c 160)"; fi

# A complete run writes the whole run directory; config.toml runs again unchanged.
out="$work/complete"
if "$exe" run "$base" --out "$out" -q --set run.t_end=0.5 >/dev/null 2>"$work/stderr" &&
   grep -q '"status": "complete"' "$out/summary.json" &&
   head -1 "$out/timeseries.csv" | grep -q '^t,tip_x,tip_y,mid_y,mid_v,power,e_mech,e_elec,w_in,w_r,constraint_err' &&
   "$exe" run "$out/config.toml" --out "$work/again" -q >/dev/null 2>&1 &&
   diff <(grep -v '^out = ' "$out/config.toml") <(grep -v '^out = ' "$work/again/config.toml") >/dev/null; then
  echo "ok   complete run directory and config.toml round trip"
else
  echo "FAIL complete run"; cat "$work/stderr"; fails=$((fails + 1))
fi

# `design` (the inductor guideline): exit 2 and a message naming the option and its range.
expect_design_error() { # name, expected message fragment, args...
  local name=$1 frag=$2
  shift 2
  checks=$((checks + 1))
  "$exe" design "$@" >"$work/stdout" 2>"$work/stderr"
  local rc=$?
  if [ $rc -ne 2 ]; then echo "FAIL $name: exit $rc, expected 2"; fails=$((fails + 1)); return; fi
  if ! grep -qF -- "$frag" "$work/stderr"; then
    echo "FAIL $name: message lacks '$frag':"; cat "$work/stderr"; fails=$((fails + 1)); return
  fi
  echo "ok   $name: $(head -c 160 "$work/stderr")"
}
si="--capacitance 5e-8 --length 0.1 --speed 5"
expect_design_error design_beta_zero "--beta: 0 is out of range; allowed: in [1e-06, 1e+06]" --beta 0 --omega-s 1
expect_design_error design_no_load "design needs the load: --beta B (> 0)" --omega-s 1
expect_design_error design_interface "--interface = bogus is not allowed" --interface bogus --omega-s 1
expect_design_error design_rect_beta "--beta does not apply to --interface rectifier" --interface rectifier --beta 1 --omega-s 1
expect_design_error design_sshi_inversion "--inversion = 1 is out of range: allowed 0 <= --inversion < 1" --interface sshi --inversion 1 --omega-s 10
expect_design_error design_series_inversion "--inversion = 1 is out of range: allowed 0 <= --inversion < 1" --interface series_sshi --inversion 1 --omega-s 10
expect_design_error design_sece_inversion "--inversion applies to --interface sshi and series_sshi only" --interface sece --inversion 0.5 --omega-s 10
expect_design_error design_sece_si "--omega-s-si does not apply to --interface sece" --interface sece --omega-s-si 100 --capacitance 1e-8
expect_design_error design_sshi_case "needs exactly one [[electrode]] with load = \"sshi\" (found 0)" \
  --interface sshi --verify "$examples/rectifier_heave.toml"
# shellcheck disable=SC2086
expect_design_error design_two_forms "two forms of the same load" --beta 1 --resistance 1e5 $si --omega-s 1
# shellcheck disable=SC2086
expect_design_error design_negative_r "--resistance: -1e5 is out of range; allowed: in [1e-100, 1e+100]" \
  --resistance -1e5 $si --omega-s 1

echo "$((checks - fails)) passed, $fails failed"
[ $fails -eq 0 ]
