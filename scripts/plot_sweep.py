#!/usr/bin/env python3
"""The reference paper's sweep figures from a `piezoflag sweep` directory.

Usage: /usr/bin/python3 scripts/plot_sweep.py SWEEP_DIR [--figure NAME ...] [--out DIR]

SWEEP_DIR holds sweep.csv (columns: case, one per varied key named like the key, status,
omega, amplitude, mean_deflection, cp, cp_stderr, mode, dmdK_..., wall_time; empty cells
are missing values) and case_NNNN/config.toml (each case as resolved: the fixed
parameters are read from there).

Figures (NAME: file, keys that must be varied):
  modes     fig5_modes.png         circuit.beta, circuit.omega0: response mode map
  omega0    fig6_omega0.png        circuit.omega0: frequency and amplitude against omega0
  cp-beta   fig7_cp_beta.png       circuit.beta: Cp and Cp_1 (and |b_1|) against beta
  cp-ratio  fig10_cp_ratio.png     circuit.omega0: Cp against omega0/omega, and the optimal
                                   ratio against zeta with eq. 4.5
  contours  fig12_cp_contours.png  circuit.beta, circuit.omega0: Cp contours, optimum
                                   omega0 per beta, the zeta = 1 line; best RLC vs RC
  heave     fig14_heave.png        flag.heave.omega: |y_tip|/A against the forcing
                                   frequency, simulation against the closed form (A4)
Default: every figure the varied keys allow (only heave when flag.heave.omega is varied:
a forced-heave sweep has no flow). Varied keys a figure does not use on its
axes or as its curves (flag.stiffness first) make one panel per value. Cases whose status
is not "complete" are drawn hollow (or left out of contours) and counted in the title.
Writes PNGs (dpi 150) into SWEEP_DIR (or DIR), prints one line per figure; exit 2 with a
message when sweep.csv, a column or a needed varied key is missing.
"""
import argparse
import math
import os
import sys
import tomllib

# The repository's python/ (piezoflag.read_sweep), also without the set-up's .pth file.
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import piezoflag  # noqa: E402

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

BETA, OMEGA0, STIFFNESS, HEAVE = ("circuit.beta", "circuit.omega0", "flag.stiffness",
                                  "flag.heave.omega")

# name -> (file, varied keys it needs)
FIGURES = {
    "modes": ("fig5_modes.png", (BETA, OMEGA0)),
    "omega0": ("fig6_omega0.png", (OMEGA0,)),
    "cp-beta": ("fig7_cp_beta.png", (BETA,)),
    "cp-ratio": ("fig10_cp_ratio.png", (OMEGA0,)),
    "contours": ("fig12_cp_contours.png", (BETA, OMEGA0)),
    "heave": ("fig14_heave.png", (HEAVE,)),
}

# Mode markers and colours as the paper's figures 5 and 6: flutter modes green triangles
# (symmetric up, asymmetric down, lime), small deflection a red diamond.
MODE_STYLE = {
    "straight": ("o", "black", "straight (S)"),
    "small-deflection": ("D", "red", "small deflection (SD)"),
    "large-deflection": ("s", "blue", "large deflection (LD)"),
    "symmetric-flutter": ("^", "green", "symmetric flutter (SF)"),
    "asymmetric-flutter": ("v", "limegreen", "asymmetric flutter (AF)"),
    "irregular": ("X", "purple", "irregular"),
    "forced": ("*", "grey", "forced (heaving clamp)"),
}
UNKNOWN_MODE = ("o", "0.6", "no mode")

# Case-file keys as symbols (all non-dimensional).
SYMBOL = {
    BETA: r"\beta", OMEGA0: r"\omega_0", STIFFNESS: "K^*", HEAVE: r"\bar\omega",
    "circuit.alpha": r"\alpha", "flag.mass_ratio": "m^*", "flag.n_segments": "N",
    "flag.heave.amplitude": "A", "flag.froude": "Fr", "fluid.re": "Re",
}


def fail(msg):
    print(f"plot_sweep.py: error: {msg}", file=sys.stderr)
    sys.exit(2)


def to_value(v):
    """A sweep.csv cell as the figures want it: a float (NaN for an empty cell), else the
    string."""
    if isinstance(v, str):
        if v == "":
            return math.nan
        try:
            return float(v)
        except ValueError:
            return v
    return float(v)


def fmt_value(v):
    return f"{v:g}" if isinstance(v, float) else str(v)


def key_symbol(key):
    return f"${SYMBOL[key]}$" if key in SYMBOL else key


def key_equals(key, v):
    return f"${SYMBOL[key]} = {fmt_value(v)}$" if key in SYMBOL else f"{key} = {fmt_value(v)}"


# ---------------------------------------------------------------------------------------
# Reading a sweep directory
# ---------------------------------------------------------------------------------------

