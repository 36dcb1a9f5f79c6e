#!/usr/bin/env python3
"""Figure-12 points refined beyond a map's two grids: docs/data/map_points_refinement_h002.csv.

Usage: python3 scripts/map_points_refinement.py [--exe build/piezoflag] [--runs runs/map_points]
                                                [--collect-only] [--out CSV]

Runs, for each point (beta, omega0) of POINTS, `piezoflag converge` of the fitted example
(K* = 0.25, the edge retraction) at the point's SPACINGS, every level until settled (cap
t = 400), in RUNS/b<beta>_w<omega0> (resumable: a finished level is skipped, and an added
finer level runs alone), then writes one row per point and level: beta, omega0, h, cells,
n_segments, omega, tip_p2p, cp, cp_stderr, mode, settling, t_reached, wall_time.
--collect-only writes the table from the study directories as they stand.
"""
import argparse
import csv
import os
import subprocess
import sys

POINTS = {  # (beta, omega0): spacings, coarse first
    (1.0, 1.0): [0.02, 0.0156, 0.011, 0.0078],  # the RLC lock-in optimum at beta = 1
    (10.0, 0.75): [0.02, 0.0156, 0.011],         # the RLC optimum at beta = 10
    (0.1, 0.5): [0.02, 0.0156, 0.011],           # a light, nearly RC load
}
COLUMNS = ["circuit.beta", "circuit.omega0", "h", "cells_x", "cells_y", "n_segments", "omega",
           "tip_p2p", "cp", "cp_stderr", "mode", "settling", "t_reached", "wall_time"]


def study_dir(runs, beta, omega0):
    return os.path.join(runs, f"b{beta}_w{omega0}")


def run_point(exe, runs, beta, omega0, spacings):
    cmd = [exe, "converge", "examples/inverted_piezo_flag_re200_fitted.toml",
           "--spacings", *map(str, spacings),
           "--set", f"circuit.beta={beta}", "--set", f"circuit.omega0={omega0}",
           "--set", "run.t_end=400", "--set", "coupling.checkpoint_dt=20",
           "--set", "run.field_dt=0.25", "--set", "run.grid_field_every=1000",
           "--out", study_dir(runs, beta, omega0), "-j", "1", "--no-plot"]
    print(" ".join(cmd), file=sys.stderr)
    subprocess.run(cmd, check=False)


def rows_of(runs, beta, omega0):
    path = os.path.join(study_dir(runs, beta, omega0), "sweep.csv")
    if not os.path.isfile(path):
        return []
    out = []
    for r in csv.DictReader(open(path, newline="")):
        if r["status"] != "complete":
            continue
        out.append([beta, omega0, r["fluid.x.spacing"], r["fluid.x.cells"], r["fluid.y.cells"],
                    r["flag.n_segments"], r["omega"], r["amplitude"], r["cp"], r["cp_stderr"],
                    r["mode"], r["settling"], r["t_reached"], r["wall_time"]])
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--exe", default="build/piezoflag")
    ap.add_argument("--runs", default="runs/map_points")
    ap.add_argument("--collect-only", action="store_true")
    ap.add_argument("--out", default="docs/data/map_points_refinement_h002.csv")
    a = ap.parse_args()
    if not a.collect_only:
        for (beta, omega0), spacings in POINTS.items():
            run_point(a.exe, a.runs, beta, omega0, spacings)
    rows = []
    for beta, omega0 in POINTS:
        rows += rows_of(a.runs, beta, omega0)
    with open(a.out, "w", newline="") as fh:
        fh.write("# Figure-12 points (K* = 0.25, fitted family with the edge retraction) refined beyond a\n"
                 "# map's two grids, every level until settled (cap t = 400). wall_time: one core, beside\n"
                 "# other runs. Regenerate: python3 scripts/map_points_refinement.py\n")
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(COLUMNS)
        w.writerows(rows)
    print(f"{a.out}: {len(rows)} levels", file=sys.stderr)


if __name__ == "__main__":
    main()
