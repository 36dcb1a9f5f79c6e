#!/usr/bin/env python3
"""The settle test (run.until = "settled") measured on long runs: docs/data/settle_test_h002.csv.

Each reference case is the fitted section 4 example at h = 0.02 with the edge retraction (the
coarse level of a map), run to t = 400. Its "truth" is the statistics of its last 100 time
units by the test's own definitions (the cycles' mean period, p2p and work rate: the test's
later window at t = 400 holding as many cycles as fit in 100 time units), and for a still
tip `piezoflag analyze --from 300`'s mean. The test is replayed along the record with
`piezoflag analyze --settle-scan` (a check every time unit, as a run makes them), for each
setting (periods N, tolerance), and the table says, per case and setting:

  t_settled     the first check that says settled (where a run with that cap would stop)
  d_omega, d_p2p, d_cp, d_mean
                the later window's values there against the truth (relative; d_mean in flag
                lengths for a still tip)
  false_settled 1 when one of them is off by more than 1%, or by more than twice the
                window's and the truth's sampling errors where those are larger (an irregular
                state's), or the state differs
  t_true        the first check from which the later window stays within 1% of the truth
  unsettled_after_true
                the share of checks from t_true on that say "not settled" (false unsettled)

Run from the repository root (the runs take about 4 min each on one core at h = 0.02):
    python3 scripts/settle_study.py --exe build/piezoflag --runs runs/settle_refs --jobs 2
"""
import argparse
import concurrent.futures
import csv
import json
import math
import os
import subprocess
import sys

CASES = [  # name: --set overrides on top of the common ones
    ("k025_b03_w0", {"circuit.beta": "0.3"}),
    ("k025_b01_w0", {"circuit.beta": "0.1"}),
    ("k025_b1_w05", {"circuit.beta": "1", "circuit.omega0": "0.5"}),
    ("k025_b1_w1", {"circuit.beta": "1", "circuit.omega0": "1"}),
    ("k025_b1_w2", {"circuit.beta": "1", "circuit.omega0": "2"}),
    ("k025_b03_w1", {"circuit.beta": "0.3", "circuit.omega0": "1"}),
    ("k025_b3_w0", {"circuit.beta": "3"}),
    ("k025_b3_w1", {"circuit.beta": "3", "circuit.omega0": "1"}),
    ("k025_b10_w0", {"circuit.beta": "10"}),
    ("k025_b10_w15", {"circuit.beta": "10", "circuit.omega0": "1.5"}),
    ("k025_b30_w0", {"circuit.beta": "30"}),
    ("k025_b100_w0", {"circuit.beta": "100"}),
    ("k04_b03_w0", {"circuit.beta": "0.3", "flag.stiffness": "0.4"}),
    ("k04_b1_w0", {"circuit.beta": "1", "flag.stiffness": "0.4"}),
    ("k04_b1_w05", {"circuit.beta": "1", "circuit.omega0": "0.5", "flag.stiffness": "0.4"}),
    ("k04_b10_w0", {"circuit.beta": "10", "flag.stiffness": "0.4"}),
    ("k04_b100_w0", {"circuit.beta": "100", "flag.stiffness": "0.4"}),
    ("k01_b03_w0", {"circuit.beta": "0.3", "flag.stiffness": "0.1"}),
]
COMMON = {
    "run.field_dt": "0", "run.grid_field_every": "0", "run.t_end": "400",
    "coupling.checkpoint_dt": "20", "coupling.edge_retraction": "0.75",
    "fluid.x.spacing": "0.02", "fluid.y.spacing": "0.02", "fluid.x.cells": "190",
    "fluid.y.cells": "180", "flag.n_segments": "50",
}
BASE = "examples/inverted_piezo_flag_re200_fitted.toml"
SETTINGS = [(3, 0.005), (2, 0.005), (4, 0.005), (3, 0.002), (3, 0.01), (6, 0.005)]
TARGET = 0.01


def complete(d):
    try:
        with open(os.path.join(d, "summary.json"), encoding="utf-8") as f:
            return json.load(f).get("status") == "complete"
    except (OSError, ValueError):
        return False


def run_case(exe, runs, name, sets):
    d = os.path.join(runs, name)
    if complete(d):
        return
    args = [exe, "run", BASE, "--out", d, "--overwrite", "-q"]
    for k, v in {**COMMON, **sets}.items():
        args += ["--set", f"{k}={v}"]
    env = dict(os.environ, OMP_NUM_THREADS="1")
    with open(d + ".log", "w", encoding="utf-8") as log:
        subprocess.run(args, stdout=log, stderr=subprocess.STDOUT, env=env, check=True)