class Sweep:
    """sweep.csv as rows of {column: value} (numbers as floats, empty cells NaN, status and
    mode as text), the varied keys, and the cases' config.toml: piezoflag.read_sweep's
    table, in the rows the figures below walk over."""

    def __init__(self, path):
        try:
            self.data = piezoflag.read_sweep(path)
        except (OSError, ValueError) as e:
            fail(str(e))
        self.dir = path
        table = self.data.table
        self.columns = list(table.columns)
        self.varied = self.data.varied
        self.rows = []
        for rec in table.to_dict("records"):
            row = {c: (v if c in piezoflag.sweepdir.TEXT_COLUMNS else to_value(v))
                   for c, v in rec.items()}
            row["case"] = int(row["case"])
            self.rows.append(row)
        self._configs = {}

    def need_columns(self, figure, *cols):
        missing = [c for c in cols if c not in self.columns]
        if missing:
            fail(f"figure '{figure}' needs column(s) {', '.join(missing)} in "
                 f"{os.path.join(self.dir, 'sweep.csv')}")

    def config(self, row):
        """The case's config.toml as a dict ({} when it is not there)."""
        i = row["case"]
        if i not in self._configs:
            try:
                self._configs[i] = self.data.run(i).config
            except (OSError, tomllib.TOMLDecodeError):
                self._configs[i] = {}
        return self._configs[i]

    def param(self, rows, key):
        """A parameter of the cases: the varied value, else config.toml of the first case of
        `rows` that has one (the fixed parameters are the same in every case)."""
        if key in self.varied:
            return rows[0][key]
        for row in list(rows) + self.rows:
            node = self.config(row)
            for part in key.split("."):
                node = node.get(part) if isinstance(node, dict) else None
            if node is not None:
                return node
        fail(f"{key} is not in any case's config.toml under {self.dir} "
             f"(needed for this figure)")

    def fixed_text(self, keys):
        """'m* = 1, alpha = 0.9' for those of `keys` that are not varied and are known."""
        parts = []
        for key in keys:
            if key in self.varied:
                continue
            for row in self.rows:
                node = self.config(row)
                for part in key.split("."):
                    node = node.get(part) if isinstance(node, dict) else None
                if node is not None:
                    parts.append(key_equals(key, float(node) if isinstance(node, (int, float))
                                            else node))
                    break
        return ", ".join(parts)


def complete(row):
    return row["status"] == "complete"


def num(row, col):
    v = row.get(col, math.nan)
    return v if isinstance(v, float) else math.nan


def group(rows, keys):
    """[(values, rows)] per combination of `keys`, sorted by the values."""
    out = {}
    for r in rows:
        out.setdefault(tuple(r[k] for k in keys), []).append(r)
    return sorted(out.items(), key=lambda kv: [(isinstance(v, str), v) for v in kv[0]])


def panel_keys(sweep, used):
    """The varied keys a figure does not use: one panel per combination, K* first."""
    rest = [k for k in sweep.varied if k not in used]
    return sorted(rest, key=lambda k: k != STIFFNESS)


def panel_label(keys, values):
    return ", ".join(key_equals(k, v) for k, v in zip(keys, values))


def plain_label(keys, values):
    return " ".join(f"{k}={fmt_value(v)}" for k, v in zip(keys, values)) or "all cases"


def not_complete_note(rows, shown="hollow"):
    bad = sum(not complete(r) for r in rows)
    return f" ({bad} of {len(rows)} cases not complete: {shown})" if bad else ""


def sort_by(rows, key):
    return sorted(rows, key=lambda r: r[key])


# ---------------------------------------------------------------------------------------
# Formulas
# ---------------------------------------------------------------------------------------

def heave_tip_transfer(omega, m_star, K_star, alpha, beta, omega0):
    """Tip transfer Y(1) of the heaved cantilever, closed form (A4), numpy (any shape).

    The same few lines as src/model/analytic.cpp: the circuit's denominator
    beta (omega0^2 - omega^2) + i omega, the effective complex stiffness
    K_eff = K [1 - alpha^2 beta omega^2 / denominator], kappa^4 = omega^2 / (m K_eff)
    (the corrected A3; m = flag.mass_ratio as in the code's linear model), the principal
    fourth root (Re kappa > 0, as std::sqrt(std::sqrt(.))), then
    Y(1) = (cos kappa + cosh kappa) / (cos kappa cosh kappa + 1). omega = 0 gives 1.
    """
    w = np.asarray(omega, dtype=float)
    den = beta * (omega0 ** 2 - w ** 2) + 1j * w
    with np.errstate(divide="ignore", invalid="ignore"):
        K_eff = K_star * (1 - alpha ** 2 * beta * w ** 2 / den)
        k = np.sqrt(np.sqrt(w ** 2 / (m_star * K_eff)))
    k = np.where(w == 0, 0, k)  # the static limit: rigid translation
    return (np.cos(k) + np.cosh(k)) / (np.cos(k) * np.cosh(k) + 1)


