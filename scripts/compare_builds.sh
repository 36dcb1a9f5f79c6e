#!/usr/bin/env bash
# Two builds side by side on the same short runs (structure RC and RLC, the rectifier, a
# tiny coupled flag, the fitted section 4 flag, a stopped and restarted coupled run):
# says, per run, whether timeseries.csv and fields.h5's beam datasets are identical bit
# for bit. For refactors that must not change results. Usage:
#   scripts/compare_builds.sh OLD/piezoflag NEW/piezoflag [WORKDIR]
set -uo pipefail
old=$1 new=$2
work=${3:-$(mktemp -d)}
mkdir -p "$work"
examples="$(cd "$(dirname "$0")/../examples" && pwd)"
export OMP_NUM_THREADS=1
tiny="$(cd "$(dirname "$0")/../tests/scenes" && pwd)/tiny_flag.toml"
runs() { # runs EXE DIR
  local exe=$1 out=$2
  "$exe" run "$examples/heave_cantilever_rc.toml" --out "$out/heave_rc" --overwrite -q --set run.t_end=10
  "$exe" run "$examples/heave_cantilever_rlc.toml" --out "$out/heave_rlc" --overwrite -q --set run.t_end=5
  "$exe" run "$examples/rectifier_heave.toml" --out "$out/rectifier" --overwrite -q --set run.t_end=5
  "$exe" run "$tiny" --out "$out/tiny" --overwrite -q
  "$exe" run "$examples/inverted_piezo_flag_re200_fitted.toml" --out "$out/fitted" --overwrite -q \
    --set run.t_end=0.3
  "$exe" run "$tiny" --out "$out/tiny_restarted" --overwrite -q --stop-at 0.2
  "$exe" run --restart "$out/tiny_restarted" -q
} >/dev/null 2>&1
runs "$old" "$work/old"
runs "$new" "$work/new"
status=0
for d in heave_rc heave_rlc rectifier tiny fitted tiny_restarted; do
  same=yes
  cmp -s "$work/old/$d/timeseries.csv" "$work/new/$d/timeseries.csv" || same=no
  for ds in /x /y /v /curvature /tension; do
    h5diff -q "$work/old/$d/fields.h5" "$work/new/$d/fields.h5" $ds $ds >/dev/null 2>&1 || same=no
  done
  echo "$d: $([ $same = yes ] && echo identical || echo DIFFERS)"
  [ $same = yes ] || status=1
done
exit $status
