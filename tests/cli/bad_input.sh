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
base="$examples/pinned_pinned_free_vibration.toml"

expect_input_error() { # name, expected message fragment, args...
  local name=$1 frag=$2
  shift 2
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
expect_input_error bad_model "fluid.model" "$base" --set fluid.model=potential
expect_input_error missing_file "cannot open case file" "$work/nope.toml"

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

echo "$((12 - fails)) passed, $fails failed"
[ $fails -eq 0 ]