def last_window(exe, d, n):
    """The settle test's later window at the record's end (t = 400) with n cycles."""
    f = os.path.join(d, f"settle_truth_{n}.csv")
    subprocess.run([exe, "analyze", d, "--settle-scan", f, "--scan-step", "400",
                    "--scan-periods", str(n)], capture_output=True, check=True)
    with open(f, encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    return rows[-1] if rows else None


def truth(exe, d):
    """The statistics of the last 100 time units, by the test's own definitions (cycle
    means of the period, the p2p and the work rate): the later window at t = 400 with as
    many cycles as fit in 100 time units; a still tip's by `analyze --from 300`."""
    out = subprocess.run([exe, "analyze", d, "--from", "300", "--json"], capture_output=True,
                         text=True, check=True).stdout
    a = json.loads(out)
    t = {"mode": a["mode"], "mean_deflection": a["mean_deflection"], "amplitude": a["amplitude"],
         "omega": a["omega"], "cp": a["cp"], "cp_stderr": a.get("cp_stderr"), "omega_stderr": None}
    first = last_window(exe, d, 6)
    if first and first["state"] in ("periodic", "irregular"):
        n = max(6, int(100 * float(first["b_omega"]) / (2 * math.pi)))
        w = last_window(exe, d, n) or first
        if w["state"] in ("periodic", "irregular"):
            t.update({"omega": float(w["b_omega"]), "omega_stderr": float(w["b_omega_se"]),
                      "amplitude": float(w["b_p2p"]), "cp": float(w["b_cp"]),
                      "cp_stderr": float(w["b_cp_se"]), "cycles": int(w["b_cycles"])})
    return t


def scan(exe, d, n, tol):
    f = os.path.join(d, f"settle_scan_{n}_{tol}.csv")
    subprocess.run([exe, "analyze", d, "--settle-scan", f, "--scan-periods", str(n),
                    "--scan-tolerance", str(tol)], capture_output=True, check=True)
    with open(f, encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def rel(x, ref):
    return x / ref - 1 if ref else float("nan")


def still(row):
    return row["state"] == "still"


def errors(row, t):
    """The later window against the truth: (d_omega, d_p2p, d_cp, d_mean)."""
    if still(row):
        scale = max(abs(t["mean_deflection"]), 0.01)
        return (float("nan"), float("nan"), float("nan"),
                (float(row["b_mean"]) - t["mean_deflection"]) / scale)
    return (rel(float(row["b_omega"]), t["omega"]), rel(float(row["b_p2p"]), t["amplitude"]),
            rel(float(row["b_cp"]), t["cp"]), float("nan"))


def off(row, t):
    """True when the later window is farther from the truth than the target or than twice
    its own and the truth's sampling errors, whichever is larger (an irregular state's
    windows carry a larger error, which the run states), or in another state."""
    if not row["state"]:
        return True
    truth_still = t["amplitude"] < 0.1
    if still(row) != truth_still:
        return True
    d = errors(row, t)
    if still(row):
        return abs(d[3]) > TARGET

    def allowed(window_se, value, truth_se):
        return max(TARGET, 2 * (window_se / abs(value or 1e-300) + (truth_se or 0) / abs(value or 1e-300)))

    return (abs(d[0]) > allowed(float(row["b_omega_se"]), t["omega"], t.get("omega_stderr"))
            or abs(d[1]) > allowed(float(row["b_p2p_se"]), t["amplitude"], 0)
            or abs(d[2]) > allowed(float(row["b_cp_se"]), t["cp"], t.get("cp_stderr")))


def judge_case(exe, runs, name, n, tol):
    d = os.path.join(runs, name)
    t = truth(exe, d)
    rows = scan(exe, d, n, tol)
    first = next((r for r in rows if r["settled"] == "1"), None)
    t_true = None
    for k in range(len(rows) - 1, -1, -1):
        if off(rows[k], t):
            break
        t_true = float(rows[k]["t"])
    after = [r for r in rows if t_true is not None and float(r["t"]) >= t_true]
    out = {"case": name, "periods": n, "tolerance": tol, "truth_mode": t["mode"],
           "truth_omega": t["omega"], "truth_p2p": t["amplitude"], "truth_cp": t["cp"],
           "t_settled": float(first["t"]) if first else "", "state": first["state"] if first else "",
           "t_true": t_true if t_true is not None else "",
           "unsettled_after_true": (sum(r["settled"] == "0" for r in after) / len(after))
           if after else ""}
    if first:
        dom, dp, dc, dm = errors(first, t)
        out.update({"d_omega": dom, "d_p2p": dp, "d_cp": dc, "d_mean": dm,
                    "false_settled": int(off(first, t))})
    else:
        out.update({"d_omega": "", "d_p2p": "", "d_cp": "", "d_mean": "", "false_settled": 0})
    return out


def fmt(v):
    if isinstance(v, float):
        return "" if math.isnan(v) else f"{v:.6g}"
    return str(v)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--exe", default="build/piezoflag")
    ap.add_argument("--runs", default="runs/settle_refs")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default="docs/data/settle_test_h002.csv")
    ap.add_argument("--no-run", action="store_true",
                    help="judge the complete reference runs only (a preview)")
    a = ap.parse_args()
    os.makedirs(a.runs, exist_ok=True)
    if not a.no_run:
        with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
            for f in [pool.submit(run_case, a.exe, a.runs, n, s) for n, s in CASES]:
                f.result()
    names = [n for n, _ in CASES if complete(os.path.join(a.runs, n))]
    rows = [judge_case(a.exe, a.runs, name, n, tol) for n, tol in SETTINGS for name in names]
    cols = ["case", "periods", "tolerance", "truth_mode", "truth_omega", "truth_p2p", "truth_cp",
            "t_settled", "state", "d_omega", "d_p2p", "d_cp", "d_mean", "false_settled", "t_true",
            "unsettled_after_true"]
    with open(a.out, "w", encoding="utf-8", newline="") as f:
        f.write("# The settle test on long reference runs (t = 400, fitted h = 0.02, edge retraction 0.75);\n"
                "# truth: analyze --from 300. Regenerate: python3 scripts/settle_study.py "
                "--exe build/piezoflag --runs runs/settle_refs --jobs 2\n")
        w = csv.writer(f, lineterminator="\n")
        w.writerow(cols)
        for r in rows:
            w.writerow([fmt(r[c]) for c in cols])
    print(f"settle study: {a.out} ({len(rows)} rows)", file=sys.stderr)


if __name__ == "__main__":
    main()