def optimal_ratio(zeta, branch):
    """Eq. 4.5, (omega0/omega)_opt = 1/sqrt(1 + 2 zeta^2 -/+ 2 zeta sqrt(1 + zeta^2)).

    1 + 2 z^2 + 2 z sqrt(1 + z^2) = (z + sqrt(1 + z^2))^2, so the two signs are
    sqrt(1 + z^2) + z (minus sign, underdamped RLC optima, 2.414 at zeta = 1) and
    sqrt(1 + z^2) - z (plus sign, -> 0 as zeta -> infinity: the RC optima)."""
    z = np.asarray(zeta, dtype=float)
    return np.sqrt(1 + z * z) + (z if branch == "rlc" else -z)


# ---------------------------------------------------------------------------------------
# Drawing helpers
# ---------------------------------------------------------------------------------------

def omega0_scale(values):
    """Linear, log, or symmetric-log (omega0 = 0 present, positive values over a decade)."""
    v = np.asarray([x for x in values if isinstance(x, float) and np.isfinite(x)])
    pos = v[v > 0]
    if pos.size == 0 or pos.max() / pos.min() < 10:
        return ("linear", {})
    if (v == 0).any():
        return ("symlog", {"linthresh": float(pos.min()), "linscale": 0.5})
    return ("log", {})


def set_scale(ax, axis, scale, values=None):
    """Apply an omega0_scale; with `values`, limits that show every point and, on a
    symmetric-log axis, no negative decade."""
    name, kw = scale
    (ax.set_xscale if axis == "x" else ax.set_yscale)(name, **kw)
    v = np.asarray([x for x in values or [] if isinstance(x, float) and np.isfinite(x)])
    if v.size and name == "symlog":
        (ax.set_xlim if axis == "x" else ax.set_ylim)(-0.4 * kw["linthresh"], 1.4 * v.max())


def outside_legend(ax, handles=None, labels=None, **kw):
    """A legend to the right of the axes (constrained layout makes room for it)."""
    if handles is None:
        handles, labels = ax.get_legend_handles_labels()
    if handles:
        ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7,
                  borderaxespad=0.0, **kw)


def mode_style(mode):
    return MODE_STYLE.get(mode, UNKNOWN_MODE)


def mode_scatter(ax, x, y, rows, size=60, zorder=3):
    """One marker per case in its mode's shape and colour; not complete: hollow."""
    points = {}
    for xi, yi, r in zip(x, y, rows):
        if np.isfinite(xi) and np.isfinite(yi):
            points.setdefault((r.get("mode") or "", complete(r)), []).append((xi, yi))
    for (m, done), xy in points.items():
        marker, colour, _ = mode_style(m)
        ax.scatter(*zip(*xy), s=size, marker=marker, facecolors=colour if done else "none",
                   edgecolors=colour, linewidths=1.2, zorder=zorder)
    return {m for m, _ in points}


def mode_legend(ax, seen, any_failed, outside=True):
    handles = [Line2D([], [], ls="none", marker=mode_style(m)[0], color=mode_style(m)[1],
                      markersize=7, label=mode_style(m)[2])
               for m in list(MODE_STYLE) + sorted(seen - set(MODE_STYLE)) if m in seen]
    if any_failed:
        handles.append(Line2D([], [], ls="none", marker="o", markerfacecolor="none",
                              color="0.3", markersize=7, label="not complete (hollow)"))
    if handles and outside:
        outside_legend(ax, handles, [h.get_label() for h in handles], title="mode")
    elif handles:
        ax.legend(handles=handles, fontsize=7, loc="best")


def subplots(nrows, ncols, w=4.6, h=3.6, **kw):
    return plt.subplots(nrows, ncols, figsize=(w * ncols + 0.6, h * nrows + 0.8),
                        squeeze=False, constrained_layout=True, **kw)


def colours(n):
    return [plt.get_cmap("viridis")(x) for x in np.linspace(0.0, 0.9, max(n, 1))]


def finish(fig, sweep, title, name, out, fixed_keys):
    fixed = sweep.fixed_text(fixed_keys)
    fig.suptitle(title + (f"\n{fixed}" if fixed else ""), fontsize=11)
    path = os.path.join(out, FIGURES[name][0])
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return path


FIXED_FLOW = ("flag.stiffness", "flag.mass_ratio", "circuit.alpha", "circuit.beta",
              "circuit.omega0", "fluid.re")


