#!/usr/bin/env python3
"""The surrogate map of a `piezoflag optimize` study, with its evaluations on it.

Usage: /usr/bin/python3 scripts/plot_optimize.py STUDY_DIR [--out FILE]
                                                 [--reference SWEEP_CSV]

STUDY_DIR holds optimize.json (the evaluations and the report), optimize.csv (case,
round, kind, one column per searched key, status, objective, ...) and surrogate.csv (the
first one or two searched keys, mean, sd: the model on a 41-point grid, the other keys at
the optimum). A key searched on a log scale is drawn on a log axis.

Two keys: filled contours of the model's mean, thin contours of its sd, the evaluations
numbered by case (circles from rest, triangles started from a settled run; the initial
design hollow), the model's optimum (star), the best run (square) and the paper
guideline's run (diamond, where it lies in the plane). One key: the mean with a band of
two sd, and the evaluations with their error bars. --reference SWEEP_CSV (a sweep.csv, or
a committed copy with # comment lines, over the same keys): its points' objective values
as small dark numbers, for a comparison with a dense map.

Writes FILE (default STUDY_DIR/optimize.png).
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_csv(path):
    with open(path, newline="", encoding="utf-8") as fh:
        lines = [line for line in fh if not line.startswith("#")]
    return list(csv.DictReader(lines))


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("study")
    ap.add_argument("--out")
    ap.add_argument("--reference")
    a = ap.parse_args(argv)
    state_path = os.path.join(a.study, "optimize.json")
    for need in (state_path, os.path.join(a.study, "surrogate.csv"),
                 os.path.join(a.study, "optimize.csv")):
        if not os.path.isfile(need):
            sys.exit(f"plot_optimize: {need} not found (the study is not complete: run "
                     f"`piezoflag optimize` on it to the end)")
    with open(state_path, encoding="utf-8") as fh:
        state = json.load(fh)
    report = state.get("report") or {}
    spec = tomllib_spec(a.study)
    sur = read_csv(os.path.join(a.study, "surrogate.csv"))
    evs = read_csv(os.path.join(a.study, "optimize.csv"))
    keys = [k for k in sur[0].keys() if k not in ("mean", "sd")]
    objective = spec.get("objective", "cp")
    out = a.out or os.path.join(a.study, "optimize.png")
    fig, ax = plt.subplots(figsize=(7, 5.2))
    if len(keys) == 2:
        plot_plane(ax, keys, sur, evs, report, spec, objective, a.reference)
    else:
        plot_line(ax, keys[0], sur, evs, report, spec, objective)
    runs = report.get("runs", len(evs))
    ax.set_title(f"{objective}: {runs} runs" + (" (small numbers: the reference map)" if a.reference else ""))
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    print(out)


def tomllib_spec(study):
    """[optimize] of the study's copy of its file (scales, objective)."""
    import tomllib
    with open(os.path.join(study, "optimize.toml"), "rb") as fh:
        return tomllib.load(fh).get("optimize", {})


def is_log(spec, key):
    vary = spec.get("vary", {})
    entry = vary.get(key)
    if entry is None:  # written as nested tables (circuit = { beta = {...} })
        node = vary
        for part in key.split("."):
            node = node.get(part, {}) if isinstance(node, dict) else {}
        entry = node
    return isinstance(entry, dict) and entry.get("scale") == "log"


def plot_plane(ax, keys, sur, evs, report, spec, objective, reference):
    x = np.array([number(r[keys[0]]) for r in sur])
    y = np.array([number(r[keys[1]]) for r in sur])
    m = np.array([number(r["mean"]) for r in sur])
    s = np.array([number(r["sd"]) for r in sur])
    nx = len(np.unique(x))
    shape = (nx, len(x) // nx)
    X, Y, M, S = (v.reshape(shape) for v in (x, y, m, s))
    cf = ax.contourf(X, Y, M, levels=20, cmap="viridis")
    plt.colorbar(cf, ax=ax, label=f"model mean of {objective}")
    cs = ax.contour(X, Y, S, levels=4, colors="white", linewidths=0.6, alpha=0.7)
    ax.clabel(cs, fmt="%.2g", fontsize=6)
    if is_log(spec, keys[0]):
        ax.set_xscale("log")
    if is_log(spec, keys[1]):
        ax.set_yscale("log")
    if reference:
        for r in read_csv(reference):
            v = number(r.get(objective))
            if math.isfinite(v):
                ax.annotate(f"{v:.3g}", (number(r[keys[0]]), number(r[keys[1]])), fontsize=5.5,
                            color="black", alpha=0.6, ha="center", va="center")
    for r in evs:
        if r["kind"] == "guideline":
            continue
        px, py = number(r[keys[0]]), number(r[keys[1]])
        seeded = bool(r.get("seeded_from"))
        ax.scatter([px], [py], marker="^" if seeded else "o", s=36,
                   facecolors="none" if r["kind"] == "initial" else "white",
                   edgecolors="red" if r["status"] != "complete" else "black", zorder=3)
        ax.annotate(r["case"], (px, py), textcoords="offset points", xytext=(4, 3), fontsize=7,
                    color="white")
    mo = report.get("model_optimum", {}).get("values", {})
    if mo:
        ax.scatter([mo[keys[0]]], [mo[keys[1]]], marker="*", s=220, c="gold",
                   edgecolors="black", zorder=4,
                   label=f"model optimum: {report['model_optimum']['objective']:.4g}")
    best = report.get("best_evaluation", {})
    if best:
        ax.scatter([best["values"][keys[0]]], [best["values"][keys[1]]], marker="s", s=80,
                   facecolors="none", edgecolors="orange", linewidths=2, zorder=4,
                   label=f"best run (case {best['case']}): {best['objective']:.4g}")
    g = report.get("guideline")
    if g and g.get("objective") is not None:
        gx = g.get("beta") if keys[0] == "circuit.beta" else mo.get(keys[0])
        gy = g.get("omega0") if keys[1] == "circuit.omega0" else mo.get(keys[1])
        if gy and gy > 0:
            ax.scatter([gx], [gy], marker="D", s=60, c="magenta", edgecolors="black", zorder=4,
                       label=f"paper guideline: {g['objective']:.4g}")
        else:
            ax.plot([], [], " ", label=f"paper guideline: RC, {g['objective']:.4g}")
    ax.set_xlabel(keys[0])
    ax.set_ylabel(keys[1])
    ax.legend(fontsize=7, loc="best")


def plot_line(ax, key, sur, evs, report, spec, objective):
    x = np.array([number(r[key]) for r in sur])
    m = np.array([number(r["mean"]) for r in sur])
    s = np.array([number(r["sd"]) for r in sur])
    ax.plot(x, m, color="C0", label="model mean")
    ax.fill_between(x, m - 2 * s, m + 2 * s, color="C0", alpha=0.25, label="two sd")
    for r in evs:
        if r["kind"] == "guideline":
            continue
        ax.errorbar([number(r[key])], [number(r["objective"])],
                    yerr=[number(r["objective_sd"]) or 0.0], fmt="o" if r["kind"] == "initial" else "s",
                    color="black", ms=4)
    mo = report.get("model_optimum", {})
    if mo:
        ax.axvline(mo["values"][key], color="gold", label=f"model optimum: {mo['objective']:.4g}")
    if is_log(spec, key):
        ax.set_xscale("log")
    ax.set_xlabel(key)
    ax.set_ylabel(objective)
    ax.legend(fontsize=7)


if __name__ == "__main__":
    main()
