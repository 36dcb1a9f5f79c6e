#!/usr/bin/env python3
"""The flow comparison of the electrode interfaces (docs/circuits.md "Interfaces in the
flow"): one row per case of the given sweep directories (examples/
sweep_interfaces_flow_reference.toml, examples/sweep_interfaces_flow_switched.toml,
examples/sweep_interfaces_flow_h0156.toml, examples/sweep_interfaces_flow_sshi_variants.toml), with
its interface and load, the grid's spacing h near the flag, whether it settled, omega, the tip's p2p amplitude, the mode, and
over the settle test's window (summary.json "settle", else the analysis window):

  cp          the electrical power taken from the flag (the rate of w_r: loads, diodes,
              switching losses), as summary.json's Cp;
  p_load      the power delivered to the load: the resistor's (RC, RLC, SSHI on a
              resistor), or the DC load's plus the storage's energy rise (bridge, SSHI,
              series SSHI, SECE);
  p_load_se   its sampling error: the standard error of 4 batch means over the window;
  defect      the energy balance's defect over the harvested energy (summary.json);
  switchings  a resolved switch's closings per half period of the flag's omega over the
              window (the e1_isw column leaving zero; blank without one): 1 where the
              switch fires once per extremum of the motion.

    /usr/bin/python3 scripts/interface_flow_table.py runs/sweep_interfaces_flow_reference \
        runs/sweep_interfaces_flow_switched > docs/data/interfaces_flow_h002.csv

A case directory without summary.json (not run) is left out.
"""
import argparse
import csv
import json
import math
import sys
from pathlib import Path

import numpy as np
import tomllib

from electrode_flow_table import read_columns  # the same timeseries.csv reader


def window_of(summary):
    settle = summary.get("settle") or {}
    if settle.get("window"):
        return settle["window"]
    if settle.get("later", {}).get("window"):
        return settle["later"]["window"]
    return summary.get("analysis_window")


def rate_over(t, y, t0, t1):
    """(y(t1) - y(t0)) / (t1 - t0), interpolated on the samples."""
    return (np.interp(t1, t, y) - np.interp(t0, t, y)) / (t1 - t0)


def load_power(ts, bridge, t0, t1):
    """The mean power into the load over [t0, t1]: the resistor's, or the DC load's plus
    the storage's energy rise."""
    t = ts["t"]
    w = (t >= t0) & (t <= t1)
    if not bridge:
        return np.trapz(ts["e1_p"][w], t[w]) / (t[w][-1] - t[w][0])
    pdc = np.trapz(ts["e1_pdc"][w], t[w]) / (t[w][-1] - t[w][0])
    return pdc + rate_over(t, ts["e1_estore"], t0, t1)


def switchings_per_half_period(ts, omega, t0, t1):
    """A resolved switch's closings over [t0, t1] per half period pi / omega ("" without
    one): the samples where its loop current leaves zero."""
    if "e1_isw" not in ts or not omega or not math.isfinite(omega):
        return ""
    t = ts["t"]
    w = (t >= t0) & (t <= t1)
    closed = np.abs(ts["e1_isw"][w]) > 0
    closings = int(np.sum(closed[1:] & ~closed[:-1]))
    return f"{closings / ((t1 - t0) * omega / math.pi):.3g}"


def case_row(case_dir, params):
    summary = json.loads((case_dir / "summary.json").read_text())
    if summary.get("status") not in ("complete", "partial"):
        return None
    ts = read_columns(case_dir / "timeseries.csv")
    load = params["electrode.0.load"]
    bridge = load not in ("resistor", "sshi_ac")
    window = window_of(summary)
    if not window:
        print(f"interface_flow_table: {case_dir} has no statistics window: left out", file=sys.stderr)
        return None
    t0, t1 = window
    p = load_power(ts, bridge, t0, t1)
    edges = np.linspace(t0, t1, 5)
    batches = [load_power(ts, bridge, a, b) for a, b in zip(edges[:-1], edges[1:])]
    se = float(np.std(batches, ddof=1) / math.sqrt(len(batches)))
    cp = rate_over(ts["t"], ts["w_r"], t0, t1)
    omega0 = float(params.get("electrode.0.omega0") or 0.0)  # a sweep-wide key is not in cases.csv
    if not bridge:
        setting = (f"beta {float(params['electrode.0.beta']):g}" +
                   (f", omega0 {omega0:g}" if omega0 > 0 else ""))
    else:
        setting = (f"R_L C_e {float(params['electrode.0.load_beta']):g}, "
                   f"C_s {float(params['electrode.0.storage']):g} C_e")
    interface = {"resistor": "RLC" if omega0 > 0 else "RC",
                 "rectifier": "bridge", "sshi": "SSHI", "sece": "SECE",
                 "series_sshi": "series SSHI", "sshi_ac": "SSHI on R"}[load]
    config = tomllib.loads((case_dir / "config.toml").read_text())
    hold_off = float((config.get("electrode") or [{}])[0].get("hold_off", 0.0))
    if hold_off > 0:
        setting += f", hold-off {hold_off:g}"
    return {
        "alpha": params["electrode.0.alpha"],
        "h": f"{config['fluid']['x']['spacing']:g}",
        "interface": interface,
        "setting": setting,
        "settling": summary.get("settling", ""),
        "t_reached": f"{summary.get('t_reached', math.nan):.1f}",
        "omega": f"{summary.get('omega') or math.nan:.4g}",
        "amplitude_p2p": f"{summary.get('tip_amplitude_p2p', math.nan):.4g}",
        "mode": summary.get("response_mode", ""),
        "cp": f"{cp:.5g}",
        "p_load": f"{p:.5g}",
        "p_load_se": f"{se:.2g}",
        "defect": f"{summary.get('energy_balance', {}).get('defect_relative_to_harvested', math.nan):.3g}",
        "switchings": switchings_per_half_period(ts, summary.get("omega"), t0, t1),
        "window": f"{t0:.1f}-{t1:.1f}",
        "wall_s": f"{summary.get('wall_time', math.nan):.0f}",
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("sweep_dirs", type=Path, nargs="+")
    args = ap.parse_args()
    rows = []
    for d in args.sweep_dirs:
        with open(d / "cases.csv", newline="") as f:
            cases = list(csv.DictReader(f))
        for c in cases:
            case_dir = d / f"case_{int(c['case']):04d}"
            row = case_row(case_dir, c) if (case_dir / "summary.json").exists() else None
            if row:
                rows.append(row)
    if not rows:
        sys.exit("interface_flow_table: no finished case in " + ", ".join(map(str, args.sweep_dirs)))
    out = csv.DictWriter(sys.stdout, fieldnames=list(rows[0].keys()), lineterminator="\n")
    out.writeheader()
    for r in sorted(rows, key=lambda r: (r["alpha"], r["interface"], r["setting"], -float(r["h"]))):
        out.writerow(r)


if __name__ == "__main__":
    main()