def cp_errorbar(ax, x, rows, colour, label, marker="o"):
    """Cp with its standard error (where known), hollow markers for incomplete cases."""
    y = np.array([num(r, "cp") for r in rows])
    err = np.array([num(r, "cp_stderr") for r in rows])
    ok = np.isfinite(x) & np.isfinite(y)
    ax.errorbar(x[ok], y[ok], yerr=np.where(np.isfinite(err), err, 0)[ok], color=colour,
                marker="none", lw=1.3, capsize=2, label=label)
    for xi, yi, r in zip(x[ok], y[ok], np.array(rows, dtype=object)[ok]):
        ax.plot([xi], [yi], marker=marker, color=colour, ls="none",
                markerfacecolor=colour if complete(r) else "none")
    return y


# ---------------------------------------------------------------------------------------
# Figure 5: response modes in the (beta, omega0) plane
# ---------------------------------------------------------------------------------------

def fig_modes(sweep, out):
    sweep.need_columns("modes", "mode")
    pk = panel_keys(sweep, (BETA, OMEGA0))
    panels = group(sweep.rows, pk)
    fig, axs = subplots(1, len(panels))
    seen = set()
    for ax, (vals, rows) in zip(axs[0], panels):
        x = np.array([r[BETA] for r in rows])
        y = np.array([r[OMEGA0] for r in rows])
        seen |= mode_scatter(ax, x, y, rows, size=80)
        ax.set_xscale("log")
        set_scale(ax, "y", omega0_scale(y), list(y))
        ax.set_xlabel(r"$\beta$ (-)")
        ax.set_ylabel(r"$\omega_0$ (-)")
        ax.set_title((panel_label(pk, vals) or "all cases") + not_complete_note(rows),
                     fontsize=9)
        ax.grid(True, which="major", alpha=0.3)
    mode_legend(axs[0][-1], seen, any(not complete(r) for r in sweep.rows))
    return finish(fig, sweep, r"Response modes in the $\beta$–$\omega_0$ plane (paper fig. 5)",
                  "modes", out, FIXED_FLOW)


# ---------------------------------------------------------------------------------------
# Figure 6: frequency and amplitude against omega0
# ---------------------------------------------------------------------------------------

def fig_omega0(sweep, out):
    sweep.need_columns("omega0", "omega", "amplitude", "mode")
    lk = [BETA] if BETA in sweep.varied else []
    pk = panel_keys(sweep, [OMEGA0] + lk)
    panels = group(sweep.rows, pk)
    fig, axs = subplots(2, len(panels), sharex="col")
    seen = set()
    for col, (vals, rows) in enumerate(panels):
        lines = group(rows, lk)
        cols = colours(len(lines))
        for c, (lv, lrows) in zip(cols, lines):
            lrows = sort_by(lrows, OMEGA0)
            x = np.array([r[OMEGA0] for r in lrows])
            for ax, q in ((axs[0][col], "omega"), (axs[1][col], "amplitude")):
                y = np.array([num(r, q) for r in lrows])
                ok = np.isfinite(y)
                ax.plot(x[ok], y[ok], "-", color=c, lw=1.2,
                        label=panel_label(lk, lv) if lk else None)
                seen |= mode_scatter(ax, x, y, lrows, size=45)
        w0 = np.array([r[OMEGA0] for r in rows])
        scale = omega0_scale(w0)
        top, bottom = axs[0][col], axs[1][col]
        grid = np.linspace(np.nanmin(w0), np.nanmax(w0), 200)
        ymax = np.nanmax([num(r, "omega") for r in rows] + [0.0])
        keep = grid <= 1.2 * ymax if ymax > 0 else grid >= 0
        top.plot(grid[keep], grid[keep], "k:", lw=1, label=r"$\omega = \omega_0$ (lock-in)")
        for ax in (top, bottom):
            set_scale(ax, "x", scale, list(w0))
            ax.grid(True, alpha=0.3)
        top.set_ylabel(r"$\omega$ (-), dominant tip frequency")
        bottom.set_ylabel(r"$A$ (-), tip peak to peak")
        bottom.set_xlabel(r"$\omega_0$ (-)")
        top.set_title((panel_label(pk, vals) or "all cases") + not_complete_note(rows),
                      fontsize=9)
    outside_legend(axs[0][-1])
    mode_legend(axs[1][-1], seen, any(not complete(r) for r in sweep.rows))
    return finish(fig, sweep, r"Flapping frequency and amplitude against $\omega_0$ "
                  "(paper fig. 6)", "omega0", out, FIXED_FLOW)


# ---------------------------------------------------------------------------------------
# Figure 7: Cp and Cp_1 against beta
# ---------------------------------------------------------------------------------------

