#!/usr/bin/env python3
"""Work–precision plot of `piezoflag bench structure`.

Usage: /usr/bin/python3 scripts/plot_work_precision.py DIR/work_precision.csv
Writes work_precision.png beside the CSV.
"""
import os
import sys

import matplotlib

# The repository's python/ (piezoflag.read_table), also without the set-up's .pth file.
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import piezoflag  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(path):
    table = piezoflag.read_table(path)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for method, marker in (("ida", "o-"), ("fixed_step", "s-")):
        pts = table[(table["method"] == method) & (table["status"] == "complete")]
        err, cpu = pts["err_semi"].to_numpy(float), pts["cpu_s"].to_numpy(float)
        ax.loglog(err, cpu, marker, label=method)
        for setting, e, c in zip(pts["setting"].to_numpy(float), err, cpu):
            ax.annotate(f"{setting:.0e}", (e, c), fontsize=7,
                        textcoords="offset points", xytext=(4, 4))
    ax.axvline(1e-4, color="grey", ls=":", label="err = 1e-4")
    ax.set_xlabel(r"max $|y(0.5,t) - y_{exact}| / a$ over $t \in [0, 20]$")
    ax.set_ylabel("CPU time [s]")
    ax.set_title("Pinned–pinned piezoelectric beam (paper A.2.2), N = 150")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    out = os.path.join(os.path.dirname(path), "work_precision.png")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(out)


if __name__ == "__main__":
    main(sys.argv[1])
