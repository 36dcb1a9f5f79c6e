#!/usr/bin/env python3
"""Vorticity snapshots and tip (or force) history of a flow-structure run.

Usage: /usr/bin/python3 scripts/plot_fsi.py RUN_DIR [--time T | --times T1 T2 ...]
           [--vmax 5] [--xlim -1 4] [--ylim -1.5 1.5] [--levels 41] [--out DIR]

RUN_DIR is made by `piezoflag run` of a case with a grid fluid and field_dt > 0: it
holds fields.h5 (/fluid/xc, /fluid/yc, /fluid/time, /fluid/vorticity (n, ny, nx); for
a flag also /time, /x, /y (n, N+1)), timeseries.csv and config.toml.

Writes into RUN_DIR (or DIR):
  vorticity.png             the last snapshot (no --time/--times), or
  vorticity_t<T>.png        --time T, the stored snapshot nearest to T, or
  vorticity_t<T1>_t<T2>.png --times T1 T2 ...: a row of panels, one per time;
  tip_history.png           tip_y and tip_x against t (a run with a flag), or
  force_history.png         cd and cl against t (no flag: e.g. a rigid cylinder).
Filled vorticity contours (RdBu_r, clipped at +-vmax), the flag as a thick black line
(beam snapshot nearest in time), cylinders from config.toml filled grey. Prints the paths
it wrote; exits non-zero with a message when a file or dataset is missing.
"""
import argparse
import os
import sys

import matplotlib
import numpy as np

# The repository's python/ (piezoflag.read_run), also without the set-up's .pth file.
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import piezoflag  # noqa: E402  (reads fields.h5 without a lock: runs still going too)

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def fail(msg):
    sys.exit(f"plot_fsi.py: error: {msg}")


def need(group, name, path, prefix=""):
    if name not in group:
        fail(f"{path}: dataset '/{prefix}{name}' is missing")
    return group[name]


def load_fields(run):
    """Grid, fluid times and (if the run has a flag) beam times and node positions."""
    path = run.path("fields.h5")
    if not os.path.isfile(path):
        fail(f"{path} not found (run with field_dt > 0)")
    try:
        f = run.fields()
    except OSError as e:
        fail(f"cannot open {path}: {e}")
    if not f.fluid:
        fail(f"{path}: group '/fluid' is missing (not a grid-fluid run?)")
    d = {k: need(f.fluid, k, path, "fluid/")[()] for k in ("xc", "yc", "time")}
    d["vort"] = need(f.fluid, "vorticity", path, "fluid/")
    if len(d["time"]) == 0 or d["vort"].shape[0] == 0:
        fail(f"{path}: no fluid snapshots stored yet")
    if d["vort"].shape[1:] != (len(d["yc"]), len(d["xc"])):
        fail(f"{path}: /fluid/vorticity has shape {d['vort'].shape}, expected "
             f"(n, {len(d['yc'])}, {len(d['xc'])})")
    d["has_beam"] = any(k in f.flag for k in ("time", "x", "y"))  # without_beam(): none
    if d["has_beam"]:
        d["bt"], d["bx"], d["by"] = (need(f.flag, k, path)[()] for k in ("time", "x", "y"))
    d["file"] = f
    return d


def load_cylinders(run):
    """(center, diameter) of every [[body]] kind = "cylinder" in RUN_DIR/config.toml."""
    if not run.has("config.toml"):
        return []
    try:
        bodies = run.config.get("body", [])
    except RuntimeError:  # Python < 3.11: no cylinders drawn
        return []
    return [(b["center"], b["diameter"]) for b in bodies
            if b.get("kind") == "cylinder" and "center" in b and "diameter" in b]


def crop(c, lo, hi):
    """Index slice of the coordinates c covering [lo, hi], one extra point each side."""
    i0 = max(np.searchsorted(c, lo) - 1, 0)
    i1 = min(np.searchsorted(c, hi, side="right") + 1, len(c))
    if i1 - i0 < 2:
        fail(f"window [{lo}, {hi}] lies outside the grid [{c[0]:g}, {c[-1]:g}]")
    return slice(i0, i1)


def draw_panel(ax, d, cyls, k, args):
    """Vorticity of fluid snapshot k on ax, with the flag and bodies; returns the contours."""
    sx, sy = crop(d["xc"], *args.xlim), crop(d["yc"], *args.ylim)
    w = np.clip(d["vort"][k, sy, sx], -args.vmax, args.vmax)
    levels = np.linspace(-args.vmax, args.vmax, args.levels)
    cs = ax.contourf(d["xc"][sx], d["yc"][sy], w, levels=levels, cmap="RdBu_r")
    t = d["time"][k]
    for (cx, cy), dia in cyls:
        ax.add_patch(plt.Circle((cx, cy), dia / 2, fc="0.75", ec="k", lw=1.2, zorder=3))
    if d["has_beam"] and len(d["bt"]) > 0:
        b = int(np.argmin(np.abs(d["bt"] - t)))
        ax.plot(d["bx"][b], d["by"][b], "k-", lw=3, solid_capstyle="round", zorder=4)
    ax.set_xlim(args.xlim)
    ax.set_ylim(args.ylim)
    ax.set_aspect("equal")
    ax.set_xlabel("$x$")
    ax.set_title(f"$t = {t:.3g}$")
    return cs