def fig_cp_beta(sweep, out):
    sweep.need_columns("cp-beta", "cp", "omega")
    has_dmd = "dmd1_cp" in sweep.columns
    lk = [OMEGA0] if OMEGA0 in sweep.varied else []
    pk = panel_keys(sweep, [BETA] + lk)
    panels = group(sweep.rows, pk)
    fig, axs = subplots(2, len(panels), sharex="col")
    for col, (vals, rows) in enumerate(panels):
        top, bottom = axs[0][col], axs[1][col]
        lines = group(rows, lk)
        peak = None  # (Cp, beta, omega beta, colour) of the panel's best case
        for c, (lv, lrows) in zip(colours(len(lines)), lines):
            lrows = sort_by(lrows, BETA)
            x = np.array([r[BETA] for r in lrows])
            y = cp_errorbar(top, x, lrows, c, panel_label(lk, lv) if lk else "$C_p$")
            if has_dmd:
                y1 = np.array([num(r, "dmd1_cp") for r in lrows])
                ok = np.isfinite(y1)
                top.plot(x[ok], y1[ok], "--s", color=c, markerfacecolor="none", ms=5, lw=1)
                b1 = np.array([num(r, "dmd1_amplitude") for r in lrows])
                ok = np.isfinite(b1)
                bottom.plot(x[ok], b1[ok], "-o", color=c, ms=4)
            if np.isfinite(y).any():
                i = int(np.nanargmax(y))
                if peak is None or y[i] > peak[0]:
                    peak = (y[i], x[i], num(lrows[i], "omega") * x[i], c)
        if peak is not None:
            # The paper's optimum sits at omega beta ~ 0.22: say where this one is.
            top.annotate(rf"max: $\beta$ = {peak[1]:.3g}, $\omega\beta$ = {peak[2]:.3g}",
                         (peak[1], peak[0]), textcoords="offset points", xytext=(6, 4),
                         fontsize=7)
        for ax in (top, bottom):
            ax.set_xscale("log")
            ax.grid(True, which="major", alpha=0.3)
        top.set_ylabel(r"$C_p$ (-)")
        bottom.set_ylabel(r"$|b_1|$ (-), leading DMD mode amplitude")
        bottom.set_xlabel(r"$\beta$ (-)")
        if not has_dmd:
            bottom.text(0.5, 0.5, "no DMD columns in sweep.csv", ha="center",
                        transform=bottom.transAxes)
        top.set_title((panel_label(pk, vals) or "all cases") + not_complete_note(rows),
                      fontsize=9)
    handles, labels = axs[0][-1].get_legend_handles_labels()
    handles += [Line2D([], [], color="0.3", marker="o"),
                Line2D([], [], color="0.3", marker="s", mfc="none", ls="--")]
    labels += ["solid: $C_p$ (whole signal)", "dashed: $C_{p,1}$ (leading DMD mode)"]
    outside_legend(axs[0][-1], handles if lk else handles[1:], labels if lk else labels[1:])
    return finish(fig, sweep, r"Efficiency against $\beta$ (paper fig. 7)", "cp-beta", out,
                  FIXED_FLOW)


# ---------------------------------------------------------------------------------------
# Figure 10: Cp against omega0/omega; the optimal ratio against zeta
# ---------------------------------------------------------------------------------------

def best_case(rows):
    """The complete case with the largest Cp, or None."""
    ok = [r for r in rows if complete(r) and np.isfinite(num(r, "cp"))]
    return max(ok, key=lambda r: num(r, "cp")) if ok else None


def fig_cp_ratio(sweep, out):
    sweep.need_columns("cp-ratio", "cp", "omega")
    lk = [BETA] if BETA in sweep.varied else []
    pk = panel_keys(sweep, [OMEGA0] + lk)
    panels = group(sweep.rows, pk)
    fig, axs = subplots(1, len(panels) + 1)
    optima = []  # (panel label, zeta, ratio)
    for col, (vals, rows) in enumerate(panels):
        ax = axs[0][col]
        lines = group(rows, lk)
        for c, (lv, lrows) in zip(colours(len(lines)), lines):
            beta = float(sweep.param(lrows, BETA))
            lrows = sort_by(lrows, OMEGA0)
            rlc = [r for r in lrows if r[OMEGA0] > 0]
            x = np.array([r[OMEGA0] / num(r, "omega") if num(r, "omega") > 0 else np.nan
                          for r in rlc])
            cp_errorbar(ax, x, rlc, c, panel_label([BETA], [beta]), marker="o")
            rc = [r for r in lrows if r[OMEGA0] == 0 and np.isfinite(num(r, "cp"))]
            if rc:
                ax.axhline(num(rc[0], "cp"), color=c, ls=":", lw=1)
            best = best_case(lrows)
            if best is None:
                continue
            # The peak filled and large; omega0 = 0 as optimum means zeta = infinity.
            if best[OMEGA0] > 0 and num(best, "omega") > 0:
                ratio = best[OMEGA0] / num(best, "omega")
                ax.plot([ratio], [num(best, "cp")], "o", color=c, ms=10, zorder=4)
                optima.append((plain_label(pk + [BETA], list(vals) + [beta]),
                               1 / (2 * beta * best[OMEGA0]), ratio, panel_label(pk, vals)))
            else:
                optima.append((plain_label(pk + [BETA], list(vals) + [beta]), math.inf, 0.0,
                               panel_label(pk, vals)))
        ax.axvline(1.0, color="k", lw=0.8, ls="--")
        ax.set_xscale("log")
        ax.set_xlabel(r"$\omega_0/\omega$ (-)")
        ax.set_ylabel(r"$C_p$ (-)")
        ax.grid(True, which="major", alpha=0.3)
        ax.set_title((panel_label(pk, vals) or "all cases") + not_complete_note(rows),
                     fontsize=9)
    handles, labels = axs[0][-2].get_legend_handles_labels()
    handles += [Line2D([], [], color="0.4", ls=":"),
                Line2D([], [], color="0.4", marker="o", ms=9, ls="none")]
    labels += [r"dotted: RC ($\omega_0 = 0$)", r"peak over $\omega_0$ (filled)"]
    outside_legend(axs[0][-2], handles, labels)
    draw_zeta_panel(axs[0][-1], optima)
    for lab, z, r, _ in optima:
        print(f"  {lab}: zeta = {z:.4g}, (omega0/omega)_opt = {r:.4g}")
    return finish(fig, sweep, r"Efficiency against the frequency ratio (paper fig. 10)",
                  "cp-ratio", out, FIXED_FLOW)


