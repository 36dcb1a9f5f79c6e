#!/usr/bin/env python3
"""Work–precision plot of `piezoflag bench structure`.

Usage: /usr/bin/python3 scripts/plot_work_precision.py DIR/work_precision.csv
Writes work_precision.png beside the CSV.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(path):
    rows = list(csv.DictReader(open(path)))
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for method, marker in (("ida", "o-"), ("fixed_step", "s-")):
        pts = [r for r in rows if r["method"] == method and r["status"] == "complete"]
        err = [float(r["err_semi"]) for r in pts]
        cpu = [float(r["cpu_s"]) for r in pts]
        ax.loglog(err, cpu, marker, label=method)
        for r, e, c in zip(pts, err, cpu):
            ax.annotate(f'{float(r["setting"]):.0e}', (e, c), fontsize=7,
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
