#!/usr/bin/env python3
"""Centreline profiles of a lid-driven cavity run against Ghia, Ghia & Shin (1982).

Usage: /usr/bin/python3 scripts/plot_cavity.py RUN_DIR RE
RUN_DIR holds line_u_vertical.csv and line_v_horizontal.csv (examples/cavity_re*.toml);
RE is 100 or 1000. Writes RUN_DIR/cavity_centrelines.png and prints the max deviations
(from the line samples, interpolated linearly to Ghia's points).
"""
import os
import sys

import matplotlib
import numpy as np

# The repository's python/ (piezoflag.read_run), also without the set-up's .pth file.
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import piezoflag  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
GHIA = os.path.join(HERE, "..", "src", "validation", "data", "ghia1982_cavity.csv")


def ghia(table, re):
    """(coord, value) rows of Ghia's table `table` at `re`, sorted by coord."""
    g = piezoflag.read_table(GHIA, comment="#")
    g = g[(g["table"] == table) & (g["re"] == re)].sort_values("coord")
    return g[["coord", "value"]].to_numpy(dtype=float)


def main(run, re):
    lines = piezoflag.read_run(run).lines  # line_<name>.csv: columns x, y, u, v, p
    for name in ("u_vertical", "v_horizontal"):
        if name not in lines:
            sys.exit(f"plot_cavity.py: {os.path.join(run, 'line_' + name + '.csv')} not found")
    u = lines["u_vertical"][["x", "y", "u", "v", "p"]].to_numpy(dtype=float)
    v = lines["v_horizontal"][["x", "y", "u", "v", "p"]].to_numpy(dtype=float)
    gu, gv = ghia("u_vertical", re), ghia("v_horizontal", re)
    du = np.max(np.abs(np.interp(gu[:, 0], u[:, 1], u[:, 2]) - gu[:, 1]))
    dv = np.max(np.abs(np.interp(gv[:, 0], v[:, 0], v[:, 3]) - gv[:, 1]))
    print(f"max |u - u_Ghia| = {du:.4f}, max |v - v_Ghia| = {dv:.4f} (lid speed 1)")
    fig, ax = plt.subplots(1, 2, figsize=(9, 4))
    ax[0].plot(u[:, 2], u[:, 1], "-", label="piezoflag")
    ax[0].plot(gu[:, 1], gu[:, 0], "o", mfc="none", label="Ghia et al. 1982")
    ax[0].set_xlabel("u(0.5, y)")
    ax[0].set_ylabel("y")
    ax[1].plot(v[:, 0], v[:, 3], "-", label="piezoflag")
    ax[1].plot(gv[:, 0], gv[:, 1], "o", mfc="none", label="Ghia et al. 1982")
    ax[1].set_xlabel("x")
    ax[1].set_ylabel("v(x, 0.5)")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend()
    fig.suptitle(f"lid-driven cavity, Re = {re}")
    fig.tight_layout()
    out = os.path.join(run, "cavity_centrelines.png")
    fig.savefig(out, dpi=120)
    print(out)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], int(sys.argv[2]))