def draw_zeta_panel(ax, optima):
    """(omega0/omega)_opt against zeta: the optima and both branches of eq. 4.5."""
    finite = [z for _, z, _, _ in optima if np.isfinite(z)]
    lo = min([0.01] + [0.5 * z for z in finite])
    hi = max([100.0] + [2 * z for z in finite])
    z = np.geomspace(lo, hi, 400)
    ax.plot(z, optimal_ratio(z, "rlc"), "k-", lw=1.5,
            label=r"(4.5), $-$: $\sqrt{1+\zeta^2}+\zeta$")
    ax.plot(z, optimal_ratio(z, "rc"), "k--", lw=1.2,
            label=r"(4.5), $+$: $\sqrt{1+\zeta^2}-\zeta$")
    ax.axvline(1.0, color="0.5", lw=0.8, ls=":")
    ax.text(1.05, 0.02, r"$\zeta = 1$", transform=ax.get_xaxis_transform(), fontsize=7)
    labels = sorted({p for _, _, _, p in optima})
    markers = "os^vDP*X"
    for i, lab in enumerate(labels):
        pts = [(zz, r) for _, zz, r, p in optima if p == lab]
        fin = [(zz, r) for zz, r in pts if np.isfinite(zz)]
        mk = markers[i % len(markers)]
        if fin:
            ax.plot(*zip(*fin), mk, color=f"C{i}", ms=7, ls="none", label=lab or "optima")
        n_rc = len(pts) - len(fin)
        if n_rc:  # RC optima: zeta = infinity, drawn at the right edge
            ax.plot([hi] * n_rc, [0.0] * n_rc, ">", color=f"C{i}", ms=8, ls="none",
                    clip_on=False, label=(lab + ": " if lab else "") +
                    rf"RC optimum ($\zeta = \infty$) $\times${n_rc}")
    ax.set_xscale("log")
    ax.set_xlim(lo, hi)
    top = max([3.0] + [1.2 * r for _, _, r, _ in optima])
    ax.set_ylim(0, top)
    ax.set_xlabel(r"$\zeta = 1/(2\beta\omega_0)$ (-)")
    ax.set_ylabel(r"$(\omega_0/\omega)_{opt}$ (-)")
    ax.set_title("optimum per $\\beta$ against the damping ratio", fontsize=9)
    ax.grid(True, which="major", alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")


# ---------------------------------------------------------------------------------------
# Figure 12: Cp contours in (beta, omega0)
# ---------------------------------------------------------------------------------------

def cp_grid(rows):
    """Unique betas, omega0s and the Cp of each complete case on that grid (NaN elsewhere;
    a point run twice, e.g. under another varied key folded in, gets the mean)."""
    betas = np.array(sorted({r[BETA] for r in rows}))
    w0s = np.array(sorted({r[OMEGA0] for r in rows}))
    total = np.zeros((len(w0s), len(betas)))
    count = np.zeros_like(total)
    for r in rows:
        cp = num(r, "cp")
        if complete(r) and np.isfinite(cp):
            j, i = np.searchsorted(w0s, r[OMEGA0]), np.searchsorted(betas, r[BETA])
            total[j, i] += cp
            count[j, i] += 1
    with np.errstate(invalid="ignore"):
        return betas, w0s, np.where(count > 0, total / count, np.nan)


def fig_contours(sweep, out):
    sweep.need_columns("contours", "cp")
    pk = panel_keys(sweep, (BETA, OMEGA0))
    panels = group(sweep.rows, pk)
    fig, axs = subplots(2, len(panels), h=3.8)
    for col, (vals, rows) in enumerate(panels):
        top, bottom = axs[0][col], axs[1][col]
        betas, w0s, cp = cp_grid(rows)
        if len(betas) >= 2 and len(w0s) >= 2 and np.isfinite(cp).sum() >= 3:
            vmax = np.nanmax(cp)
            levels = np.linspace(min(0.0, np.nanmin(cp)), vmax if vmax > 0 else 1.0, 21)
            cs = top.contourf(betas, w0s, np.ma.masked_invalid(cp), levels=levels,
                              cmap="viridis")
            fig.colorbar(cs, ax=top, label=r"$C_p$ (-)", format="%.3g",
                         ticks=levels[::4])
        else:
            top.text(0.5, 0.5, r"need $\geq 2$ values of $\beta$ and $\omega_0$",
                     ha="center", transform=top.transAxes)
        ok = np.array([complete(r) for r in rows])
        bx = np.array([r[BETA] for r in rows])
        wy = np.array([r[OMEGA0] for r in rows])
        top.plot(bx[ok], wy[ok], "k.", ms=2, label="cases")
        if (~ok).any():
            top.plot(bx[~ok], wy[~ok], "x", color="orange", ms=6,
                     label=f"not complete ({(~ok).sum()}, left out)")
        # The best omega0 per beta (red circles along the red trajectory).
        opt_b, opt_w, rc_cp, rlc_cp = [], [], [], []
        for i, b in enumerate(betas):
            column = cp[:, i]
            if np.isfinite(column).any():
                opt_b.append(b)
                opt_w.append(w0s[int(np.nanargmax(column))])
            rc = column[w0s == 0]
            rc_cp.append(rc[0] if rc.size else np.nan)
            rlc = column[w0s > 0]
            rlc_cp.append(np.nanmax(rlc) if np.isfinite(rlc).any() else np.nan)
        top.plot(opt_b, opt_w, "-o", color="red", mfc="none", ms=9, mew=1.6, clip_on=False,
                 zorder=4, label=r"max $C_p$ for each $\beta$")
        bl = np.geomspace(betas.min(), betas.max(), 200)
        zeta1 = 1 / (2 * bl)
        keep = zeta1 <= max(w0s.max(), 1e-300)
        top.plot(bl[keep], zeta1[keep], "k--", lw=1.2,
                 label=r"$\zeta = 1$: $\omega_0 = 1/(2\beta)$")
        top.set_xscale("log")
        set_scale(top, "y", omega0_scale(w0s.tolist()))
        top.set_xlim(betas.min(), betas.max())
        top.set_ylim(w0s.min(), w0s.max())
        top.set_xlabel(r"$\beta$ (-)")
        top.set_ylabel(r"$\omega_0$ (-)")
        top.set_title((panel_label(pk, vals) or "all cases") +
                      not_complete_note(rows, "left out, x"), fontsize=9)
        top.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2)
        bottom.plot(betas, rlc_cp, "-o", color="red", label=r"best RLC ($\omega_0 > 0$)")
        bottom.plot(betas, rc_cp, "-s", color="k", mfc="none", label=r"RC ($\omega_0 = 0$)")
        bottom.set_xscale("log")
        bottom.set_xlabel(r"$\beta$ (-)")
        bottom.set_ylabel(r"$C_p$ (-)")
        bottom.set_title(r"largest $C_p$ per $\beta$: RLC against RC", fontsize=9)
        bottom.grid(True, which="major", alpha=0.3)
        bottom.legend(fontsize=7, loc="best")
        print(f"  {plain_label(pk, vals)}: optimum omega0 per beta: " +
              ", ".join(f"{b:g}->{w:g}" for b, w in zip(opt_b, opt_w)))
    return finish(fig, sweep, r"$C_p$ in the $\beta$–$\omega_0$ plane (paper fig. 12)",
                  "contours", out, FIXED_FLOW)


