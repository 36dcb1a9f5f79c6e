#!/usr/bin/env python3
"""The per-electrode table of a sweep of flag runs with [[electrode]] (docs/circuits.md,
"In the flow"): one row per case with its varied keys, omega, the tip's p2p amplitude, Cp
(summary.json: the mean harvested power over its window of whole periods), the response
mode, and from timeseries.csv over the last --periods whole periods of omega: the mean
electrode power P (e1_p; for a bridge the DC power e1_pdc), max |V|, and for a bridge the
mean V_dc and its p2p ripple over the mean; the mean P from --from T to the end (a longer
average, for runs whose power is modulated); from analysis_local.csv (a continuous field)
the share of the harvested power from s in [0.5, 1].

    /usr/bin/python3 scripts/electrode_flow_table.py runs/sweep_piezo_flag_coverage \
        > docs/data/electrode_coverage_h002.csv
"""
import argparse
import csv
import json
import math
import sys
from pathlib import Path

import numpy as np


def read_columns(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    head = rows[0]
    # A row cut short (a run still writing) is left out.
    data = np.array([[float(x) if x else math.nan for x in r] for r in rows[1:] if len(r) == len(head)])
    return {h: data[:, k] for k, h in enumerate(head)}


def local_share(path, s_from=0.5):
    """Share of the time-mean local power int energy ds over s in [s_from, 1]."""
    if not path.exists():
        return ""
    c = read_columns(path)
    s, e = c["s"], c["energy"]
    total = np.trapz(e, s)
    if not total > 0:
        return ""
    # The part above s_from, the cell that straddles it split linearly.
    sq = np.linspace(s_from, s[-1], 2001)
    return f"{np.trapz(np.interp(sq, s, e), sq) / total:.4g}"


def case_row(case_dir, varied, periods, t_from):
    summary = json.loads((case_dir / "summary.json").read_text())
    ts = read_columns(case_dir / "timeseries.csv")
    omega = summary.get("omega") or 0.0
    t = ts["t"]
    t1 = t[-1]
    t0 = t1 - periods * 2 * math.pi / omega if omega > 0 else t[len(t) // 2]
    win = t >= t0
    bridge = "e1_pdc" in ts
    p_all = ts["e1_pdc" if bridge else "e1_p"]
    p = p_all[win]
    row = dict(varied)
    row.update({
        "status": summary.get("status", ""),
        "omega": f"{omega:.5g}",
        "amplitude_p2p": f"{summary.get('tip_amplitude_p2p', math.nan):.5g}",
        "cp": f"{summary.get('Cp', math.nan):.5g}",
        "mode": summary.get("response_mode", ""),
        "p_last": f"{np.mean(p):.5g}",
        "p_from": f"{np.mean(p_all[t >= t_from]):.5g}",
        "v_max": f"{np.max(np.abs(ts['e1_v'][win])):.5g}",
        "vdc_mean": "",
        "vdc_ripple": "",
        "share_s_ge_0.5": local_share(case_dir / "analysis_local.csv"),
    })
    if bridge:
        vdc = ts["e1_vdc"][win]
        row["vdc_mean"] = f"{np.mean(vdc):.5g}"
        row["vdc_ripple"] = f"{(np.max(vdc) - np.min(vdc)) / np.mean(vdc):.4g}"
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("sweep_dir", type=Path)
    ap.add_argument("--periods", type=int, default=2,
                    help="whole periods at the run's end for the means (default 2)")
    ap.add_argument("--from", dest="t_from", type=float, default=20.0,
                    help="start of the long average p_from (default 20: past the spin-up)")
    a = ap.parse_args()
    # cases.csv: the case index, then the varied keys (written by `piezoflag sweep`).
    with open(a.sweep_dir / "cases.csv", newline="") as f:
        listed = list(csv.DictReader(f))
    rows = []
    for varied in listed:
        i = int(varied.pop("case"))
        d = a.sweep_dir / f"case_{i:04d}"  # case_dir_name below 10000 cases
        if (d / "summary.json").exists():
            rows.append(case_row(d, varied, a.periods, a.t_from))
    if not rows:
        sys.exit(f"{a.sweep_dir}: no case_*/summary.json")
    w = csv.DictWriter(sys.stdout, fieldnames=list(rows[0].keys()), lineterminator="\n")
    w.writeheader()
    w.writerows(rows)


if __name__ == "__main__":
    main()