def plot_vorticity(d, cyls, args, out):
    times = args.times or ([args.time] if args.time is not None else [None])
    ks = [len(d["time"]) - 1 if t is None else int(np.argmin(np.abs(d["time"] - t)))
          for t in times]
    n = len(ks)
    aspect = (args.ylim[1] - args.ylim[0]) / (args.xlim[1] - args.xlim[0])
    fig, axs = plt.subplots(1, n, figsize=(4.5 * n + 1.2, 4.5 * aspect + 1.0),
                            sharey=True, squeeze=False, constrained_layout=True)
    for ax, k in zip(axs[0], ks):
        cs = draw_panel(ax, d, cyls, k, args)
    axs[0][0].set_ylabel("$y$")
    cb = fig.colorbar(cs, ax=axs[0].tolist(), shrink=0.8, pad=0.02)
    cb.set_label(r"$\omega$")
    cb.set_ticks(np.linspace(-args.vmax, args.vmax, 5))
    name = "vorticity" if times == [None] else "vorticity_" + "_".join(f"t{t:g}" for t in times)
    path = os.path.join(out, name + ".png")
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return path


def read_csv(run):
    """Path and {column: values} of RUN_DIR/timeseries.csv (piezoflag.read_run)."""
    path = run.path("timeseries.csv")
    if not os.path.isfile(path):
        fail(f"{path} not found")
    try:
        ts = run.timeseries
    except ValueError as e:
        fail(f"{path}: {e}")
    if len(ts) == 0:
        fail(f"{path} has no data rows")
    if "t" not in ts.columns:
        fail(f"{path}: column 't' is missing")
    return path, {c: ts[c].to_numpy(dtype=float) for c in ts.columns}


def history_panels(path, c, has_beam):
    """Columns per panel and file name: tip_y, tip_x for a flag, else cd, cl (or None)."""
    if has_beam:
        for name in ("tip_y", "tip_x"):
            if name not in c:
                fail(f"{path}: column '{name}' is missing")
        panels, fname = [["tip_y"], ["tip_x"]], "tip_history.png"
    else:  # cd, cl of body 1; body2_cd, body2_cl, ... of the others
        panels = [[n for n in c if n == s or n.endswith("_" + s)] for s in ("cd", "cl")]
        panels, fname = [q for q in panels if q], "force_history.png"
        if not panels:
            print(f"{path}: no tip_x/tip_y or cd/cl columns; no history plot")
            return None, None
    return panels, fname


def plot_history(c, panels, fname, out):
    fig, axs = plt.subplots(len(panels), 1, figsize=(7, 2.2 * len(panels) + 0.6),
                            sharex=True, squeeze=False, constrained_layout=True)
    for ax, names in zip(axs[:, 0], panels):
        for n in names:
            ax.plot(c["t"], c[n], lw=1.2, label=n)
        ax.set_ylabel(names[0] if len(names) == 1 else names[0][-2:])
        if len(names) > 1:
            ax.legend(fontsize="small")
        ax.grid(alpha=0.3)
    axs[-1, 0].set_xlabel("$t$")
    out_path = os.path.join(out, fname)
    fig.savefig(out_path, dpi=150)
    plt.close(fig)
    return out_path


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("run", help="run directory (fields.h5, timeseries.csv)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--time", type=float, help="snapshot time (nearest stored); default: last")
    g.add_argument("--times", type=float, nargs="+", help="several times: a row of panels")
    p.add_argument("--vmax", type=float, default=5.0, help="colour limit |omega| (default 5)")
    p.add_argument("--levels", type=int, default=41, help="contour levels (default 41)")
    p.add_argument("--xlim", type=float, nargs=2, default=[-1.0, 4.0], metavar=("X0", "X1"))
    p.add_argument("--ylim", type=float, nargs=2, default=[-1.5, 1.5], metavar=("Y0", "Y1"))
    p.add_argument("--out", help="output directory (default: RUN_DIR)")
    args = p.parse_args()
    if not os.path.isdir(args.run):
        fail(f"run directory {args.run} not found")
    if args.vmax <= 0 or args.levels < 2:
        fail("--vmax must be > 0 and --levels >= 2")
    if args.xlim[0] >= args.xlim[1] or args.ylim[0] >= args.ylim[1]:
        fail("--xlim and --ylim need X0 < X1 and Y0 < Y1")
    out = args.out or args.run
    os.makedirs(out, exist_ok=True)
    run = piezoflag.read_run(args.run)
    d, (csv_path, cols) = load_fields(run), read_csv(run)  # check inputs first
    panels, fname = history_panels(csv_path, cols, d["has_beam"])
    print(plot_vorticity(d, load_cylinders(run), args, out))
    if panels:
        print(plot_history(cols, panels, fname, out))


if __name__ == "__main__":
    main()