# ---------------------------------------------------------------------------------------
# Figure 14: tip amplification of the heaved cantilever
# ---------------------------------------------------------------------------------------

def fig_heave(sweep, out):
    sweep.need_columns("heave", "amplitude")
    lk = [k for k in (OMEGA0, BETA, "circuit.alpha") if k in sweep.varied]
    pk = panel_keys(sweep, [HEAVE] + lk)
    panels = group(sweep.rows, pk)
    fig, axs = subplots(1, len(panels), w=6.0, h=4.2)
    for ax, (vals, rows) in zip(axs[0], panels):
        lines = group(rows, lk)
        cols = ["C0", "C3", "C2", "C1", "C4", "C5"] if len(lines) <= 6 else colours(len(lines))
        for c, (lv, lrows) in zip(cols, lines):
            lrows = sort_by(lrows, HEAVE)
            p = {k: float(sweep.param(lrows, key)) for k, key in (
                ("m_star", "flag.mass_ratio"), ("K_star", STIFFNESS), ("alpha", "circuit.alpha"),
                ("beta", BETA), ("omega0", OMEGA0))}
            A = float(sweep.param(lrows, "flag.heave.amplitude"))
            if A == 0:
                fail("flag.heave.amplitude is 0: no heave to plot")
            w = np.array([r[HEAVE] for r in lrows])
            measured = np.array([num(r, "amplitude") for r in lrows]) / (2 * abs(A))
            fine = np.linspace(0.0, 1.04 * np.nanmax(w), 4000)[1:]
            fine = np.union1d(fine, w[np.isfinite(w)])
            closed = np.abs(heave_tip_transfer(fine, **p))
            circuit = "RLC" if p["omega0"] > 0 else "RC"
            tag = f"{circuit}, " + ", ".join(key_equals(k, v) for k, v in zip(lk, lv)) \
                if lk else circuit
            ax.plot(fine, closed, "-", color=c, lw=1.2, label=f"{tag}: closed form (A4)")
            ok = np.isfinite(measured)
            done = np.array([complete(r) for r in lrows])
            ax.plot(w[ok & done], measured[ok & done], "o", color=c, ms=6,
                    label=f"{tag}: simulation")
            if (ok & ~done).any():
                ax.plot(w[ok & ~done], measured[ok & ~done], "o", color=c, mfc="none", ms=6,
                        label=f"{tag}: not complete")
            exact = np.abs(heave_tip_transfer(w, **p))
            dev = np.abs(measured / exact - 1)
            good = ok & done
            if good.any():
                i = int(np.nanargmax(np.where(good, dev, np.nan)))
                print(f"  {plain_label(pk + lk, list(vals) + list(lv))}: {good.sum()} cases, "
                      f"max |measured/closed - 1| = {dev[i]:.3g} at omega = {w[i]:g}, "
                      f"median {np.median(dev[good]):.3g}")
            if p["omega0"] > 0:
                ax.axvline(p["omega0"], color=c, ls=":", lw=0.8,
                           label=rf"{tag}: $\bar\omega = \omega_0$")
        ax.set_yscale("log")
        ax.set_xlim(left=0)
        ax.set_xlabel(r"$\bar\omega$ (-), heave frequency")
        ax.set_ylabel(r"$|y_{tip}|/A$ (-), tip amplification")
        ax.grid(True, which="both", alpha=0.25)
        ax.set_title((panel_label(pk, vals) or "") + not_complete_note(rows), fontsize=9)
        ax.legend(fontsize=7, loc="best")
    return finish(fig, sweep, "Tip amplification of the heaved cantilever (paper fig. 14)",
                  "heave", out, ("flag.mass_ratio", STIFFNESS, "circuit.alpha", BETA,
                                 "flag.heave.amplitude", "flag.n_segments"))


