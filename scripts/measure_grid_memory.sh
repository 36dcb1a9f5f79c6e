#!/usr/bin/env bash
# The memory a coupled run takes per fluid grid cell: the peak resident size of one short
# run of the section 4 flag (examples/inverted_piezo_flag_re200.toml) on the paper's grid
# and on the grid refined twice, each axis scaled alike. Writes CSV (cells, max_rss_kb) on
# stdout; the slope is kGridBytesPerCell (src/config/run_budget.hpp), which the test
# `grid_memory` holds to it. Needs GNU time (/usr/bin/time). Usage:
#   scripts/measure_grid_memory.sh build/piezoflag > docs/data/grid_memory.csv
set -euo pipefail
exe=${1:-build/piezoflag}
case_file="$(dirname "$0")/../examples/inverted_piezo_flag_re200.toml"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "cells,max_rss_kb"
for level in "500 400 0.011 150" "1000 800 0.0055 300"; do
  set -- $level
  rss=$(OMP_NUM_THREADS=1 /usr/bin/time -f '%M' "$exe" run "$case_file" --out "$work/run_$1" -q \
    --set run.t_end=0.02 --set fluid.x.cells=$1 --set fluid.y.cells=$2 \
    --set fluid.x.spacing=$3 --set fluid.y.spacing=$3 --set flag.n_segments=$4 2>&1 >/dev/null |
    tail -1)
  echo "$(($1 * $2)),$rss"
done