DRAW = {"modes": fig_modes, "omega0": fig_omega0, "cp-beta": fig_cp_beta,
        "cp-ratio": fig_cp_ratio, "contours": fig_contours, "heave": fig_heave}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="\n".join(__doc__.split("\n")[2:]))
    ap.add_argument("sweep_dir")
    ap.add_argument("--figure", action="extend", nargs="+", choices=list(FIGURES),
                    metavar="NAME", help="one or more of: " + ", ".join(FIGURES))
    ap.add_argument("--out", help="directory for the PNGs (default: SWEEP_DIR)")
    args = ap.parse_args(argv)

    sweep = Sweep(args.sweep_dir)
    allowed = [n for n, (_, keys) in FIGURES.items() if all(k in sweep.varied for k in keys)]
    if args.figure:
        names = list(dict.fromkeys(args.figure))
        for n in names:
            missing = [k for k in FIGURES[n][1] if k not in sweep.varied]
            if missing:
                fail(f"figure '{n}' needs {' and '.join(missing)} varied; this sweep varies "
                     f"{', '.join(sweep.varied) or 'nothing'}")
    else:
        # A forced-heave sweep (flag.heave.omega varied) has no flow: only figure 14 fits
        # it, whatever else it varies (the others can still be asked for by name).
        names = ["heave"] if HEAVE in sweep.varied else allowed
        if not names:
            fail(f"no figure fits this sweep: it varies {', '.join(sweep.varied) or 'nothing'}; "
                 "the figures need " + "; ".join(f"{n}: {', '.join(k)}"
                                                 for n, (_, k) in FIGURES.items()))
    out = args.out or args.sweep_dir
    os.makedirs(out, exist_ok=True)
    for n in names:
        print(f"{n}:")
        print(DRAW[n](sweep, out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
