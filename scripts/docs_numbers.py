#!/usr/bin/env python3
"""The measured numbers that the docs quote, generated from the committed data (docs/data).

A doc holds a generated block between two marker lines; in Markdown

    <!-- generated: NAME -->
    ...
    <!-- end generated: NAME -->

and in a TOML example's comments

    # <generated: NAME>
    # ...
    # </generated: NAME>

(the spaces between '#' and '<' are the block's indent: every line of it gets them). NAME
is one of the blocks below; each is a function of docs/data files that renders Markdown: a
table, or sentences, which are wrapped to the width of the doc. Derived numbers (an error
against a reference, a ratio, an observed order, a fitted limit) are computed here, from
data files only.

    python3 scripts/docs_numbers.py              # rewrite every block in place
    python3 scripts/docs_numbers.py --check      # exit 1 naming each block that differs
    python3 scripts/docs_numbers.py --list       # the blocks and where they are used
    python3 scripts/docs_numbers.py --self-test  # the checker against a doc with a wrong number

Exit status: 0 all blocks agree with the data (or were rewritten), 1 (--check) some differ,
2 a marker error (unknown name, unbalanced or nested markers: file:line) or unreadable data.
The files scanned are README.md, docs/*.md and examples/*.toml. The ctest `docs_numbers`
runs --check, `docs_numbers_self_test` the self-test.
"""
import argparse
import csv
import difflib
import io
import json
import math
import re
import shutil
import sys
import tempfile
import textwrap
from decimal import ROUND_HALF_UP, Decimal
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
WIDTH = 90  # the docs' line width for wrapped prose


class DocError(Exception):
    """A marker or data error: exit 2."""


# ---------------------------------------------------------------------------------------
# Data


class Data:
    """Reads docs/data files once: CSV tables (lines starting with '#' skipped) and the
    text output of `bench fsi --grids`."""

    def __init__(self, root):
        self.dir = Path(root) / "docs" / "data"
        self._cache = {}

    def path(self, name):
        p = self.dir / name
        if not p.is_file():
            raise DocError(f"data file {p} is missing")
        return p

    def rows(self, name):
        """The rows of a CSV file as dicts (str values), '#' lines and blank lines skipped."""
        if name not in self._cache:
            text = self.path(name).read_text(encoding="utf-8")
            lines = [l for l in text.splitlines() if l.strip() and not l.lstrip().startswith("#")]
            self._cache[name] = list(csv.DictReader(io.StringIO("\n".join(lines) + "\n")))
        return self._cache[name]

    def row(self, name, **match):
        """The one row whose columns equal `match` (compared as numbers where both parse)."""
        found = [r for r in self.rows(name) if all(same(r.get(k), v) for k, v in match.items())]
        if len(found) != 1:
            raise DocError(f"{name}: {len(found)} rows match {match}, expected 1")
        return found[0]

    def bench(self, name):
        """A `bench fsi --grids` output: {'windows': {setting: {...}}, 'family': {(q, fam):
        {...}}, 'table': {setting: {...}}}."""
        key = ("bench", name)
        if key in self._cache:
            return self._cache[key]
        windows, family, table = {}, {}, {}
        last = None
        section = None
        for line in self.path(name).read_text(encoding="utf-8").splitlines():
            if line.startswith("#") or not line.strip():
                continue
            m = re.match(r"(\S+) h = ([0-9.]+): (\d+) x (\d+) cells, N = (\d+)", line)
            if m:
                last = f"{m.group(1)} {m.group(2)}"
                windows[last] = {"h": float(m.group(2)), "nx": int(m.group(3)),
                                 "ny": int(m.group(4)), "n": int(m.group(5))}
                continue
            m = re.match(r"\s+spin-up ([0-9.]+) s; window: omega ([0-9.]+), p2p ([0-9.]+), "
                         r"Cp ([0-9.]+), ([0-9.]+) wall s per time unit", line)
            if m:
                windows[last].update(omega=float(m.group(2)), p2p=float(m.group(3)),
                                     cp=float(m.group(4)), wall_per_time=float(m.group(5)))
                continue
            if line.startswith("grid convergence per family"):
                section = "family"
                continue
            if line.startswith("work-precision over grids"):
                section = "reference"
                continue
            if section == "family":
                m = re.match(r"\s+(\S+)\s+(\S+)\s+([0-9.]+) \((.*)\)", line)
                if m:
                    info = {"value": float(m.group(3)), "how": m.group(4)}
                    mm = re.search(r"p = ([0-9.]+), band ([0-9.]+) = ([0-9.]+)%", m.group(4))
                    if mm:
                        info.update(p=float(mm.group(1)), band=float(mm.group(2)),
                                    band_pct=float(mm.group(3)))
                    family[(m.group(1), m.group(2))] = info
                continue
            if line.startswith("setting"):
                section = "table"
                continue
            if section == "table":
                parts = line.split()
                if len(parts) == 10:
                    table[f"{parts[0]} {parts[1]}"] = {
                        "cells": parts[2], "n": int(parts[3]), "wall_per_period": float(parts[4]),
                        "cpu_per_period": float(parts[5]), "steps_per_time": float(parts[6]),
                        "err_omega": pct_value(parts[7]), "err_p2p": pct_value(parts[8]),
                        "err_cp": pct_value(parts[9])}
        self._cache[key] = {"windows": windows, "family": family, "table": table}
        return self._cache[key]


def pct_value(s):
    return float(s.rstrip("%"))


def num(s):
    """A float from a CSV cell; None when empty."""
    if s is None or str(s).strip() == "":
        return None
    return float(s)


def same(a, b):
    try:
        return float(a) == float(b)
    except (TypeError, ValueError):
        return str(a) == str(b)


# ---------------------------------------------------------------------------------------
# Numerics


def three_level(h, f):
    """Celik et al. (2008) on three levels, finest first (as `piezoflag converge`): the
    observed order p for unequal ratios, the Richardson value, Roache's band (Fs = 1.25)
    and R = e21/e32. None for p where the levels do not converge monotonically."""
    (h1, h2, h3), (f1, f2, f3) = h, f
    e21, e32 = f2 - f1, f3 - f2
    r21, r32 = h2 / h1, h3 / h2
    out = {"R": e21 / e32 if e32 else math.inf, "p": None}
    if e21 == 0 or e32 == 0:
        return out
    s = 1.0 if e32 / e21 > 0 else -1.0
    p = 1.0
    for _ in range(1000):
        q = math.log((r21 ** p - s) / (r32 ** p - s))
        p_next = abs(math.log(abs(e32 / e21)) + q) / math.log(r21)
        if abs(p_next - p) < 1e-13:
            p = p_next
            break
        p = p_next
    out["p"] = p
    out["value"] = f1 + (f1 - f2) / (r21 ** p - 1)
    out["band"] = 1.25 * abs(e21) / (r21 ** p - 1)
    out["gci"] = out["band"] / abs(f1)
    return out


def least_squares(a, b):
    """Solves min |a x - b| by the normal equations (small, well-scaled problems only)."""
    n = len(a[0])
    m = [[sum(r[i] * r[j] for r in a) for j in range(n)] + [sum(r[i] * y for r, y in zip(a, b))]
         for i in range(n)]
    for c in range(n):
        piv = max(range(c, n), key=lambda r: abs(m[r][c]))
        m[c], m[piv] = m[piv], m[c]
        for r in range(n):
            if r != c:
                k = m[r][c] / m[c][c]
                m[r] = [x - k * y for x, y in zip(m[r], m[c])]
    return [m[i][n] / m[i][i] for i in range(n)]


# ---------------------------------------------------------------------------------------
# Formatting


def fx(x, nd):
    """x with nd decimals, rounded half up from its shortest decimal form (as a reader of the
    data file would round 1.025 to 1.03), never '-0.00'."""
    q = Decimal(repr(round(float(x), 12))).quantize(Decimal(1).scaleb(-nd), rounding=ROUND_HALF_UP)
    s = format(q, "f")
    if float(s) == 0:
        s = s.lstrip("-")
    return s


def sig(x, n):
    """x to n significant digits, fixed notation (0.06361, 0.7473, 12.7)."""
    if x == 0:
        return "0"
    d = max(n - 1 - int(math.floor(math.log10(abs(x)))), 0)
    return fx(x, d)


def pct(x, nd=2, sign=True):
    """A fraction as a percentage: +0.50%, -2.37%, 0.00%."""
    s = fx(100 * x, nd)
    if sign and float(s) > 0:
        s = "+" + s
    return s + "%"


def err(value, ref, nd=2, sign=True):
    return pct(value / ref - 1, nd, sign)


def below(value, ref, nd=1):
    """How far value lies below ref, unsigned (for 'omega 2.8% below')."""
    return pct(1 - value / ref, nd, sign=False)


def ratio(a, b, nd=2):
    return fx(a / b, nd)


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


def bold(s, on=True):
    return f"**{s}**" if on else s


# ---------------------------------------------------------------------------------------
# Shared results


def cells(r):
    return r["cells"].replace("x", " x ")


def common_limit(d):
    """The section 4 point's grid-converged values (docs/convergence.md "Edge retraction"):
    the unretracted (long_windows_fitted.csv: the four fitted levels 0.0156 to 0.0055, the
    356-cell row at 0.0078) and the retracted family (long_windows_retracted.csv, the same
    four h) fitted by f0 + a1 h + a2 h^2, alone and together with a common f0."""
    fitted = [r for r in d.rows("long_windows_fitted.csv")
              if (r["setting"] == "fitted" and r["h"] != "0.0078") or r["setting"] == "fitted_even_y"]
    retracted = [r for r in d.rows("long_windows_retracted.csv") if num(r["h"]) < 0.02]
    if len(fitted) != 4 or len(retracted) != 4:
        raise DocError("common limit: expected four levels in each long-window family")
    out = {"fitted_rows": fitted, "retracted_rows": retracted}
    for q, col in (("omega", "omega"), ("p2p", "tip_p2p"), ("cp", "cp")):
        a, b = [], []
        for r in fitted:
            h = num(r["h"])
            a.append([1, h, h * h, 0, 0])
            b.append(num(r[col]))
        for r in retracted:
            h = num(r["h"])
            a.append([1, 0, 0, h, h * h])
            b.append(num(r[col]))
        x = least_squares(a, b)
        res = [abs(sum(ai * xi for ai, xi in zip(row, x)) - bi) for row, bi in zip(a, b)]
        alone_f = least_squares([[1, num(r["h"]), num(r["h"]) ** 2] for r in fitted],
                                [num(r[col]) for r in fitted])[0]
        alone_r = least_squares([[1, num(r["h"]), num(r["h"]) ** 2] for r in retracted],
                                [num(r[col]) for r in retracted])[0]
        out[q] = x[0]
        out[q + "_fitted"] = alone_f
        out[q + "_retracted"] = alone_r
        out[q + "_residual"] = max(res)
    return out


def long_window_reference(d):
    """Celik's three-level estimate on the unretracted fitted family's three coarser long
    windows (0.0156, 0.011, 0.0078 with 355 cells)."""
    rows = {r["h"]: r for r in d.rows("long_windows_fitted.csv") if r["setting"] == "fitted"}
    hs = ["0.0078", "0.011", "0.0156"]
    out = {}
    for q, col in (("omega", "omega"), ("p2p", "tip_p2p"), ("cp", "cp")):
        out[q] = three_level([float(h) for h in hs], [num(rows[h][col]) for h in hs])
    return out


def lw(d, setting, h):
    return d.row("long_windows_fitted.csv", setting=setting, h=h)


def first_order_fits(d):
    """The unretracted family's four long-window levels (355 cells at 0.0078) fitted by
    f0 + c h and by f0 + c h^2, weighted alike; the residuals in units of each level's
    standard error (omega and Cp)."""
    rows = [r for r in d.rows("long_windows_fitted.csv") if r["setting"] == "fitted"]
    out = {}
    for kind, power in (("h", 1), ("h2", 2)):
        fit = {}
        for q, col, se in (("omega", "omega", "omega_stderr"), ("p2p", "tip_p2p", None),
                           ("cp", "cp", "cp_stderr")):
            x = least_squares([[1, num(r["h"]) ** power] for r in rows], [num(r[col]) for r in rows])
            fit[q] = x[0]
            fit[q + "_slope"] = x[1]
            if se:
                fit[q + "_res"] = max(abs(x[0] + x[1] * num(r["h"]) ** power - num(r[col])) / num(r[se])
                                      for r in rows)
        out[kind] = fit
    return out


def peskin_limit(d):
    r = d.row("peskin_series_cfl05.csv", level="limit")
    return {"omega": num(r["omega"]), "p2p": num(r["tip_p2p"]), "cp": num(r["cp"])}


def quiet_cost(d):
    """The fitted example's CPU time against the paper grid's, to t = 30, one thread,
    nothing else running (sidebyside_quiet.txt, and the 356-cell run of
    sidebyside_quiet_y356.csv)."""
    paper = d.row("sidebyside_quiet.txt", example="inverted_piezo_flag_re200")
    odd = d.row("sidebyside_quiet.txt", example="inverted_piezo_flag_re200_fitted")
    even = d.row("sidebyside_quiet_y356.csv", example="inverted_piezo_flag_re200_fitted")
    return {"paper_cpu": num(paper["cpu_user_s"]), "odd_cpu": num(odd["cpu_user_s"]),
            "even_cpu": num(even["cpu_user_s"]), "paper_ms": num(paper["ms_per_step_fluid"]),
            "odd_ms": num(odd["ms_per_step_fluid"]), "even_ms": num(even["ms_per_step_fluid"]),
            "ratio": num(even["cpu_user_s"]) / num(paper["cpu_user_s"]),
            "odd_ratio": num(odd["cpu_user_s"]) / num(paper["cpu_user_s"]),
            "steps_ratio": num(odd["fluid_steps"]) / num(paper["fluid_steps"])}


def example_errors(d):
    """The two flag examples, and the figure sweeps' grid, against the common limit."""
    lim = common_limit(d)
    ret = {r["h"]: r for r in d.rows("long_windows_retracted.csv")}
    scan = {r["label"]: r for r in d.rows("edge_retraction_scan.csv")}
    base = d.row("levers_h002.csv", label="base")
    out = {"limit": lim}

    def errs(r, o="omega", p="tip_p2p", c="cp"):
        return {"omega": num(r[o]) / lim["omega"] - 1, "p2p": num(r[p]) / lim["p2p"] - 1,
                "cp": num(r[c]) / lim["cp"] - 1}

    out["fitted"] = errs(ret["0.0078"])
    out["fitted_h011"] = errs(ret["0.011"])
    out["fitted_h002"] = errs(ret["0.02"])
    out["fitted_h0055"] = errs(ret["0.0055"])
    out["unretracted"] = errs(lw(d, "fitted_even_y", "0.0078"))
    out["paper"] = errs(lw(d, "paper", "0.011"))
    out["sweeps"] = errs(scan["h002_r0"])
    out["sweeps_retracted"] = errs(scan["h002_r0.75"])
    out["paper_h002"] = errs(base, p="tip_p2p", c="Cp")
    return out


# ---------------------------------------------------------------------------------------
# Rendering helpers for the blocks


def link(ctx, rel):
    """A link to docs/<rel> from the file being rendered (README.md, docs/*.md, a TOML)."""
    if ctx["kind"] == "toml":
        return f"docs/{rel}"
    if ctx["file"].startswith("docs/"):
        return f"[{rel}]({rel})"
    return f"[docs/{rel}](docs/{rel})"


NBSP = "\xa0"


def keep_together(text):
    """Joins 'h = 0.02', '0.7 +- 0.1', '190 x 180' and 'cost ~ h' so that a line break does not
    part them (textwrap breaks at ASCII whitespace only)."""
    text = " ".join(text.split())
    text = re.sub(r" (=|\+-|~) ", lambda m: NBSP + m.group(1) + NBSP, text)
    return re.sub(r"(\d) x (\d)", lambda m: m.group(1) + NBSP + "x" + NBSP + m.group(2), text)


def para(ctx, text):
    return textwrap.fill(keep_together(text), ctx["width"], break_long_words=False,
                         break_on_hyphens=False).replace(NBSP, " ")


def bullet(ctx, text):
    return textwrap.fill(keep_together(text), ctx["width"], initial_indent="- ",
                         subsequent_indent="  ", break_long_words=False,
                         break_on_hyphens=False).replace(NBSP, " ")


def join(*parts):
    return "\n\n".join(parts)


def overrides(r):
    """The `--set` overrides of an accuracy_levers.sh row as a dict."""
    out = {}
    for item in r["overrides"].split():
        k, _, v = item.partition("=")
        out[k] = v.strip('"')
    return out


def within(errs, bound=0.01):
    return all(abs(e) < bound for e in errs)


def first_int(x):
    return str(int(math.floor(x)))


BLOCKS = {}


def block(name):
    def register(f):
        BLOCKS[name] = f
        return f
    return register


# ---------------------------------------------------------------------------------------
# docs/convergence.md: over grids (bench fsi --grids)


def bench_grids(d):
    return d.bench("bench_fsi_grids.txt")


@block("bench_fsi_grids")
def _(d, ctx):
    b = bench_grids(d)["table"]
    rows = []
    for key, label, hi in (("fitted 0.02", "fitted 0.02", False), ("fitted 0.0156", "fitted 0.0156", False),
                           ("fitted 0.011", "fitted 0.011", False), ("fitted 0.0078", "fitted 0.0078", True),
                           ("paper 0.02", "paper 0.02", False), ("paper 0.0156", "paper 0.0156", False),
                           ("paper 0.011", "paper 0.011 (the paper's grid)", True)):
        r = b[key]
        rows.append([bold(label, hi), r["cells"].replace("x", " x "), r["n"], bold(fx(r["cpu_per_period"], 1), hi),
                     bold(pct(r["err_omega"] / 100), hi), bold(pct(r["err_p2p"] / 100), hi),
                     bold(pct(r["err_cp"] / 100), hi)])
    return table(["setting", "cells", "N", "CPU s per period", "err omega", "err tip p2p", "err Cp"], rows)


@block("bench_fsi_grids_references")
def _(d, ctx):
    b = bench_grids(d)
    f = b["family"]
    t = b["table"]
    return para(ctx, f"""The references, from the fitted family's three finest (0.0156, 0.011, 0.0078): omega
        {fx(f[('omega', 'fitted')]['value'], 5)} (p = {fx(f[('omega', 'fitted')]['p'], 2)}, band
        {fx(f[('omega', 'fitted')]['band_pct'], 2)}%), Cp {sig(f[('Cp', 'fitted')]['value'], 4)} (p =
        {fx(f[('Cp', 'fitted')]['p'], 2)}, band {fx(f[('Cp', 'fitted')]['band_pct'], 2)}%); tip p2p has
        converged to {pct(abs(t['fitted 0.011']['err_p2p']) / 100, 2, False)} and is measured against
        the finest run, {fx(f[('p2p', 'fitted')]['value'], 4)}. The paper family's three give
        {fx(f[('omega', 'paper')]['value'], 5)} (p {fx(f[('omega', 'paper')]['p'], 2)}, band
        {fx(f[('omega', 'paper')]['band_pct'], 1)}%) and {sig(f[('Cp', 'paper')]['value'], 4)} (p
        {fx(f[('Cp', 'paper')]['p'], 1)}, band {fx(f[('Cp', 'paper')]['band_pct'], 1)}%): the same
        limits within their bands.""")


@block("bench_fsi_grids_target")
def _(d, ctx):
    b = bench_grids(d)
    t, f = b["table"], b["family"]
    fit, pap = t["fitted 0.0078"], t["paper 0.011"]
    e = [fit["err_omega"] / 100, fit["err_p2p"] / 100, fit["err_cp"] / 100]
    ref = long_window_reference(d)
    r78 = lw(d, "fitted", "0.0078")
    lwe = [num(r78["omega"]) / ref["omega"]["value"] - 1, num(r78["tip_p2p"]) / ref["p2p"]["value"] - 1,
           num(r78["cp"]) / ref["cp"]["value"] - 1]
    r_bench = fit["cpu_per_period"] / pap["cpu_per_period"]
    side = {r["label"]: r for r in d.rows("sidebyside.csv")}
    r_side = num(side["fitted_h0078"]["cpu_s_per_time"]) / num(side["paper_default"]["cpu_s_per_time"])
    lo, hi = sorted([round(100 * (r_side - 1)), round(100 * (r_bench - 1))])
    p_cp = f[("Cp", "fitted")]["p"]
    h_star = 0.0078 * r_bench ** (1 / 3)
    e_star = abs(e[2]) * (h_star / 0.0078) ** p_cp
    five = d.bench("bench_fsi_grids_f0055.txt")["windows"]["fitted 0.0055"]
    w = b["windows"]
    cp_ref = f[("Cp", "fitted")]["value"]
    hs = [0.0055, 0.0078, 0.011]
    o3 = three_level(hs, [five["omega"], w["fitted 0.0078"]["omega"], w["fitted 0.011"]["omega"]])
    c3 = three_level(hs, [five["cp"], w["fitted 0.0078"]["cp"], w["fitted 0.011"]["cp"]])
    s = d.bench("bench_fsi_grids_stretch12.txt")["table"]
    s_cost = s["fitted:1.2 0.0078"]["cpu_per_period"] / fit["cpu_per_period"]
    s11 = d.bench("bench_fsi_grids_stretch12.txt")["windows"]
    drop11 = 1 - s11["fitted:1.2 0.011"]["cp"] / w["fitted 0.011"]["cp"]
    drop78 = 1 - s11["fitted:1.2 0.0078"]["cp"] / w["fitted 0.0078"]["cp"]
    sw = d.bench("bench_fsi_grids_stretch12.txt")["windows"]
    return "\n".join([
        bullet(ctx, f"""In this table the fitted h = 0.0078 setting is
            {'within' if within(e) else 'not within'} 1% in all three: omega {pct(e[0])}, p2p
            {pct(e[1])}, Cp {pct(e[2])}. The paper's grid is at {pct(pap['err_omega'] / 100)},
            {pct(pap['err_p2p'] / 100)} and {pct(pap['err_cp'] / 100)}. The windows are short,
            though, and their sampling error is as large as the margin. The long-window study
            below confirms the result: {pct(lwe[0])}, {pct(lwe[1])}, {pct(lwe[2])}."""),
        bullet(ctx, f"""Its CPU time per period is {fx(r_bench, 2)} times the paper grid's here
            ({fx(fit['cpu_per_period'], 1)} s against {fx(pap['cpu_per_period'], 1)} s), measured
            beside another simulation; the earlier side-by-side ("The chosen setting") gave
            {fx(r_side, 2)}. So the target's cost is missed by {lo} to {hi}%. Interpolated on the
            fitted family (cost ~ h^-3, Cp error ~ h^{fx(p_cp, 2)}), the paper grid's cost buys
            h = {fx(h_star, 4)} and a Cp error of about {fx(100 * e_star, 2)}%: on the line, not
            inside it."""),
        bullet(ctx, f"""The Cp reference's own band, {fx(f[('Cp', 'fitted')]['band_pct'], 2)}%, is
            as large as the margin. A fifth level says more: fitted h = 0.0055
            ({d.bench('bench_fsi_grids_f0055.txt')['table']['fitted 0.0055']['cells'].replace('x', ' x ')},
            N = {five['n']}) gives omega {fx(five['omega'], 5)}, p2p {fx(five['p2p'], 4)} and Cp
            {fx(five['cp'], 6)} ({link(ctx, 'data/bench_fsi_grids_f0055.txt')}), Cp above the
            reference by {pct(five['cp'] / cp_ref - 1, 1, False)}, and the step from 0.0078 to it
            (+{fx(five['cp'] - w['fitted 0.0078']['cp'], 5)}) larger than the one before
            (+{fx(w['fitted 0.0078']['cp'] - w['fitted 0.011']['cp'], 5)}). From the three finest
            (0.011, 0.0078, 0.0055) the observed orders are {fx(o3['p'], 2)} (omega) and
            {fx(c3['p'], 2)} (Cp): outside the asymptotic range, no usable extrapolation. Run to
            t = 100 (below, "A fifth level"), it confirms this with the statistics resolved. What
            the finest levels are limited by is the statistics, below."""),
        bullet(ctx, f"""Faster stretching outside the block does not buy the cost back.
            `fitted:H:1.2` (cells growing by up to 1.2: {sw['fitted:1.2 0.011']['nx']} x
            {sw['fitted:1.2 0.011']['ny']} and {sw['fitted:1.2 0.0078']['nx']} x
            {sw['fitted:1.2 0.0078']['ny']}) costs {fx(s_cost, 2)} times the CPU per period at
            h = 0.0078, but Cp drops by {pct(drop11, 2, False)} (h = 0.011) and
            {pct(drop78, 2, False)} (h = 0.0078) against the stretching 1.1: an error that does
            not shrink with h, so it is not a lever
            ({link(ctx, 'data/bench_fsi_grids_stretch12.txt')})."""),
    ])


@block("window_sampling")
def _(d, ctx):
    rows = d.rows("window_sampling_fitted_h002.csv")
    t = table(["window", "half periods", "omega", "Cp", "tip p2p"],
              [[f"{r['t_from']}-{r['t_to']}", r["half_periods"], r["omega"], r["cp"], r["tip_p2p"]]
               for r in rows])
    short = [r for r in rows if num(r["t_to"]) - num(r["t_from"]) == 20]
    cps = [num(r["cp"]) for r in short]
    cp_move = (max(cps) - min(cps)) / 2 / (sum(cps) / len(cps))
    whole = [num(r["omega"]) for r in short if int(r["half_periods"]) % 2 == 0]
    odd = [r for r in short if int(r["half_periods"]) % 2 == 1]
    om_move = (max(whole) - min(whole)) / (sum(whole) / len(whole))
    counts = sorted({int(r["half_periods"]) for r in short})
    return join(t, "\n".join([
        bullet(ctx, f"""Cp moves by +-{fx(100 * cp_move, 1)}% between 20-unit windows, as much as
            the fine levels above differ."""),
        bullet(ctx, f"""omega moves by {fx(100 * om_move, 1)}% over whole periods. Over an odd
            count of half periods it is biased: the two halves about an offset mean differ, which
            gave {sig(num(odd[0]['omega']), 4)}. The bench's windows now use whole periods
            (`window_rates`, tested). The grid table above was measured before that fix, over
            20-unit windows of {' or '.join(str(c) for c in counts)} half periods."""),
        bullet(ctx, """So the finest levels of a 20-unit study differ by about their sampling
            error. Their orders and bands then mean little, whatever the three values happen to
            be."""),
    ]))


# ---------------------------------------------------------------------------------------
# docs/convergence.md: long windows and the fifth level


def pm(x, s, nd):
    return f"{fx(x, nd)} +- {fx(s, nd)}"


@block("long_windows_fitted")
def _(d, ctx):
    ref = long_window_reference(d)
    rows = []
    for setting, h, label, hi in (("fitted", "0.0156", "fitted 0.0156", False),
                                  ("fitted", "0.011", "fitted 0.011", False),
                                  ("fitted", "0.0078", "fitted 0.0078", True),
                                  ("paper", "0.011", "paper 0.011", True),
                                  ("fitted", "0.0055", "fitted 0.0055", False)):
        r = lw(d, setting, h)
        label = bold(label, hi) + (" (the default example)" if setting == "paper" else "")
        e = (f"{err(num(r['omega']), ref['omega']['value'])} / {err(num(r['tip_p2p']), ref['p2p']['value'])}"
             f" / {err(num(r['cp']), ref['cp']['value'])}")
        rows.append([label, pm(num(r["omega"]), num(r["omega_stderr"]), 5), fx(num(r["tip_p2p"]), 4),
                     pm(num(r["cp"]), num(r["cp_stderr"]), 6), r["fluid_steps"] or "-", bold(e, hi)])
    o, p, c = ref["omega"], ref["p2p"], ref["cp"]
    rows.append(["Richardson, fitted 0.0156-0.0078",
                 f"{fx(o['value'], 5)} (p {fx(o['p'], 2)}, band {pct(o['gci'], 2, False)})",
                 f"{fx(p['value'], 5)} (p {fx(p['p'], 1)}, band {pct(p['gci'], 2, False)})",
                 f"{fx(c['value'], 6)} (p {fx(c['p'], 2)}, band {pct(c['gci'], 2, False)})", "", ""])
    return table(["setting", "omega", "tip p2p", "Cp", "fluid steps", "error omega / p2p / Cp"], rows)


@block("long_windows_fitted_notes")
def _(d, ctx):
    ref = long_window_reference(d)
    b = bench_grids(d)["family"]
    r = {h: lw(d, "fitted", h) for h in ("0.0156", "0.011", "0.0078")}
    pap = lw(d, "paper", "0.011")
    even = lw(d, "fitted_even_y", "0.0078")
    pairs = (("0.0156", "0.011"), ("0.011", "0.0078"))

    def diffs(col, se):
        out, ratios = [], []
        for a, c in pairs:
            delta = abs(num(r[c][col]) - num(r[a][col]))
            out.append(delta)
            ratios.append(delta / math.hypot(num(r[a][se]), num(r[c][se])))
        return out, ratios

    do, ro = diffs("omega", "omega_stderr")
    dc, rc = diffs("cp", "cp_stderr")
    n_se = first_int(min(ro + rc))
    e = [num(r["0.0078"]["omega"]) / ref["omega"]["value"] - 1,
         num(r["0.0078"]["tip_p2p"]) / ref["p2p"]["value"] - 1,
         num(r["0.0078"]["cp"]) / ref["cp"]["value"] - 1]
    ep = [num(pap["omega"]) / ref["omega"]["value"] - 1, num(pap["tip_p2p"]) / ref["p2p"]["value"] - 1,
          num(pap["cp"]) / ref["cp"]["value"] - 1]
    ee = [num(even["omega"]) / ref["omega"]["value"] - 1, num(even["tip_p2p"]) / ref["p2p"]["value"] - 1,
          num(even["cp"]) / ref["cp"]["value"] - 1]
    bt = bench_grids(d)["table"]
    side = {x["label"]: x for x in d.rows("sidebyside.csv")}
    r_side = num(side["fitted_h0078"]["cpu_s_per_time"]) / num(side["paper_default"]["cpu_s_per_time"])
    q = quiet_cost(d)
    return "\n".join([
        bullet(ctx, f"""Over 10 periods the level differences (omega {fx(do[0], 4)} and
            {fx(do[1], 4)}, Cp {fx(dc[0], 4)} and {fx(dc[1], 4)}) are {n_se} or more times their
            combined standard errors: the statistics are resolved."""),
        bullet(ctx, f"""The orders, {fx(ref['omega']['p'], 1)} for omega and {fx(ref['cp']['p'], 1)}
            for Cp, agree with the 20-unit table's ({fx(b[('omega', 'fitted')]['p'], 1)} and
            {fx(b[('Cp', 'fitted')]['p'], 1)}), and so do the limits: omega
            {fx(ref['omega']['value'], 4)} against {fx(b[('omega', 'fitted')]['value'], 4)}, Cp
            {fx(ref['cp']['value'], 5)} against {fx(b[('Cp', 'fitted')]['value'], 5)}."""),
        bullet(ctx, f"""Against them the fitted setting at h = 0.0078 is
            {'within' if within(e) else 'not within'} 1% in all three ({pct(e[0])}, {pct(e[1])},
            {pct(e[2])}). Its Cp margin, {fx(100 * (0.01 - abs(e[2])), 2)}%, is much smaller than
            the reference's band ({pct(ref['cp']['gci'], 2, False)}). The paper grid is at
            {pct(ep[0])}, {pct(ep[1])} and {pct(ep[2])}. (A fifth level, below, shows these
            references are not the limit.)"""),
        bullet(ctx, f"""In these runs the fitted setting took
            {ratio(num(r['0.0078']['fluid_steps']), num(pap['fluid_steps']))} times the paper
            grid's fluid steps and {ratio(num(r['0.0078']['wall_s']), num(pap['wall_s']))} times its
            wall time ({r['0.0078']['wall_s']} s against {pap['wall_s']} s, beside other runs); the
            bench measured {ratio(bt['fitted 0.0078']['cpu_per_period'], bt['paper 0.011']['cpu_per_period'])}
            and the earlier side-by-side {fx(r_side, 2)}."""),
        bullet(ctx, f"""**The cost target is met once the grid is its own mirror image.** The
            pressure solve diagonalizes the shorter direction, y, with dense transforms. It halves
            their cost when the grid is a mirror image of itself (separable_solver.cpp), and that
            needs an even cell count: the fitted grid's 355 cells across y had it doing the full
            transforms, the paper grid's 400 the half ones. With 356 cells (the block one cell
            wider, 258 instead of 257) the fitted example's fluid step costs {fx(q['even_ms'], 1)} ms
            instead of {fx(q['odd_ms'], 1)} ms (the paper grid's: {fx(q['paper_ms'], 1)} ms). Run to
            t = 30 one after the other, one thread, nothing else running
            ({link(ctx, 'data/sidebyside_quiet.txt')}, {link(ctx, 'data/sidebyside_quiet_y356.csv')}),
            it took {fx(q['even_cpu'], 0)} s of CPU against the paper grid's {fx(q['paper_cpu'], 0)} s:
            **{fx(q['ratio'], 2)} times the paper grid's cost** ({fx(q['odd_ratio'], 2)} with 355
            cells), within 1% of the three-level references in omega, p2p and Cp (not of the limit
            the fifth level implies: below). The fitted example and `use_fitted_grid` now use the
            even count. Run to t = 100 as above, the 356-cell example (then without retraction)
            gives omega {pm(num(even['omega']), num(even['omega_stderr']), 5)} ({pct(ee[0])}), tip
            p2p {fx(num(even['tip_p2p']), 4)} ({pct(ee[1])}) and Cp
            {pm(num(even['cp']), num(even['cp_stderr']), 6)} ({pct(ee[2])}) against the same
            references (the `fitted_even_y` row of {link(ctx, 'data/long_windows_fitted.csv')})."""),
    ])


def unretracted_levels(d):
    """The unretracted long-window family 0.0156, 0.011, 0.0078 (355 cells), 0.0055."""
    return [lw(d, "fitted", h) for h in ("0.0156", "0.011", "0.0078", "0.0055")]


@block("fifth_level_differences")
def _(d, ctx):
    lv = unretracted_levels(d)
    hs = [num(r["h"]) for r in lv]
    rows = []
    for label, col, nd in (("omega", "omega", 5), ("Cp", "cp", 5), ("tip p2p", "tip_p2p", 4)):
        v = [num(r[col]) for r in lv]
        diffs = ", ".join(fx(abs(v[i + 1] - v[i]), nd) for i in range(3))
        est = three_level([hs[3], hs[2], hs[1]], [v[3], v[2], v[1]])
        bound = math.log(hs[2] / hs[3]) / math.log(hs[1] / hs[2])
        if est["R"] < 0 or est["R"] >= bound:
            verdict = f"R = {fx(est['R'], 2)}: no order"
        elif est["p"] < 0.5:
            verdict = f"R = {fx(est['R'], 2)}: p = {fx(est['p'], 2)}, not in the asymptotic range"
        else:
            verdict = f"R = {fx(est['R'], 2)}: p = {fx(est['p'], 2)}"
        rows.append([label, diffs, verdict])
    t = table(["quantity", "differences of successive levels (0.0156 -> 0.011 -> 0.0078 -> 0.0055)",
               "three finest, Celik"], rows)
    n_se = min(abs(num(lv[i + 1][c]) - num(lv[i][c])) / math.hypot(num(lv[i + 1][se]), num(lv[i][se]))
               for c, se in (("omega", "omega_stderr"), ("cp", "cp_stderr")) for i in range(3))
    ratios = [hs[i] / hs[i + 1] for i in range(3)]
    return join(t, para(ctx, f"""The differences stop shrinking while the refinement ratio stays
        {fx(min(ratios), 2)}{'' if fx(min(ratios), 2) == fx(max(ratios), 2) else ' to ' + fx(max(ratios), 2)},
        and they are {first_int(n_se)} or more standard errors each."""))


@block("fifth_level_fits")
def _(d, ctx):
    f = first_order_fits(d)
    rows = []
    for kind, label in (("h", "f0 + c h (first order)"), ("h2", "f0 + c h^2")):
        x = f[kind]
        rows.append([label, fx(x["omega"], 5), fx(x["cp"], 5), fx(x["p2p"], 4),
                     f"omega {fx(x['omega_res'], 1)}, Cp {fx(x['cp_res'], 1)} at most"])
    return table(["fit", "omega", "Cp", "tip p2p", "residuals"], rows)


@block("fifth_level_errors")
def _(d, ctx):
    fine = lw(d, "fitted", "0.0055")
    lim = first_order_fits(d)["h"]
    rows = []
    for label, r in (("fitted, h = 0.0078 (356 cells, no retraction)", lw(d, "fitted_even_y", "0.0078")),
                     ("paper grid (the default example)", lw(d, "paper", "0.011"))):
        a = " / ".join(err(num(r[c]), num(fine[c])) for c in ("omega", "tip_p2p", "cp"))
        b = " / ".join(err(num(r[c]), lim[q]) for c, q in (("omega", "omega"), ("tip_p2p", "p2p"), ("cp", "cp")))
        rows.append([label, a, b])
    return table(["setting", "against h = 0.0055: omega / p2p / Cp", "against the first-order limit"], rows)


@block("fifth_level_conclusion")
def _(d, ctx):
    fine = lw(d, "fitted", "0.0055")
    lim = first_order_fits(d)["h"]
    fit, pap = lw(d, "fitted_even_y", "0.0078"), lw(d, "paper", "0.011")
    shares = []
    for ref in ({"omega": num(fine["omega"]), "cp": num(fine["cp"])}, {"omega": lim["omega"], "cp": lim["cp"]}):
        for q in ("omega", "cp"):
            shares.append(abs(num(fit[q]) / ref[q] - 1) / abs(num(pap[q]) / ref[q] - 1))
    q = quiet_cost(d)
    h1 = 0.01 * lim["cp"] / abs(lim["cp_slope"])
    cost = (0.0078 / h1) ** 3
    paper_omega = num(d.row("section4_paper_grid_t60.csv",
                            quantity="omega (spectral peak of the tip)")["paper"])
    return para(ctx, f"""So without retraction the target (1% in omega, p2p and Cp at no more
        than the paper grid's cost) is **not met** (with it, it is: "Edge retraction" below,
        whose common limit replaces the first-order one here): at {fx(q['ratio'], 2)} times the
        paper grid's CPU the fitted example is within 1% in p2p and omega against the finest
        level, but not in Cp, and not in omega against the first-order limit. What holds is the
        relative claim: at less cost it has {fx(min(shares), 1)} to {fx(max(shares), 1)} times
        the paper grid's error in omega and Cp, whichever reference is used. At first order, 1%
        in Cp would need h of about {sig(h1, 1)} on this setting (the Cp slope
        {fx(abs(lim['cp_slope']), 2)} per unit h), some {sig(cost, 2)} times the fitted example's
        cost; the lever left is a sheet treatment of higher order (a jump-corrected,
        immersed-interface force), not a finer grid. The fifth level also moves the converged
        omega towards the paper's {paper_omega:g}: {fx(num(fine['omega']), 3)} (the finest level)
        to {fx(lim['omega'], 3)} (first order), {below(lim['omega'], paper_omega)} to
        {below(num(fine['omega']), paper_omega)} below it.""")


# ---------------------------------------------------------------------------------------
# docs/convergence.md: edge retraction and the common limit


@block("edge_retraction_cost")
def _(d, ctx):
    cg = {r["function"]: r for r in d.rows("edge_retraction_callgrind.txt")}
    step = cg["CoupledSystem::step"]
    a, b = num(step["edge_retraction_0"]), num(step["edge_retraction_0.75"])
    ret = d.row("long_windows_retracted.csv", h="0.0078")
    plain = lw(d, "fitted", "0.0078")
    more = num(ret["fluid_steps"]) / num(plain["fluid_steps"]) - 1
    return para(ctx, f"""The retraction costs nothing: the same instructions per coupled step to
        {pct(abs(a - b) / a, 2, False)} ({link(ctx, 'data/edge_retraction_callgrind.txt')}) and
        {pct(more, 1, False)} more steps to t = 100.""")


def scan(d):
    return {r["label"]: r for r in d.rows("edge_retraction_scan.csv")}


@block("edge_retraction_scan")
def _(d, ctx):
    s = scan(d)
    rows, slopes = [], []
    for dd in ("0", "0.5", "1"):
        a, b = s[f"h0156_r{dd}"], s[f"h011_r{dd}"]
        dh = num(a["h"]) - num(b["h"])
        so = (num(a["omega"]) - num(b["omega"])) / dh
        sc = (num(a["cp"]) - num(b["cp"])) / dh
        slopes.append((float(dd), so))
        rows.append([dd, f"{fx(num(a['omega']), 5)} / {fx(num(b['omega']), 5)}", pct(so / 100, 2)[:-1],
                     f"{fx(num(a['cp']), 5)} / {fx(num(b['cp']), 5)}", pct(sc / 100, 2)[:-1]])
    zero = None
    for (d0, s0), (d1, s1) in zip(slopes, slopes[1:]):
        if s0 < 0 <= s1:
            zero = d0 + (d1 - d0) * (-s0) / (s1 - s0)
    t = table(["d (in h)", "omega at 0.0156 / 0.011", "slope in h", "Cp at 0.0156 / 0.011", "slope in h"], rows)
    return join(t, para(ctx, f"""(slope: the change per unit h, negative when the value rises as h
        falls.) omega's slope vanishes near d = {fx(zero, 2)}; **d = 0.75** is the setting
        chosen."""))


@block("edge_retraction_scan_notes")
def _(d, ctx):
    s = scan(d)
    k, b = s["h0156_keys4"], s["h0156_r0"]
    f1, f2 = s["h0156_r0.75_dt0015"], s["h011_r0.75_dt0015"]
    ret = {r["h"]: r for r in d.rows("long_windows_retracted.csv")}
    return para(ctx, f"""A kernel whose second moment vanishes does less: Keys' cubic convolution
        (`coupling.kernel = "keys4"`, four points with negative outer lobes) at h = 0.0156 gives
        omega {fx(num(k['omega']), 5)} and Cp {fx(num(k['cp']), 5)},
        {err(num(k['omega']), num(b['omega']), 1)} and {err(num(k['cp']), num(b['cp']), 1)} over
        bspline3, at three times the slip. The time step is not what is left: at a fixed
        dt = 0.0015 (CFL about 0.35) Cp still rises by {fx(num(f2['cp']) - num(f1['cp']), 5)} from
        h = 0.0156 to 0.011, against {fx(num(ret['0.011']['cp']) - num(ret['0.0156']['cp']), 5)} at
        CFL 0.8 (omega {fx(num(f1['omega']), 5)} / {fx(num(f2['omega']), 5)}, Cp
        {fx(num(f1['cp']), 5)} / {fx(num(f2['cp']), 5)}).""")


@block("retracted_family")
def _(d, ctx):
    rows = d.rows("long_windows_retracted.csv")
    out = []
    for r in rows:
        hi = r["h"] == "0.0078"
        label = r["h"] + (" (t = 60)" if r["h"] == "0.02" else "") + (" (the fitted example)" if hi else "")
        out.append([bold(label, hi), bold(r["omega"], hi), bold(r["tip_p2p"], hi),
                    bold(f"{r['cp']} +- {r['cp_stderr']}", hi)])
    t = table(["h", "omega", "tip p2p", "Cp (+- standard error)"], out)
    by = {r["h"]: r for r in rows}
    fam = unretracted_levels(d)
    om_ret = abs(num(by["0.0055"]["omega"]) / num(by["0.02"]["omega"]) - 1)
    om_fit = abs(num(fam[3]["omega"]) / num(fam[0]["omega"]) - 1)
    hs = ["0.0156", "0.011", "0.0078", "0.0055"]
    dcp = [num(by[hs[i + 1]]["cp"]) - num(by[hs[i]]["cp"]) for i in range(3)]
    est = three_level([0.0055, 0.0078, 0.011], [num(by[h]["cp"]) for h in ("0.0055", "0.0078", "0.011")])
    return join(t, para(ctx, f"""omega now changes by {pct(om_ret, 2, False)} from h = 0.02 to
        0.0055, where without retraction it moved by {pct(om_fit, 1, False)} from 0.0156 to 0.0055;
        the Cp differences shrink, {', '.join(fx(x, 5) for x in dcp)} (Celik's order
        {fx(est['p'], 2)} on the three finest). The two families approach the same limit from
        opposite sides in omega ({fx(num(fam[3]['omega']), 5)} and {by['0.0055']['omega']} at
        h = 0.0055) and from below in Cp."""))


def e_fmt(x):
    """1.1e-4 (two significant digits, no exponent padding)."""
    m, e = f"{x:.1e}".split("e")
    return f"{m}e{int(e)}"


@block("common_limit_fits")
def _(d, ctx):
    c = common_limit(d)
    lead = para(ctx, f"""*The common limit.* Each family fitted alone by f0 + a1 h + a2 h^2 over its
        four levels (0.0156 to 0.0055; one degree of freedom each), and both at once with a common
        f0 and each its own a1 and a2 (three degrees of freedom; residuals at most
        {e_fmt(c['omega_residual'])} in omega and {e_fmt(c['cp_residual'])} in Cp, about one
        standard error):""")
    t = table(["fit", "omega", "Cp", "tip p2p"], [
        ["without retraction, alone", fx(c["omega_fitted"], 5), fx(c["cp_fitted"], 5), fx(c["p2p_fitted"], 5)],
        ["with retraction, alone", fx(c["omega_retracted"], 5), fx(c["cp_retracted"], 5),
         fx(c["p2p_retracted"], 5)],
        ["**both, common limit**", bold(fx(c["omega"], 5)), bold(fx(c["cp"], 5)), bold(fx(c["p2p"], 5))]])
    spread = {q: abs(c[q + "_fitted"] - c[q + "_retracted"]) / c[q] for q in ("omega", "cp", "p2p")}
    lin = first_order_fits(d)["h"]
    tail = para(ctx, f"""The two families' own limits agree to {pct(spread['omega'], 2, False)} in
        omega, {pct(spread['cp'], 2, False)} in Cp and {pct(spread['p2p'], 2, False)} in p2p; that
        spread is the reference's uncertainty. (The first-order fit of the unretracted family
        alone, {fx(lin['omega'], 4)} and {fx(lin['cp'], 4)}, was
        {pct(lin['omega'] / c['omega'] - 1, 1, False)} and {pct(lin['cp'] / c['cp'] - 1, 1, False)}
        above the common limit: its four levels could not tell a first-order term from a curving
        one.) Against the common limit (omega / p2p / Cp):""")
    return join(lead, t, tail)


def three(e):
    return f"{pct(e['omega'])} / {pct(e['p2p'])} / {pct(e['cp'])}"


@block("common_limit_errors")
def _(d, ctx):
    x = example_errors(d)
    q = quiet_cost(d)
    pap = lw(d, "paper", "0.011")
    side = {r["label"]: r for r in d.rows("sidebyside.csv")}
    c011 = num(lw(d, "fitted", "0.011")["wall_s"]) / num(pap["wall_s"])
    c0055 = num(lw(d, "fitted", "0.0055")["wall_s"]) / num(pap["wall_s"])
    c002 = num(side["fitted_h002"]["cpu_s_per_time"]) / num(side["paper_default"]["cpu_s_per_time"])
    t = table(["setting", "cost", "error"], [
        ["**fitted example (h = 0.0078, d = 0.75)**", f"{fx(q['ratio'], 2)} x the paper grid",
         bold(three(x["fitted"]))],
        ["fitted, h = 0.011, d = 0.75", f"about {sig(c011, 1)} x", three(x["fitted_h011"])],
        ["fitted, h = 0.02, d = 0.75 (the figure sweeps' grid)", f"about {sig(c002, 1)} x",
         three(x["fitted_h002"])],
        ["fitted example without retraction", f"{fx(q['ratio'], 2)} x", three(x["unretracted"])],
        ["paper grid (the default example)", "1", three(x["paper"])],
        ["finest run, h = 0.0055, d = 0.75", f"about {sig(c0055, 1)} x", three(x["fitted_h0055"])]])
    c = x["limit"]
    f = x["fitted"]
    spread_cp = abs(c["cp_fitted"] - c["cp_retracted"]) / c["cp"]
    cp_f = d.row("long_windows_retracted.csv", h="0.0078")
    note = para(ctx, """(costs against the paper grid's: the quiet side-by-side's CPU time for the
        fitted example, the long-window runs' wall time for h = 0.011 and 0.0055, the
        side-by-side's CPU per time unit for h = 0.02.)""")
    ok = within(f.values())
    moon = x["fitted_h002"]
    text = para(ctx, f"""So **the target is {'met' if ok else 'not met'}**: at {fx(q['ratio'], 2)}
        times the paper grid's cost, the fitted example is {'within' if ok else 'not within'} 1% of
        the grid-converged omega, p2p and Cp. The margins ({fx(100 * (0.01 - abs(f['omega'])), 2)},
        {fx(100 * (0.01 - abs(f['p2p'])), 2)} and {fx(100 * (0.01 - abs(f['cp'])), 2)} points) are
        larger than the reference's spread in omega and p2p, but in Cp smaller than it
        ({pct(spread_cp, 2, False)}): against the unretracted family's own limit Cp is at
        {err(num(cp_f['cp']), c['cp_fitted'])}, against the retracted one's at
        {err(num(cp_f['cp']), c['cp_retracted'])}. **The moonshot is not met**: at the h = 0.02
        cost omega and p2p are within 1%, Cp is {pct(abs(moon['cp']), 1, False)} low. What
        remains of Cp's error converges faster than first order and is not the step's; it is the
        sheet's, and a jump-corrected (immersed-interface) force is still the lever for it.""")
    return join(t, note, text)


# ---------------------------------------------------------------------------------------
# docs/convergence.md: where the coupled error comes from


@block("peskin_series")
def _(d, ctx):
    lv = [r for r in d.rows("peskin_series_cfl05.csv") if r["level"].startswith("h")]
    lim = peskin_limit(d)
    order = d.row("peskin_series_cfl05.csv", level="order")
    paper = d.row("peskin_series_cfl05.csv", h="0.011")
    return para(ctx, f"""The section 4 point (`examples/inverted_piezo_flag_re200.toml`: inverted
        flag, K* 0.25, beta 0.3, RC, Re 200) converges slowly in the grid spacing h: with the grid
        scaled with h (cells 500 x 400 x 0.011/h, N = 150 x 0.011/h, CFL 0.5, t = 40) omega is
        {', '.join(r['omega'] for r in lv)} at h = {', '.join(r['h'] for r in lv)} and Cp
        {', '.join(r['cp'] for r in lv)}; a fit a + c h^p gives omega p = {order['omega']} towards
        {lim['omega']:g} and Cp p = {order['cp']} towards {lim['cp']:g} (tip p2p converges towards
        {lim['p2p']:g}; {link(ctx, 'data/peskin_series_cfl05.csv')}). Coarse
        grids give low omega and low Cp; the paper's grid (h = 0.011) is
        {below(num(paper['omega']), lim['omega'])} low in omega and
        {below(num(paper['cp']), lim['cp'])} in Cp.""")


LEVERS = (  # label of levers_h002.csv, lever, change
    ("gain_x4", "feedback gains", "a, b x 4"), ("gain_d4", "", "a, b / 4"),
    ("cfl04", "time step", "CFL 0.4"),
    ("ds_h05", "Lagrangian spacing", "N = 100 (ds/h = 0.5)"), ("ds_h1", "", "N = 50 (ds/h = 1)"),
    ("ds_h2", "", "N = 25 (ds/h = 2)"),
    ("outer_fine", "outer grid", "stretching 1.03 (342 x 270 cells, as the paper's grid)"),
    ("outer_fast", "", "stretching 1.2 (201 x 168)"), ("block_big", "", "uniform block [-1, 4] x [-2, 2]"),
    ("domain_big", "", "domain [-16, 40] x [-20, 20]"),
    ("fit11", "", "block fitted [-0.3, 1.8] x [-1, 1], stretching 1.1 (190 x 180)"),
    ("fit12", "", "block [-0.2, 1.5] x [-1, 1], stretching 1.2 (136 x 148)"),
    ("roma3", "delta kernel", "roma3 (3 points, m2 = 0.30)"), ("bspline4", "", "bspline4 (4 points, m2 = 1/3)"),
    # the CSV records only that hat2 failed; how is from its run's summary.json
    ("hat2", "", "hat2 (2 points, m2 = 1/6)", "diverged at t = 15.7 (slip > 1)"),
    ("roma3_ds1", "kernel + spacing", "roma3, N = 50"),
    ("bspline3_ds1", "", "bspline3 (3 points, m2 = 1/4), N = 50"),
)


@block("levers_h002")
def _(d, ctx):
    lim = peskin_limit(d)
    rows = {r["label"]: r for r in d.rows("levers_h002.csv")}
    base = rows["base"]
    bo, bc = num(base["omega"]), num(base["Cp"])
    intro = para(ctx, f"""Each run is the example at h = 0.02 (240 x 200 cells, N = 80, ds/h = 0.625,
        CFL 0.8, t = 40) with one change. "Closed" is the share of the base run's distance to the
        converged values (omega {lim['omega']:g}, Cp {lim['cp']:g}) that the change removes.""")
    out = [["base", "—", f"{fx(bo, 4)} ({err(bo, lim['omega'], 1)})", fx(num(base["tip_p2p"]), 4),
            f"{fx(bc, 5)} ({err(bc, lim['cp'], 1)})", ""]]
    for item in LEVERS:
        label, lever, change = item[:3]
        r = rows[label]
        if r["mode"] == "failed":
            out.append([lever, change, item[3] if len(item) > 3 else "failed", "", "", ""])
            continue
        o, c = num(r["omega"]), num(r["Cp"])
        closed = f"{fx(100 * (o - bo) / (lim['omega'] - bo), 0)}% / {fx(100 * (c - bc) / (lim['cp'] - bc), 0)}%"
        out.append([lever, change, fx(o, 4), fx(num(r["tip_p2p"]), 4), fx(c, 5), closed])
    t = table(["lever", "change", "omega", "tip p2p", "Cp", "closed: omega / Cp"], out)
    cmd = "    scripts/accuracy_levers.sh docs/data/levers_h002.txt docs/data/levers_h002.csv"
    where = para(ctx, f"""({link(ctx, 'data/levers_h002.csv')}; wall seconds on a machine shared
        with two other jobs, so they are not a cost figure.)""")
    return join(intro, cmd, where, t)


@block("sidebyside")
def _(d, ctx):
    lim = peskin_limit(d)
    s = {r["label"]: r for r in d.rows("sidebyside.csv")}
    p, c = s["paper_default"], s["fitted_h0078"]

    def vals(r):
        return (f"{fx(num(r['omega']), 4)} ({err(num(r['omega']), lim['omega'])})",
                f"{fx(num(r['tip_p2p']), 4)} ({err(num(r['tip_p2p']), lim['p2p'])})",
                f"{fx(num(r['Cp']), 5)} ({err(num(r['Cp']), lim['cp'])})")

    cpu = num(c["cpu_s_per_time"]) / num(p["cpu_s_per_time"])
    wall = num(c["wall_s_per_time"]) / num(p["wall_s_per_time"])
    t = table(["setting", "omega", "tip p2p", "Cp", "fluid steps", "CPU s per time unit",
               "wall s per time unit"], [
        ["today's default: peskin4, 500 x 400, h = 0.011, N = 150", *vals(p), p["fluid_steps"],
         fx(num(p["cpu_s_per_time"]), 1), fx(num(p["wall_s_per_time"]), 1)],
        ["chosen: bspline3, fitted 375 x 355, h = 0.0078, N = 128", *vals(c), c["fluid_steps"],
         f"{fx(num(c['cpu_s_per_time']), 1)} ({fx(cpu, 2)} x)",
         f"{fx(num(c['wall_s_per_time']), 1)} ({fx(wall, 2)} x)"]])
    note = para(ctx, f"""(errors against omega {lim['omega']:g}, tip p2p {lim['p2p']:g}, Cp
        {lim['cp']:g}; both CFL 0.8, t = 40.)""")
    ep = {q: abs(num(p[k]) / lim[q] - 1) for q, k in (("omega", "omega"), ("p2p", "tip_p2p"), ("cp", "Cp"))}
    ec = {q: abs(num(c[k]) / lim[q] - 1) for q, k in (("omega", "omega"), ("p2p", "tip_p2p"), ("cp", "Cp"))}
    on_core = lambda r: num(r["cpu_s"]) / num(r["wall_s"])
    ms = lambda r: 1000 * num(r["cpu_s"]) / num(r["fluid_steps"])
    text = para(ctx, f"""At {fx(cpu, 2)} times the default's CPU time the chosen setting cuts omega's
        error from {pct(ep['omega'], 2, False)} to {pct(ec['omega'], 2, False)} and Cp's from
        {pct(ep['cp'], 2, False)} to {pct(ec['cp'], 2, False)}; tip p2p stays within
        {pct(max(ep['p2p'], ec['p2p']), 1, False)}. The wall-time ratio, {fx(wall, 2)}, is not the
        cost: the other jobs on the machine loaded it more during the chosen run (its process was
        on a core for {pct(on_core(c), 0, False)} of its wall time, the default's for
        {pct(on_core(p), 0, False)}). Per fluid step the chosen grid costs {fx(ms(c), 0)} ms of CPU
        against {fx(ms(p), 0)} ms; it takes {ratio(num(c['fluid_steps']), num(p['fluid_steps']))}
        times the steps (the CFL step follows h). omega meets the 1% target at the paper grid's
        cost; Cp does not yet.""")
    return join(t, note, text)


def bspline3_rows(d):
    s = {r["label"]: r for r in d.rows("sidebyside.csv")}
    return [s["fitted_h002"], s["fitted_h0156"], s["fitted_h0078"]]


def bspline3_limits(d):
    rows = bspline3_rows(d)
    hs = [num(overrides(r)["fluid.x.spacing"]) for r in rows][::-1]
    return {q: three_level(hs, [num(r[c]) for r in rows][::-1])
            for q, c in (("omega", "omega"), ("p2p", "tip_p2p"), ("cp", "Cp"))}


@block("bspline3_series")
def _(d, ctx):
    rows = bspline3_rows(d)
    out = []
    for r in rows:
        o = overrides(r)
        out.append([o["fluid.x.spacing"], f"{o['fluid.x.cells']} x {o['fluid.y.cells']}", o["flag.n_segments"],
                    fx(num(r["omega"]), 4), fx(num(r["tip_p2p"]), 4), fx(num(r["Cp"]), 5)])
    lim = bspline3_limits(d)
    out.append(["Richardson (Celik's order for unequal ratios)", "", "",
                f"{fx(lim['omega']['value'], 4)}, p = {fx(lim['omega']['p'], 2)}",
                f"{fx(lim['p2p']['value'], 4)}, p = {fx(lim['p2p']['p'], 2)}",
                f"{fx(lim['cp']['value'], 4)}, p = {fx(lim['cp']['p'], 2)}"])
    t = table(["h", "cells", "N", "omega", "tip p2p", "Cp"], out)
    pk = peskin_limit(d)
    hs = sorted(num(overrides(r)["fluid.x.spacing"]) for r in rows)
    r21, r32 = hs[1] / hs[0], hs[2] / hs[1]
    fine = rows[-1]
    text = para(ctx, f"""The limits agree with Peskin's kernel's ({pk['omega']:g}, {pk['p2p']:g},
        {pk['cp']:g}) to {pct(abs(lim['omega']['value'] / pk['omega'] - 1), 2, False)},
        {pct(abs(lim['p2p']['value'] / pk['p2p'] - 1), 2, False)} and
        {pct(abs(lim['cp']['value'] / pk['cp'] - 1), 2, False)}. (With the ratios {fx(r32, 2)} and
        {fx(r21, 0)}, e21/e32 is {fx(lim['omega']['R'], 1)}, under the bound ln {fx(r21, 0)} / ln
        {fx(r32, 2)} = {fx(math.log(r21) / math.log(r32), 1)} for these ratios, so `piezoflag
        converge` calls it monotone and Celik's iteration gives the orders above; Stern et al.'s
        bound of 1, written for equal ratios, would have called it divergent.) Against this
        series' own limit the chosen setting is
        {below(num(fine['omega']), lim['omega']['value'], 2)} low in omega and
        {below(num(fine['Cp']), lim['cp']['value'])} in Cp. The observed order,
        {fx(lim['omega']['p'], 1)} for omega and Cp, is what the narrower kernel did not change:
        the error is still O(h) at the sheet plus O(h^2) elsewhere, with a smaller constant.""")
    return join(t, text)


@block("levers_ds")
def _(d, ctx):
    rows = {r["label"]: r for r in d.rows("levers_ds_h002.csv")}
    side = {r["label"]: r for r in d.rows("sidebyside.csv")}
    order = ["fitted_h002_n50", "fitted_h002_n40", "fitted_h002_n33"]
    ns = [overrides(rows[k])["flag.n_segments"] for k in order]
    same_run = all(rows["fitted_h002_n50"][c] == side["fitted_h002"][c] for c in ("omega", "tip_p2p", "Cp"))
    lim = bspline3_limits(d)
    e78 = 1 - num(side["fitted_h0078"]["Cp"]) / lim["cp"]["value"]
    p = lim["cp"]["p"]
    h1 = 0.0078 * (0.01 / e78) ** (1 / p)
    r_side = num(side["fitted_h0078"]["cpu_s_per_time"]) / num(side["paper_default"]["cpu_s_per_time"])
    cost = (0.0078 / h1) ** 3 * r_side
    lin = first_order_fits(d)["h"]
    h_lin = 0.01 * lin["cp"] / abs(lin["cp_slope"])
    return para(ctx, f"""**ds beyond h does not help.** With the chosen kernel on the fitted h = 0.02
        grid ({link(ctx, 'data/levers_ds_h002.csv')}, `scripts/accuracy_levers.sh
        docs/data/levers_ds_h002.txt ...`), N = {', '.join(ns)} (ds/h =
        {', '.join(f'{50 / int(n):.3g}' for n in ns)}) give omega
        {', '.join(fx(num(rows[k]['omega']), 4) for k in order)} and Cp
        {', '.join(fx(num(rows[k]['Cp']), 5) for k in order)}: ds = h is the best spacing, and the
        N = 50 rerun {'reproduces' if same_run else 'does not reproduce'} the earlier run's numbers
        to the last digit. So of the levers that cost nothing per step none is left; what remains
        of Cp's {pct(e78, 1, False)} at h = 0.0078 is the O(h) error at the sheet, which needs a
        jump-corrected (immersed-interface) force or a finer grid: at the observed order
        {fx(p, 1)}, 1% needs h = {fx(h1, 4)}, about {sig(cost, 1)} times the paper grid's cost on
        the fitted block. (The fifth level shows the order is 1, not {fx(p, 1)}: 1% in Cp then
        needs h ~ {sig(h_lin, 1)}, "A fifth level" above, and the interface force is the
        lever.)""")


def sweeps_grid(d):
    x = example_errors(d)
    base = d.row("levers_h002.csv", label="base")
    o = overrides(base)
    fit = scan(d)["h002_r0"]
    return x, int(o["fluid.x.cells"]) * int(o["fluid.y.cells"]), 190 * 180


@block("figure_sweeps_grid_error")
def _(d, ctx):
    x, paper_cells, fitted_cells = sweeps_grid(d)
    s, r, p = x["sweeps"], x["sweeps_retracted"], x["paper_h002"]
    return para(ctx, f"""**Where the chosen setting is used.** The figure sweeps
        `examples/sweep_fig5_modes.toml` and `sweep_fig12_contours.toml` run it at h = 0.02
        (190 x 180 cells, N = 50) without the edge retraction. Against the common limit of "Edge
        retraction" (t = 20 to 60) omega is {below(1 + s['omega'], 1)} and Cp
        {below(1 + s['cp'], 1)} below it, with {pct(1 - fitted_cells / paper_cells, 0, False)}
        fewer cells than the paper's grid coarsened to the same h (240 x 200 cells, N = 80, t = 20
        to 40: omega {below(1 + p['omega'], 1)} and Cp {below(1 + p['cp'], 1)} below). With the
        edge retraction the fitted setting gives {pct(r['omega'])} and {pct(r['cp'])}.""")


# ---------------------------------------------------------------------------------------
# docs/user-guide.md: the settle test on long runs (scripts/settle_study.py)


def settle_rows(d):
    return d.rows("settle_test_h002.csv")


def settle_setting(rows, n, tol):
    return [r for r in rows if int(r["periods"]) == n and same(r["tolerance"], tol)]


@block("settle_test")
def _(d, ctx):
    rows = settle_rows(d)
    default = settle_setting(rows, 3, "0.005")
    per_case = []
    for r in default:
        worst = max((abs(num(r[k])) for k in ("d_omega", "d_p2p", "d_cp", "d_mean")
                     if num(r[k]) is not None and not math.isnan(num(r[k]))), default=None)
        per_case.append([r["case"].replace("_", " "), r["truth_mode"], r["state"] or "-",
                         fx(num(r["t_settled"]), 0) if r["t_settled"] else "not by 400",
                         fx(num(r["t_true"]), 0) if r["t_true"] else "-",
                         pct(worst, 2, False) if worst is not None else "-",
                         "yes" if r["false_settled"] == "1" else "no"])
    settings = []
    seen = []
    for r in rows:
        key = (int(r["periods"]), r["tolerance"])
        if key not in seen:
            seen.append(key)
    for n, tol in seen:
        rs = settle_setting(rows, n, tol)
        settled = [r for r in rs if r["t_settled"]]
        false = sum(r["false_settled"] == "1" for r in rs)
        after = [num(r["unsettled_after_true"]) for r in rs if r["unsettled_after_true"]]
        t_sum = sum(num(r["t_settled"]) for r in settled)
        settings.append([bold(f"N = {n}, tolerance {tol}", (n, tol) == (3, "0.005")),
                         f"{len(settled)} of {len(rs)}", str(false),
                         pct(sum(after) / len(after), 1, False) if after else "-",
                         fx(t_sum / len(settled), 0) if settled else "-"])
    text = para(ctx, f"""Measured on {len(default)} long runs (the fitted section 4 example at h =
        0.02 with the edge retraction, t = 400, across K*, beta and omega0;
        [data/settle_test_h002.csv](data/settle_test_h002.csv), `scripts/settle_study.py`), each
        replayed with `--settle-scan` against its own last 100 time units. A stop is *false*
        when the later window there is more than 1% from that truth in omega, p2p or Cp (a still
        tip: its mean), or in another state; *unsettled after* is the share of checks from the
        moment the window stays within 1% of the truth that still say "not settled".""")
    text += "\n\n" + table(["setting", "settled by t = 400", "false stops",
                              "unsettled after", "mean stop t"], settings)
    text += "\n\n" + para(ctx, "The default setting, case by case (K*, beta, omega0; the"
                                 " worst error of the stated values against the truth):")
    text += "\n\n" + table(["case", "state at t = 400", "state at the stop", "stop t",
                              "within 1% from t", "error at the stop", "false"], per_case)
    return text


# ---------------------------------------------------------------------------------------
# docs/convergence.md: a map point's two grids (piezoflag map-error --order)


@block("two_grid_map_point")
def _(d, ctx):
    lim = common_limit(d)
    rows = {num(r["h"]): r for r in d.rows("long_windows_retracted.csv")}
    fine3 = sorted(rows)[:3]  # 0.0055, 0.0078, 0.011
    p = three_level([h for h in fine3], [num(rows[h]["cp"]) for h in fine3])["p"]
    r = 0.02 / 0.0156
    out = []
    for q, col in (("omega", "omega"), ("tip p2p", "tip_p2p"), ("Cp", "cp")):
        f2, f1 = num(rows[0.02][col]), num(rows[0.0156][col])
        ext = f1 + (f1 - f2) / (r ** p - 1)
        band = 3 * abs(f1 - f2) / (r ** p - 1)
        ref = lim[{"omega": "omega", "tip p2p": "p2p", "Cp": "cp"}[q]]
        out.append([q, sig(f2, 5), sig(f1, 5), sig(ext, 5), f"{pct(band / abs(ext), 1, False)}",
                    err(ext, ref), err(f1, ref)])
    text = para(ctx, f"""A map point on two grids of this family, h = 0.02 and 0.0156 (what
        `piezoflag map-error --order {fx(p, 2)}` states per point; the order is Cp's of the three
        finest levels above), at the section 4 point against the common limit:""")
    text += "\n\n" + table(["quantity", "h = 0.02", "h = 0.0156", "extrapolated", "band (3 x)",
                              "extrapolated: error", "h = 0.0156: error"], out)
    return text


@block("map_points_refinement")
def _(d, ctx):
    """Figure-12 points refined beyond a map's two grids: the two-grid estimate at the
    section 4 point's order against the points' own estimate from their finest levels."""
    lw = {num(r["h"]): r for r in d.rows("long_windows_retracted.csv")}
    fine3 = sorted(lw)[:3]
    p = three_level(fine3, [num(lw[h]["cp"]) for h in fine3])["p"]
    rows = d.rows("map_points_refinement_h002.csv")
    points = []
    for r in rows:
        key = (r["circuit.beta"], r["circuit.omega0"])
        if key not in points:
            points.append(key)
    out = []
    r12 = 0.02 / 0.0156
    for b, w in points:
        lv = {num(r["h"]): r for r in rows if (r["circuit.beta"], r["circuit.omega0"]) == (b, w)}
        hs = sorted(lv)  # finest first
        unsettled = [h for h in hs if lv[h]["settling"] != "settled"]
        for q, col in (("omega", "omega"), ("tip p2p", "tip_p2p"), ("Cp", "cp")):
            f02, f0156 = num(lv[0.02][col]), num(lv[0.0156][col])
            two = f0156 + (f0156 - f02) / (r12 ** p - 1)
            band = 3 * abs(f0156 - f02) / (r12 ** p - 1)
            est = three_level(hs[:3], [num(lv[h][col]) for h in hs[:3]])
            # As `converge` says it (src/analysis/convergence.cpp): divergent for |R| at or
            # above log r21 / log r32 (R = e21/e32, finest first), else oscillatory for
            # R < 0 and monotone for R > 0; only the last has an order.
            h1, h2, h3 = hs[:3]
            limit = math.log(h2 / h1) / math.log(h3 / h2)
            kind = ("divergent" if abs(est["R"]) >= limit else
                    "oscillatory" if est["R"] < 0 else "monotone")
            if unsettled or est["p"] is None or kind != "monotone":
                note = ("not settled: h = " + ", ".join(fx(h, 4) for h in unsettled) if unsettled
                        else f"{kind} (R = {fx(est['R'], 2)}) over h = {', '.join(fx(h, 4) for h in hs[:3])}")
                out.append([f"{b}, {w}", q, sig(two, 5), pct(band / abs(two), 1, False),
                            sig(num(lv[hs[0]][col]), 5) + " (finest)", "-",
                            err(two, num(lv[hs[0]][col])) + " (vs finest)", note])
                continue
            out.append([f"{b}, {w}", q, sig(two, 5), pct(band / abs(two), 1, False),
                        sig(est["value"], 5), fx(est["p"], 2), err(two, est["value"]),
                        f"h = {', '.join(fx(h, 4) for h in hs[:3])}"])
    text = para(ctx, f"""Three figure-12 points run on finer grids of the same family (`piezoflag
        converge` with the spacings below; every level until settled). The map's two-grid
        estimate (h = 0.02 and 0.0156 at the section 4 point's order {fx(p, 2)}, band 3 x) against
        each point's own estimate from its three finest levels (Celik's observed order):""")
    text += "\n\n" + table(["beta, omega0", "quantity", "two grids", "band", "finest three",
                              "order", "two grids: error", "levels / note"], out)
    return text


# ---------------------------------------------------------------------------------------
# docs/paper-comparison.md: figure 12 with settled points, from rest and from neighbours


def fig12_optima_rows(rows):
    """Per beta: the settled RC Cp, the settled best omega0, its Cp and the ratio."""
    out, betas = [], []
    for r in rows:
        if r["circuit.beta"] not in betas:
            betas.append(r["circuit.beta"])
    for b in betas:
        group = [r for r in rows if r["circuit.beta"] == b and r["settling"] == "settled"
                 and num(r["cp"]) is not None]
        rc = [r for r in group if num(r["circuit.omega0"]) == 0]
        if not group:
            out.append([b, "-", "-", "-", "-"])
            continue
        best = max(group, key=lambda r: num(r["cp"]))
        # An RC flag that does not flap harvests next to nothing: a ratio to it says nothing.
        still = bool(rc) and rc[0]["mode"] in ("straight", "small-deflection")
        rc_cell = ("not settled" if not rc else
                   f"{sig(num(rc[0]['cp']), 2)} ({rc[0]['mode']})" if still else sig(num(rc[0]["cp"]), 3))
        gain = "-" if not rc or still else ratio(num(best["cp"]), num(rc[0]["cp"]))
        out.append([b, rc_cell, best["circuit.omega0"], sig(num(best["cp"]), 3), gain])
    return out


def map_point(r):
    return f"beta = {r['circuit.beta']}, omega0 = {r['circuit.omega0']}"


@block("fig12_settled_rest")
def _(d, ctx):
    return settled_map_summary(d, ctx, "fig12_settled_rest_h002.csv")


@block("fig12_settled_k04")
def _(d, ctx):
    return settled_map_summary(d, ctx, "fig12_settled_k04_h002.csv")


def settled_map_summary(d, ctx, name):
    """A settled figure-12 map: how many points settled and when, those that did not, and
    the best settled point per load."""
    rows = d.rows(name)
    settled = [r for r in rows if r["settling"] == "settled"]
    unsettled = [r for r in rows if r["settling"] != "settled"]
    stops = sorted(num(r["t_reached"]) for r in settled)
    text = para(ctx, f"""From rest, {len(settled)} of the {len(rows)} points settled by the cap
        (t = 400), at t = {fx(stops[0], 0)} to {fx(stops[-1], 0)} (median
        {fx(stops[len(stops) // 2], 0)}).
        {('Not settled by t = 400: ' + '; '.join(map_point(r) for r in unsettled) + '.') if unsettled else ''}
        The best settled point per load:""")
    text += "\n\n" + table(["beta", "Cp, RC", "best omega0", "Cp", "/ RC"], fig12_optima_rows(rows))
    return text


FLUTTER = ("symmetric-flutter", "asymmetric-flutter")


def lock_in(rows):
    """A beta row's lock-in, as the paper's figure 6 describes it: after the circuit comes
    into play, omega rises with omega0 below it. Here: the longest run of consecutive
    settled flutter points with omega0 > 0 along which omega rises while it stays between
    0.4 omega0 and omega0; lock-in when it has three points or more. Returns (run, the
    row's lowest omega over omega0 > 0 and its omega0)."""
    pts = sorted(((num(r["circuit.omega0"]), num(r["omega"])) for r in rows
                  if num(r["circuit.omega0"]) > 0 and r["settling"] == "settled"
                  and r["mode"] in FLUTTER), key=lambda p: p[0])
    best, cur = [], []
    for w0, w in pts:
        ok = 0.4 * w0 <= w < w0
        if ok and cur and w > cur[-1][1]:
            cur.append((w0, w))
        else:
            cur = [(w0, w)] if ok else []
        if len(cur) > len(best):
            best = list(cur)
    lowest = min(pts, key=lambda p: p[1]) if pts else None
    return (best if len(best) >= 3 else []), lowest


@block("fig6_lock_in")
def _(d, ctx):
    """The paper's figure 6 claim: lock-in vanishes for beta <= 0.4 at K* = 0.25 and for
    beta <= 0.1 at K* = 0.4, checked on the settled maps."""
    out = []
    agree = total = 0
    for k, name, bound in ((0.25, "fig12_settled_rest_h002.csv", 0.4),
                           (0.4, "fig12_settled_k04_h002.csv", 0.1)):
        rows = d.rows(name)
        for beta in sorted({num(r["circuit.beta"]) for r in rows}):
            rr = [r for r in rows if num(r["circuit.beta"]) == beta]
            rc = next(r for r in rr if num(r["circuit.omega0"]) == 0)
            run, lowest = lock_in(rr)
            paper = beta > bound
            ours = bool(run)
            total += 1
            agree += paper == ours
            rc_text = (f"{fx(num(rc['omega']), 3)} ({rc['mode'].replace('-', ' ')}"
                       f"{'' if rc['settling'] == 'settled' else ', not settled'})")
            out.append([k, f"{beta:g}", rc_text,
                        f"{fx(lowest[1], 3)} at {lowest[0]:g}" if lowest else "-",
                        (f"omega0 {run[0][0]:g} to {run[-1][0]:g}: omega "
                         f"{fx(run[0][1], 2)} to {fx(run[-1][1], 2)}") if run else "none",
                        "yes" if paper else "no", "yes" if paper == ours else "**no**"])
    text = table(["K*", "beta", "omega, RC", "lowest omega (at omega0)",
                  "lock-in here", "the paper's", "agree"], out)
    text += "\n\n" + para(ctx, f"""The two agree on {agree} of the {total} loads.""")
    return text


def fundamental_mode_cp(r):
    """Cp of the sweep table's DMD mode at the flapping frequency: of dmd1..3, the one not
    decaying (|growth| < 0.05) whose frequency is nearest omega, within 5%; None if none."""
    omega = num(r["omega"])
    best = None
    for k in (1, 2, 3):
        f, g, c = (num(r.get(f"dmd{k}_{q}", "")) for q in ("frequency", "growth_rate", "cp"))
        if None in (f, g, c, omega) or abs(g) >= 0.05 or abs(f - omega) > 0.05 * omega:
            continue
        if best is None or abs(f - omega) < best[0]:
            best = (abs(f - omega), c)
    return best[1] if best else None


def log_parabola_peak(xs, ys):
    """The peak of the parabola in log x through the largest y and its two neighbours:
    (x, y), or None at an end of the range."""
    i = max(range(len(ys)), key=lambda k: ys[k])
    if i == 0 or i == len(ys) - 1:
        return None
    u = [math.log(xs[k]) for k in (i - 1, i, i + 1)]
    v = [ys[k] for k in (i - 1, i, i + 1)]
    d1 = (v[1] - v[0]) / (u[1] - u[0])
    d2 = (v[2] - v[1]) / (u[2] - u[1])
    a = (d2 - d1) / (u[2] - u[0])
    if a >= 0:
        return None
    b = d1 - a * (u[0] + u[1])
    um = -b / (2 * a)
    return math.exp(um), a * um * um + b * um + (v[1] - a * u[1] * u[1] - b * u[1])


@block("fig16_alpha")
def _(d, ctx):
    """Figure 16: the RC optimum over beta at each coupling alpha (K* 0.25)."""
    rows = d.rows("fig16_settled_h002.csv")
    out = []
    for alpha in sorted({num(r["circuit.alpha"]) for r in rows}):
        rr = sorted((r for r in rows if num(r["circuit.alpha"]) == alpha and r["settling"] == "settled"),
                    key=lambda r: num(r["circuit.beta"]))
        if not rr:
            continue
        betas = [num(r["circuit.beta"]) for r in rr]
        cps = [num(r["cp"]) for r in rr]
        i = max(range(len(cps)), key=lambda k: cps[k])
        top = rr[i]
        wb = num(top["omega"]) * betas[i]
        # omega beta at the parabola's peak: omega interpolated linearly in log beta
        peak = log_parabola_peak(betas, cps)
        if peak:
            bp = peak[0]
            j = i if bp >= betas[i] else i - 1
            t = (math.log(bp) - math.log(betas[j])) / (math.log(betas[j + 1]) - math.log(betas[j]))
            wp = (num(rr[j]["omega"]) * (1 - t) + num(rr[j + 1]["omega"]) * t) * bp
        n_all = sum(1 for r in rows if num(r["circuit.alpha"]) == alpha)
        out.append([f"{alpha:g}", f"{len(rr)} of {n_all}", f"{betas[i]:g}", fx(wb, 2),
                    fx(wp, 2) if peak else "-", sig(cps[i], 3), sig(cps[i] / alpha ** 2, 3)])
    text = table(["alpha", "settled", "best beta", "omega beta there",
                  "omega beta at the peak (log-parabola)", "Cp max", "Cp max / alpha^2"], out)
    peaks = [(float(r[0]), r[4]) for r in out if r[4] != "-"]
    if len(peaks) >= 2:
        strong, weak = max(peaks), min(peaks)
        text += "\n\n" + para(ctx, f"""The peak's omega beta is {strong[1]} at alpha =
            {strong[0]:g} and {weak[1]} at alpha = {weak[0]:g}: it
            {'moves toward 1' if float(weak[1]) > float(strong[1]) else 'does not move toward 1'}
            as the coupling weakens.""")
    return text


@block("fig7_settled")
def _(d, ctx):
    """Figure 7: Cp against beta at alpha = 0.9 (K* 0.25, RC), every point settled or marked."""
    rows = sorted((r for r in d.rows("fig16_settled_h002.csv") if num(r["circuit.alpha"]) == 0.9),
                  key=lambda r: num(r["circuit.beta"]))
    out = []
    for r in rows:
        beta, cp = num(r["circuit.beta"]), num(r["cp"])
        c1 = fundamental_mode_cp(r)
        out.append([f"{beta:g}", fx(num(r["omega"]), 3), fx(num(r["amplitude"]), 3),
                    r["mode"].replace("-", " "),
                    f"{sig(cp, 3)} +- {sig(num(r['cp_stderr']), 1)}" if num(r["cp_stderr"]) else sig(cp, 3),
                    r["settling"], fx(c1 / cp, 3) if c1 is not None and cp else "-",
                    sig(num(r["omega"]) * beta, 3), fx(num(r["t_reached"]), 0)])
    text = table(["beta", "omega", "tip p2p", "mode", "Cp", "settling", "Cp_1 / Cp",
                  "omega beta", "stopped at t"], out)
    settled = [r for r in rows if r["settling"] == "settled"]
    top = max(settled, key=lambda r: num(r["cp"]))
    text += "\n\n" + para(ctx, f"""The largest settled Cp is at beta = {num(top['circuit.beta']):g},
        omega beta = {sig(num(top['omega']) * num(top['circuit.beta']), 3)} (the paper's figure 7:
        0.22).""")
    return text


MODE_SHORT = {"symmetric-flutter": "SF", "asymmetric-flutter": "AF", "small-deflection": "SD",
              "large-deflection": "LD", "straight": "S", "irregular": "irregular"}


@block("fig5_settled")
def _(d, ctx):
    """Figure 5 from settled runs: per stiffness the modes of the settled points, and the RC
    column against beta (the paper's reading of it: the resistance stiffens the flag)."""
    out = []
    for k, name in ((0.1, "fig5_settled_k01_h002.csv"), (0.25, "fig12_settled_rest_h002.csv"),
                    (0.4, "fig12_settled_k04_h002.csv")):
        rows = d.rows(name)
        settled = [r for r in rows if r["settling"] == "settled"]
        counts = {}
        for r in settled:
            counts[MODE_SHORT.get(r["mode"], r["mode"])] = counts.get(MODE_SHORT.get(r["mode"], r["mode"]), 0) + 1
        flutter = counts.get("SF", 0) + counts.get("AF", 0)
        rc = sorted((r for r in rows if num(r["circuit.omega0"]) == 0), key=lambda r: num(r["circuit.beta"]))
        rc_text = ", ".join(f"{num(r['circuit.beta']):g}: {MODE_SHORT.get(r['mode'], r['mode'])}"
                            + ("" if r["settling"] == "settled" else " (not settled)") for r in rc)
        betas = sorted({num(r["circuit.beta"]) for r in rows})
        w0s = sorted({num(r["circuit.omega0"]) for r in rows})
        out.append([f"{k:g}", f"{len(betas)} x {len(w0s)}", f"{len(settled)} of {len(rows)}",
                    ", ".join(f"{m} {n}" for m, n in sorted(counts.items(), key=lambda x: -x[1])),
                    pct(flutter / len(settled), 0, sign=False) if settled else "-", rc_text])
    return table(["K*", "beta x omega0", "settled", "modes of the settled points",
                  "flutter (SF, AF)", "RC column (beta: mode)"], out)


@block("settled_map_costs")
def _(d, ctx):
    """What each settled map cost on the development machine: one core per case (wall_time,
    beside other work), and the simulated time."""
    maps = [("figure 12, K* 0.25, from rest", "fig12_settled_rest_h002.csv", False),
            ("figure 12, K* 0.4, from rest", "fig12_settled_k04_h002.csv", False),
            ("figure 12, K* 0.4, from the neighbour (the branches only)",
             "fig12_settled_k04_seeded_h002.csv", True),
            ("figures 7 and 16 (alpha x beta)", "fig16_settled_h002.csv", False),
            ("figure 6: the small inductor and baselines", "fig6_small_inductor_h002.csv", False),
            ("figure 11 (DMD sequence)", "fig11_cases_h002.csv", False)]
    if (d.dir / "fig5_settled_k01_h002.csv").is_file():
        maps.insert(4, ("figure 5, K* 0.1", "fig5_settled_k01_h002.csv", False))
    out = []
    for name, f, branches in maps:
        rows = d.rows(f)
        if branches:
            rows = [r for r in rows if r["seeded_from"]]
        t = sum((num(r["t_reached"]) or 0) - ((num(r.get("seeded_at", "")) or 0) if r.get("seeded_from") else 0)
                for r in rows)
        w = sum(num(r["wall_time"]) or 0 for r in rows)
        settled = sum(r["settling"] == "settled" for r in rows)
        out.append([name, f"{len(rows)} ({settled} settled)", fx(t, 0), fx(w / 60, 0),
                    fx(w / t, 2) if t else "-"])
    return table(["map", "runs", "simulated time", "CPU (min, one core per run)",
                  "s per time unit"], out)


def bench_interfaces(d):
    """docs/data/bench_interfaces.txt: per interface and scene (heave, flow) the RC and the
    interface rows (wall_s, steps, residuals, jacobians, events) and the ratio row."""
    out, iface, scene = {}, None, None
    for line in d.path("bench_interfaces.txt").read_text(encoding="utf-8").splitlines():
        if line.startswith("#") or not line.strip():
            continue
        m = re.match(r"(forced heave|flow):.*\| (\w+) C_s", line)
        if m:
            scene, iface = ("heave" if m.group(1) == "forced heave" else "flow"), m.group(2)
            out.setdefault(iface, {})[scene] = {}
            continue
        f = line.split()
        if scene and f and f[0] in ("rc", iface, "ratio"):
            out[iface][scene][f[0] if f[0] != iface else "it"] = [float(x) for x in f[1:]]
    return out


@block("bench_interfaces")
def _(d, ctx):
    b = bench_interfaces(d)
    rows = []
    for iface, sc in b.items():
        h, f = sc["heave"], sc["flow"]
        rows.append([iface, fx(h["ratio"][1], 2), fx(h["ratio"][2], 2), fx(h["it"][4], 0),
                     fx(f["ratio"][0], 2), fx(f["ratio"][2], 2), fx(f["it"][4], 0)])
    return table(["interface", "heave: steps / RC", "residuals / RC", "switchings",
                  "flow: wall / RC", "residuals / RC", "switchings"], rows)


def interfaces_flow_rows(d, h):
    return [r for r in d.rows("interfaces_flow_h002.csv") if same(r["h"], h)]


@block("interfaces_flow")
def _(d, ctx):
    """The interfaces side by side in the flow at h = 0.02 (scripts/interface_flow_table.py):
    each case's delivered power with its sampling error, the power taken from the flag,
    and the delivered power over the best plain bridge's at the same coupling."""
    rows = interfaces_flow_rows(d, 0.02)
    best_bridge = {}
    for r in rows:
        if r["interface"] == "bridge":
            best_bridge[r["alpha"]] = max(best_bridge.get(r["alpha"], 0.0), float(r["p_load"]))
    out = []
    for r in rows:
        ref = best_bridge.get(r["alpha"])
        out.append([r["alpha"], r["interface"], r["setting"], r["settling"], fx(float(r["omega"]), 3),
                    fx(float(r["amplitude_p2p"]), 3), r["mode"],
                    f"{float(r['p_load']):.4f} ± {float(r['p_load_se']):.1g}", f"{float(r['cp']):.4f}",
                    fx(float(r["p_load"]) / ref, 2) if ref else "", r.get("switchings", ""),
                    pct(float(r["defect"]), 2, sign=False)])
    return table(["alpha", "interface", "load", "settling", "omega", "tip p2p", "mode",
                  "P delivered ± s.e.", "Cp (taken)", "P / best bridge", "switchings / half period",
                  "balance defect"], out)


# The two-grid estimate of the flow comparison: the order map-error assumes on this family
# (Cp's observed order at the section 4 point, docs/convergence.md), Roache's factor of
# safety 3 for two grids.
INTERFACES_ORDER, INTERFACES_FS = 1.69, 3.0


@block("interfaces_flow_grids")
def _(d, ctx):
    """Each interface's best load on h = 0.02 and 0.0156: the delivered power on both, the
    two-grid extrapolation and its band, and the ratio to the best bridge's extrapolated
    power at the same coupling."""
    coarse = {(r["alpha"], r["interface"], r["setting"]): r for r in interfaces_flow_rows(d, 0.02)}
    fine = {(r["alpha"], r["interface"], r["setting"]): r for r in interfaces_flow_rows(d, 0.0156)}
    ratio = (0.02 / 0.0156) ** INTERFACES_ORDER - 1.0
    est = {}
    for k, f in fine.items():
        if k not in coarse:
            continue
        pc, pf = float(coarse[k]["p_load"]), float(f["p_load"])
        est[k] = (pc, pf, pf + (pf - pc) / ratio, INTERFACES_FS * abs(pf - pc) / ratio)
    bridge = {k[0]: v[2] for k, v in est.items() if k[1] == "bridge"}
    out = []
    for k, (pc, pf, pe, band) in est.items():
        settled = "both" if coarse[k]["settling"] == fine[k]["settling"] == "settled" else \
            f"{coarse[k]['settling']} / {fine[k]['settling']}"
        ref = bridge.get(k[0])
        out.append([k[0], k[1], k[2], settled, f"{pc:.4f}", f"{pf:.4f}", f"{pe:.4f}",
                    pct(band / abs(pe), 1, sign=False), fx(pe / ref, 2) if ref else ""])
    return table(["alpha", "interface", "load", "settled", "P (h 0.02)", "P (h 0.0156)",
                  "P extrapolated", "band", "P / bridge (extrapolated)"], out)


@block("fig12_bands_k04")
def _(d, ctx):
    """The two-grid band of each point of the K* = 0.4 map's best region (map-error), and
    what the second grid costs."""
    me = d.rows("fig12_bands_k04_map_error.csv")
    coarse = {r["case"]: r for r in d.rows("fig12_bands_k04_h002.csv")}
    fine = {r["case"]: r for r in d.rows("fig12_bands_k04_h0156.csv")}
    out, rel = [], []
    for r in me:
        c, f = coarse[r["case"]], fine[r["case"]]
        if r["Cp_note"]:
            cell = "none: " + r["Cp_note"].split(":")[0]
        else:
            b = num(r["Cp_band"]) / abs(num(r["Cp_extrapolated"]))
            rel.append(b)
            cell = f"{sig(num(r['Cp_extrapolated']), 4)} +- {pct(b, 1, sign=False)}"
        ob = (pct(num(r["omega_band"]) / abs(num(r["omega_extrapolated"])), 2, sign=False)
              if not r["omega_note"] else "-")
        out.append([f"{num(r['circuit.beta']):g}", f"{num(r['circuit.omega0']):g}",
                    sig(num(c["cp"]), 4), sig(num(f["cp"]), 4), cell, ob])
    text = table(["beta", "omega0", "Cp, h = 0.02", "Cp, h = 0.0156", "Cp extrapolated +- band",
                  "omega band"], out)
    ratios = sorted(num(fine[k]["wall_time"]) / (num(fine[k]["t_reached"]) or 1) /
                    (num(coarse[k]["wall_time"]) / (num(coarse[k]["t_reached"]) or 1))
                    for k in fine)
    med = ratios[len(ratios) // 2]
    rel.sort()
    text += "\n\n" + para(ctx, f"""{len(rel)} of the {len(me)} points get a band: Cp's
        relative band is {pct(rel[0], 1, sign=False)} to {pct(rel[-1], 1, sign=False)} (median
        {pct(rel[len(rel) // 2], 1, sign=False)}). A time unit on h = 0.0156 cost {fx(med, 2)}
        times one on h = 0.02 (the median over the points, both beside other work), so a map
        with bands costs about {fx(1 + med, 1)} times the map alone.""")
    return text


@block("fig6_small_inductor")
def _(d, ctx):
    """Figure 6(a)'s claim: a small inductor (omega0 = 0.1) turns the RC circuit's
    asymmetric flutter into symmetric flutter (K* = 0.25); and the alpha = 0 baselines."""
    rows = d.rows("fig6_small_inductor_h002.csv")
    rc = {num(r["circuit.beta"]): r for r in d.rows("fig12_settled_rest_h002.csv")
          if num(r["circuit.omega0"]) == 0}
    out, switched, total = [], 0, 0
    for r in rows:
        if num(r["circuit.alpha"]) == 0:
            continue
        beta = num(r["circuit.beta"])
        a = rc.get(beta)
        state = lambda q: (f"{MODE_SHORT.get(q['mode'], q['mode'])}: omega {fx(num(q['omega']), 3)}, "
                           f"p2p {fx(num(q['amplitude']), 2)}, mean {fx(num(q['mean_deflection']), 3)}"
                           + ("" if q["settling"] == "settled" else " (not settled)"))
        total += 1
        switched += r["mode"] == "symmetric-flutter"
        out.append([f"{beta:g}", state(a) if a else "-", state(r)])
    text = table(["beta", "RC (omega0 = 0)", "omega0 = 0.1"], out)
    base = [r for r in rows if num(r["circuit.alpha"]) == 0]
    text += "\n\n" + para(ctx, f"""At omega0 = 0.1, {switched} of the {total} loads whose RC flag
        flutters asymmetrically flutter symmetrically. The alpha = 0 baselines of figure 6:
        """ + "; ".join(f"K* = {num(r['flag.stiffness']):g}: omega_s = {fx(num(r['omega']), 3)}, "
                        f"A_s = {fx(num(r['amplitude']), 3)}" for r in base) + ".")
    return text


@block("fig4_wakes")
def _(d, ctx):
    """The paper's figure 4: each panel's mode and wake pattern, named from the vorticity
    at several lines behind the flag, against the paper's."""
    rows = d.rows("fig4_wakes_h002.csv")
    stations = sorted({num(r["x"]) for r in rows})
    panels = sorted({r["panel"] for r in rows})
    out = []
    same_wake = 0
    for p in panels:
        rr = {num(r["x"]): r for r in rows if r["panel"] == p}
        r0 = rr[stations[0]]
        paper = r0["paper_wake"].split(" (")[0]
        cells = []
        for x in stations:
            w = rr[x]["wake"]
            cells.append(w if w == paper else f"**{w}**")
        same_wake += sum(rr[x]["wake"] == paper for x in stations)
        mode = r0["mode"].replace("-", " ")
        out.append([f"({p}) K* {r0['flag.stiffness']}, beta {num(r0['circuit.beta']):g}, "
                    f"omega0 {num(r0['circuit.omega0']):g}",
                    f"{r0['paper_mode']}, {r0['paper_wake']}",
                    mode + ("" if mode == r0["paper_mode"] else " (**differs**)") +
                    ("" if r0["settling"] == "settled" else ", not settled")] + cells)
    text = table(["panel", "the paper's mode and wake", "mode here"] +
                 [f"wake at x = {x:g}" for x in stations], out)
    words = f"""The patterns named here are the paper's at {same_wake} of the {len(rows)}
        panel-stations (bold: another pattern)."""
    shiver = [r for r in rows if r["mode"] == "large-deflection" and num(r["wake_omega"])]
    if shiver:
        r = shiver[0]
        words += f""" At ({r['panel']}) the tip's omega is {fx(num(r['omega']), 2)} and the
            wake's own {fx(num(r['wake_omega']), 2)} (x = {num(r['x']):g}), a ratio of
            {fx(num(r['omega']) / num(r['wake_omega']), 2)}."""
    return text + "\n\n" + para(ctx, words)


@block("fig12_seeding_k04")
def _(d, ctx):
    return seeding_summary(d, ctx, "fig12_settled_k04_seeded_h002.csv", "fig12_settled_k04_h002.csv")


def seeding_summary(d, ctx, seeded_name, rest_name):
    """A seed = "both" map: what starting from the settled neighbour saved in simulated
    time, how many points settled each way, and the points that landed on another state
    than from rest (another mode in a table; the same mode, other numbers, counted)."""
    seeded = d.rows(seeded_name)
    rest = {r["case"]: r for r in d.rows(rest_name)}
    settled = [r for r in seeded if r["settling"] == "settled"]
    settled_rest = [r for r in rest.values() if r["settling"] == "settled"]
    n_seeded = sum(1 for r in seeded if r["seeded_from"])
    t_rest = sum(num(r["t_reached"]) for r in rest.values())
    t_seed = sum(num(r["t_reached"]) - (num(r["seeded_at"]) if r["seeded_from"] else 0)
                 for r in seeded)
    only_seeded = [r for r in settled if rest[r["case"]]["settling"] != "settled"]
    other_mode = [r for r in seeded if r["hysteresis"].startswith("different") and r["mode"] != r["rest_mode"]]
    other_numbers = [r for r in seeded if r["hysteresis"].startswith("different") and r["mode"] == r["rest_mode"]]
    same = sum(1 for r in seeded if r["hysteresis"] == "same state")
    text = para(ctx, f"""Seeded, {n_seeded} of the {len(seeded)} cases started from a settled
        neighbour (the others, with none, are their starts from rest) and {len(settled)}
        settled, against {len(settled_rest)} from rest; {len(only_seeded)} settled only when
        seeded. Summed over the map, the runs took {fx(t_rest, 0)} time units from rest and
        {fx(t_seed, 0)} seeded ({pct(t_seed / t_rest - 1, 0)}); on one grid the cost follows
        the time. Of the {n_seeded} seeded points, {same} landed on the state the start from
        rest found, {len(other_numbers)} on the same mode with omega, p2p or Cp (a still
        flag: its mean deflection) more than 1% apart, and {len(other_mode)} on another
        mode (both kept in the tables):""")
    def cp_text(x):
        return sig(x, 3) if abs(x) >= 1e-4 else f"{x:.1e}"
    text += "\n\n" + table(["beta", "omega0", "from the neighbour", "from rest"],
                            [[f"{num(r['circuit.beta']):g}", f"{num(r['circuit.omega0']):g}",
                              f"{r['mode'].replace('-', ' ')}, Cp {cp_text(num(r['cp']))}",
                              f"{r['rest_mode'].replace('-', ' ')}, Cp {cp_text(num(r['rest_cp']))}"
                              + ("" if rest[r['case']]['settling'] == 'settled' else " (not settled)")]
                             for r in other_mode])
    return text


@block("optimize_heave_output")
def _(d, ctx):
    """The printed answer of examples/optimize_heave_rlc.toml, as committed."""
    text = d.path("optimize_heave_rlc.txt").read_text(encoding="utf-8")
    return "```\n" + text + ("" if text.endswith("\n") else "\n") + "```"


def grid_index(values, x, log):
    """x's position on a map's axis of sorted distinct values, in grid spacings (0 at the
    first value; linear interpolation, on log values for a log axis)."""
    f = (lambda v: math.log(v)) if log else (lambda v: v)
    vs = [f(v) for v in values]
    fx_ = f(x)
    if fx_ <= vs[0]:
        return (fx_ - vs[0]) / (vs[1] - vs[0])
    for i in range(len(vs) - 1):
        if fx_ <= vs[i + 1]:
            return i + (fx_ - vs[i]) / (vs[i + 1] - vs[i])
    return len(vs) - 1 + (fx_ - vs[-1]) / (vs[-1] - vs[-2])


def optimizer_study(d, study):
    """An optimize study's committed table and report: docs/data/optimize_STUDY.csv (its
    optimize.csv) and optimize_STUDY_report.json (optimize.json's report)."""
    rows = d.rows(f"optimize_{study}.csv")
    report = json.loads(d.path(f"optimize_{study}_report.json").read_text(encoding="utf-8"))
    return rows, report


def simulated_time(r):
    """The time units a run simulated itself (a branch counts from its switch)."""
    t = num(r["t_reached"]) or 0.0
    return t - (num(r.get("seeded_at", "")) or 0.0) if r.get("seeded_from") else t


def optimizer_comparison(d, ctx, study, reference, axes, box):
    """The optimizer's answer beside a dense settled map's best point. axes: [(key, log)];
    box: {key: (min, max)} of the study."""
    rows, rep = optimizer_study(d, study)
    ref = [r for r in d.rows(reference) if r["settling"] == "settled" and num(r["cp"]) is not None]
    inside = [r for r in ref if all(box[k][0] <= num(r[k]) <= box[k][1] for k, _ in axes)]
    best_all = max(ref, key=lambda r: num(r["cp"]))
    best_box = max(inside, key=lambda r: num(r["cp"]))
    all_ref = d.rows(reference)
    t_grid = sum(simulated_time(r) for r in all_ref)
    w_grid = sum(num(r["wall_time"]) or 0.0 for r in all_ref)
    runs = [r for r in rows if r["kind"] != "guideline"]
    t_opt = sum(simulated_time(r) for r in rows)
    # The map's seconds per simulated time unit price the study's runs too: one grid, one
    # cost per time unit, and a run continued from its checkpoint records only its last
    # part's wall time.
    rate = w_grid / t_grid
    w_opt = t_opt * rate
    be, mo = rep["best_evaluation"], rep["model_optimum"]
    keys = [k for k, _ in axes]

    def at(values):
        return [sig(float(values[k]), 3) for k in keys]

    table_rows = [
        [f"dense map, best in the box ({len(all_ref)} runs)"] + at(best_box) +
        [sig(num(best_box["cp"]), 4), fx(t_grid, 0), fx(w_grid / 60, 0)],
    ]
    if best_all is not best_box:
        table_rows.append(["dense map, best of all"] + at(best_all) + [sig(num(best_all["cp"]), 4), "", ""])
    table_rows += [
        [f"optimizer, best run: case {be['case']} ({len(runs)} runs and the guideline's)"] + at(be["values"]) +
        [f"{sig(be['objective'], 4)} +- {sig(be['objective_sd'], 1)}", fx(t_opt, 0), fx(w_opt / 60, 0)],
        ["optimizer, model optimum"] + at(mo["values"]) +
        [f"{sig(mo['objective'], 4)} +- {sig(mo['objective_sd'], 1)}", "", ""],
    ]
    g = rep.get("guideline")
    if g and g.get("objective") is not None and g.get("rule") == "rectifier":
        gv = {k: mo["values"][k] for k in keys}
        gv[g["key"]] = g["load_beta"]
        table_rows.append([f"standard rectifier rule pi/(2 omega), omega = {sig(g['omega_s'], 3)} (1 run)"] +
                          at(gv) + [sig(g["objective"], 4), "", ""])
    elif g and g.get("objective") is not None:
        gv = {k: mo["values"][k] for k in keys}
        if "circuit.beta" in gv:
            gv["circuit.beta"] = g["beta"]
        if "circuit.omega0" in gv:
            gv["circuit.omega0"] = g["omega0"]
        table_rows.append(["paper guideline at that beta (1 run)"] + at(gv) +
                          [sig(g["objective"], 4), "", ""])
    text = table(["", *keys, "Cp", "time simulated", "CPU (min)"], table_rows)
    offs = []
    for k, log in axes:
        values = sorted({num(r[k]) for r in inside})
        off = grid_index(values, be["values"][k], log) - grid_index(values, num(best_box[k]), log)
        offs.append(f"{k} {fx(abs(off), 2)}")
    n_total = len(rows)
    text += "\n\n" + para(ctx, f"""The best run's Cp is {pct(be['objective'] / num(best_box['cp']) - 1, 1)}
        against the map's best in the box, and {pct(be['objective'] / num(best_all['cp']) - 1, 1)}
        against its best of all. Its position is off the map's best by
        {', '.join(offs)} grid spacings. The study took {n_total} runs, against the map's
        {len(all_ref)}, and simulated {ratio(t_opt, t_grid)}x the map's time. CPU: the
        map's summed run time, and the study's time at the map's {sig(rate, 2)} s per time
        unit (one core).""")
    rest = [simulated_time(r) for r in rows if not r.get("seeded_from")]
    seeded = [simulated_time(r) for r in rows if r.get("seeded_from")]
    n_settled = sum(1 for r in rows if r["settling"] == "settled")
    if seeded:
        text += "\n\n" + para(ctx, f"""{len(seeded)} of the {n_total} runs started from the nearest
            settled run and took {fx(sum(seeded) / len(seeded), 0)} time units each on average
            to settle after the switch, against {fx(sum(rest) / len(rest), 0)} from rest
            ({pct(sum(seeded) / len(seeded) / (sum(rest) / len(rest)) - 1, 0)}).
            {n_settled} of the {n_total} settled by the cap.""")
    return text


@block("optimize_fig12")
def _(d, ctx):
    return optimizer_comparison(d, ctx, "fig12_h002", "fig12_settled_rest_h002.csv",
                                [("circuit.beta", True), ("circuit.omega0", False)],
                                {"circuit.beta": (0.1, 30.0), "circuit.omega0": (0.25, 3.0)})


@block("optimize_fig12_k04")
def _(d, ctx):
    return optimizer_comparison(d, ctx, "fig12_k04_h002", "fig12_settled_k04_h002.csv",
                                [("circuit.beta", True), ("circuit.omega0", False)],
                                {"circuit.beta": (0.1, 30.0), "circuit.omega0": (0.25, 3.0)})


@block("optimize_rectifier")
def _(d, ctx):
    return optimizer_comparison(d, ctx, "rectifier_h002", "rectifier_load_settled_h002.csv",
                                [("electrode.0.load_beta", True)],
                                {"electrode.0.load_beta": (0.3, 10.0)})


def leading_dmd(modes):
    """Cp_1 and Cp_2 of a run's DMD modes (dicts with frequency, amplitude, cp): the two
    oscillating modes (frequency > 0) of largest amplitude, the analysis's ranking; and
    the second's frequency. None where there are not two."""
    osc = sorted((m for m in modes if num(m["frequency"]) > 0), key=lambda m: -num(m["amplitude"]))
    if len(osc) < 2:
        return None
    return num(osc[0]["cp"]), num(osc[1]["cp"]), num(osc[0]["frequency"]), num(osc[1]["frequency"])


@block("fig11_dmd")
def _(d, ctx):
    cases = d.rows("fig11_cases_h002.csv")
    modes = d.rows("fig11_modes_h002.csv")
    out = []
    for r in cases:
        lead = leading_dmd([m for m in modes if m["case"] == r["case"]])
        cp = num(r["cp"])
        if lead is None or cp is None:
            out.append([r["circuit.omega0"], sig(cp, 3) if cp else "-", "-", "-", "-", "-", r["settling"]])
            continue
        c1, c2, f1, f2 = lead
        out.append([r["circuit.omega0"], sig(cp, 3), sig(c1, 3), sig(c2, 3), fx(f2 / f1, 2),
                    f"{fx(c1 / cp, 2)} / {fx((c1 + c2) / cp, 2)}", r["settling"]])
    text = table(["omega0", "Cp", "Cp_1", "Cp_2", "f_2 / f_1", "Cp_1 / Cp, (Cp_1 + Cp_2) / Cp",
                  "settling"], out)
    sec = d.rows("section4_dmd_h002.csv")
    lead = leading_dmd(sec)
    cp_sec = num(d.rows("section4_dmd_cp_h002.csv")[0]["cp"])
    if lead:
        text += "\n\n" + para(ctx, f"""At the section 4 point (beta = 0.3, RC) on the same grid
            and with the same snapshots and rank, Cp_1 / Cp = {fx(lead[0] / cp_sec, 3)}
            (the paper: 0.91).""")
    return text


@block("sweep_grid_error")
def _(d, ctx):
    x, _, _ = sweeps_grid(d)
    s, r, p = x["sweeps"], x["sweeps_retracted"], x["paper_h002"]
    return para(ctx, f"""At the section 4 point this grid gives omega {below(1 + s['omega'], 1)} and
        Cp {below(1 + s['cp'], 1)} below the grid-converged values (t = 20 to 60; docs/convergence.md
        "Where the chosen setting is used"), and the paper's grid coarsened to h = 0.02 gives
        {below(1 + p['omega'], 1)} and {below(1 + p['cp'], 1)}. With the fitted example's
        coupling.edge_retraction = 0.75 it would be {pct(r['omega'])} and {pct(r['cp'])}.""")


# ---------------------------------------------------------------------------------------
# docs/paper-comparison.md


def s4(d, quantity):
    return d.row("section4_paper_grid_t60.csv", quantity=quantity)


@block("section4_paper_grid")
def _(d, ctx):
    om = s4(d, "omega (spectral peak of the tip)")
    dmd = s4(d, "DMD Im omega_1")
    b1 = s4(d, "DMD |b_1| (unit-norm mode on N+1 = 151 nodes; at the first snapshot)")
    c1 = s4(d, "DMD Cp_1/Cp (window-mean power)")
    cp = s4(d, "Cp")
    wall = s4(d, "wall seconds (2-core machine; shared with 2 other runs)")
    lead = para(ctx, f"""({fx(num(wall['piezoflag']), 0)} s on the 2-core development machine while
        two other simulations shared it.) The numbers are in
        {link(ctx, 'data/section4_paper_grid_t60.csv')}:""")
    t = table(["quantity", "piezoflag", "paper", "difference"], [
        ["flapping frequency omega (tip's spectral peak)", fx(num(om["piezoflag"]), 4),
         f"{om['paper']} (figure 6)", err(num(om["piezoflag"]), num(om["paper"]), 1)],
        ["DMD Im omega_1", fx(num(dmd["piezoflag"]), 4), dmd["paper"],
         err(num(dmd["piezoflag"]), num(dmd["paper"]), 1)],
        ["DMD \\|b_1\\| (unit-norm mode on the 151 nodes)", fx(num(b1["piezoflag"]), 2), b1["paper"],
         err(num(b1["piezoflag"]), num(b1["paper"]), 1)],
        ["Cp_1 / Cp", fx(num(c1["piezoflag"]), 3), c1["paper"], err(num(c1["piezoflag"]), num(c1["paper"]), 1)],
        ["Cp", fx(num(cp["piezoflag"]), 4), "(figure 7a: about 0.06-0.07 at beta 0.3)", ""]])
    return join(lead, t)


@block("section4_omega_limit")
def _(d, ctx):
    c = common_limit(d)
    om = s4(d, "omega (spectral peak of the tip)")
    own = sorted([c["omega_fitted"], c["omega_retracted"]])
    paper = num(om["paper"])
    return para(ctx, f"""Two families of grids, with and without the flag's points held back from its
        edges, extrapolate in common to omega = {fx(c['omega'], 4)} (their own limits
        {fx(own[0], 4)} and {fx(own[1], 4)}); the paper's grid, at {fx(num(om['piezoflag']), 4)}, is
        {below(num(om['piezoflag']), c['omega'])} below it, and the paper's {paper:g} is
        {pct(paper / c['omega'] - 1, 1, False)} above it.""")


SENSITIVITY = (("base", "none (alpha 0.9, beta 0.3, m* 1, Re 200)"), ("alpha_0.85", "alpha 0.85"),
               ("alpha_0.8", "alpha 0.8"), ("alpha_0", "alpha 0 (no piezoelectric coupling)"),
               ("beta_0.25", "beta 0.25"), ("mstar_0.9", "m* 0.9 (a flag 11% heavier)"), ("re_300", "Re 300"))


@block("coupling_sensitivity")
def _(d, ctx):
    rows = {r["label"]: r for r in d.rows("coupling_sensitivity_h002.csv")}
    base = num(rows["base"]["omega"])
    out = []
    for label, text in SENSITIVITY:
        r = rows[label]
        cp = num(r["Cp"])
        out.append([text, fx(num(r["omega"]), 4), fx(cp, 4) if cp else "0",
                    "" if label == "base" else err(num(r["omega"]), base, 1)])
    return table(["change", "omega", "Cp", "omega change"], out)


def mode_name(m):
    return m.replace("-", " ")


def omega_beta(x):
    return fx(x, 3) if x < 1 else sig(x, 3)


@block("rc_beta_k025")
def _(d, ctx):
    rows = d.rows("rc_beta_k025_h002.csv")
    c = common_limit(d)
    r03 = d.row("rc_beta_k025_h002.csv", beta="0.3")
    lead = para(ctx, f"""At beta = 0.3 this grid's omega is {below(num(r03['omega']), c['omega'])} and
        Cp {below(num(r03['cp']), c['cp'])} below the grid-converged values of
        [convergence.md](convergence.md) ("Edge retraction"). The table is
        {link(ctx, 'data/rc_beta_k025_h002.csv')}:""")
    out = []
    for r in rows:
        mode = mode_name(r["mode"])
        irregular = r["mode"] == "irregular"
        if irregular and abs(num(r["tip_mean"])) > 0.01:
            mode += f" (mean {fx(num(r['tip_mean']), 3)})"
        dmd = "-" if not num(r["dmd_freq_1"]) else fx(num(r["dmd_cp1_over_cp"]), 3 if not irregular else 2)
        if irregular and dmd != "-":
            dmd = f"({dmd})"
        h1 = "-" if num(r["harmonic1_share"]) is None else fx(num(r["harmonic1_share"]), 3)
        out.append([r["beta"], fx(num(r["omega"]), 3), fx(num(r["tip_p2p"]), 3), fx(num(r["cp"]), 4), mode,
                    r["settling"], dmd, h1, omega_beta(num(r["omega_beta"]))])
    t = table(["beta", "omega", "tip p2p", "Cp", "mode", "settling", "DMD Cp_1/Cp", "voltage at omega",
               "omega beta"], out)
    return join(lead, t)


def slash(vals):
    return " / ".join(vals)


def omega0_fmt(x):
    return fx(x, 1) if abs(x * 10 - round(x * 10)) < 1e-9 else f"{x:g}"


@block("rlc_omega0_k025")
def _(d, ctx):
    rows = d.rows("rlc_omega0_k025_h002.csv")
    rc03 = d.row("rc_beta_k025_h002.csv", beta="0.3")
    out = [["0.3", "0 (RC, the beta sweep above: t = 60)", fx(num(rc03["omega"]), 3), "-", fx(num(rc03["cp"]), 4),
            mode_name(rc03["mode"])]]
    for beta in ("0.3", "1", "3"):
        rc = [r for r in rows if r["beta"] == beta and num(r["omega0"]) == 0]
        for r in rc:
            om = fx(num(r["omega"]), 3) if num(r["omega"]) else "no period"
            out.append([beta, "0 (RC)", om, "-", fx(num(r["cp"]), 4), mode_name(r["mode"])])
        rl = [r for r in rows if r["beta"] == beta and num(r["omega0"]) > 0]
        modes = [mode_name(r["mode"]) for r in rl]
        mode = modes[0] if len(set(modes)) == 1 else slash(
            "SF" if m == "symmetric flutter" else m for m in modes)
        out.append([beta, slash(omega0_fmt(num(r["omega0"])) for r in rl),
                    slash(fx(num(r["omega"]), 3) for r in rl),
                    slash(fx(num(r["omega0_over_omega"]), 2) for r in rl), slash(fx(num(r["cp"]), 4) for r in rl),
                    mode])
    return table(["beta", "omega0", "omega", "omega0/omega", "Cp", "mode"], out)


@block("rlc_omega0_agrees")
def _(d, ctx):
    rows = d.rows("rlc_omega0_k025_h002.csv")
    rc03 = d.row("rc_beta_k025_h002.csv", beta="0.3")
    b03 = [r for r in rows if r["beta"] == "0.3"]
    zmin = min(1 / (2 * 0.3 * num(r["omega0"])) for r in b03)
    cps = [num(r["cp"]) for r in b03]
    mono = all(a > b for a, b in zip([num(rc03["cp"])] + cps, cps))
    last = b03[-1]
    b1 = [r for r in rows if r["beta"] == "1" and num(r["omega0"]) > 0]
    best1 = max(b1, key=lambda r: num(r["cp"]))
    rc1 = d.row("rlc_omega0_k025_h002.csv", beta="1", omega0="0")
    b3 = [r for r in rows if r["beta"] == "3" and num(r["omega0"]) > 0]
    rc3 = d.row("rlc_omega0_k025_h002.csv", beta="3", omega0="0")
    periodic3 = all(r["mode"] == "symmetric-flutter" for r in b3)
    fast = d.row("rlc_omega0_k025_h002.csv", beta="1", omega0="5")
    h2 = d.row("rlc_omega0_k025_h002.csv", beta="1", omega0="2")
    zeta1 = 1 / (2 * 1 * num(best1["omega0"]))
    return "\n".join([
        bullet(ctx, f"""**An overdamped circuit does not help.** At beta = 0.3 the circuit's damping
            ratio zeta = 1/(2 beta omega0) is {'above 1' if zmin > 1 else 'not above 1'} for every
            omega0 run, and the inductor lowers Cp {'monotonically ' if mono else ''}from the RC value
            ({fx(num(rc03['cp']), 4)} to {fx(num(last['cp']), 4)} at omega0 = {last['omega0']}). The
            paper places every RLC gain in the underdamped zone zeta < 1 (its figure 10c) and the RC
            optimum near omega beta = 0.22; here omega beta = {fx(num(rc03['omega_beta']), 2)} at
            beta = 0.3."""),
        bullet(ctx, f"""**An underdamped circuit helps at large loads.** At beta = 1 the best RLC
            point (omega0 = {omega0_fmt(num(best1['omega0']))}, zeta = {sig(zeta1, 1)}) gives Cp
            {fx(num(best1['cp']), 4)} against {fx(num(rc1['cp']), 4)} for RC; at beta = 3, where the RC
            flag has not settled by t = 80 (Cp {fx(num(rc3['cp']), 4)}), every inductor run
            {'flutters periodically' if periodic3 else 'runs'} with Cp
            {fx(min(num(r['cp']) for r in b3), 3)} to {fx(max(num(r['cp']) for r in b3), 3)}. As in the
            paper, a very fast circuit (omega0 = {fast['omega0']}) short-circuits the load (Cp
            {fx(num(fast['cp']), 4)}), and the flag's frequency rises to {fx(num(fast['omega']), 2)}."""),
        bullet(ctx, f"""**Higher harmonics.** At beta = 1 and omega0 = {h2['omega0']} the third
            harmonic of the flag's frequency ({fx(3 * num(h2['omega']), 2)}) is close to the circuit's
            frequency, the regime where the paper's figure 11 finds the third-harmonic DMD mode
            carrying much of the energy."""),
    ])


@block("rlc_continuation")
def _(d, ctx):
    rows = d.rows("rlc_continuation_w075_h002.csv")
    out = []
    for r in rows:
        yes = "yes" if r["settling"] == "settled" else "no"
        out.append([r["beta"], r["from"].replace("=", " = "), fx(num(r["omega"]), 3),
                    fx(num(r["omega0_over_omega"]), 2), fx(num(r["tip_p2p"]), 3), fx(num(r["cp"]), 4), yes])
        if r["from"] != "rest":
            f = d.row("fig12_cases_h002.csv", beta=r["beta"], omega0="0.75")
            out.append([r["beta"], "rest (figure 12 sweep)", fx(num(f["omega"]), 3),
                        fx(num(f["omega0_over_omega"]), 2), fx(num(f["amplitude_p2p"]), 3), fx(num(f["cp"]), 4),
                        "yes" if f["settling"] == "settled" else "no"])
    return table(["beta", "from", "omega", "omega0/omega", "tip p2p", "Cp", "settled"], out)


@block("rlc_continuation_rest")
def _(d, ctx):
    gaps = []
    for r in d.rows("rlc_continuation_w075_h002.csv"):
        if r["from"] != "rest":
            f = d.row("fig12_cases_h002.csv", beta=r["beta"], omega0="0.75")
            gaps.append(sig(100 * abs(num(r["omega"]) / num(f["omega"]) - 1), 1) + "%")
    return para(ctx, f"""The flag leaves the near-1:1 state within a few periods once the load is
        raised, and at beta = 1, 3 and 10 it lands on the state a start from rest finds (omega
        within {gaps[0]}, {gaps[1]} and {gaps[2]}). So the ratio near 2 is not an artefact of the
        initial state: at these loads no 1:1 state coexists with it.""")


FLAP = ("symmetric-flutter", "asymmetric-flutter")


@block("min_flutter_ratio")
def _(d, ctx):
    groups = (("figure 12", "0.25", "fig12_optima_h002.csv", None, ("1", "3", "10", "30")),
              ("figure 12", "0.4", "fig12_k04_optima_h002.csv", None, ("1", "3", "10", "30")),
              ("figure 5", "0.4", "fig5_optima_h002.csv", "0.4", ("10", "100")))
    out = []
    for sweep, k, name, kcol, betas in groups:
        first = True
        for beta in betas:
            r = d.row(name, beta=beta, **({"flag.stiffness": kcol} if kcol else {}))
            lo, opt = num(r["min_flutter_ratio"]), num(r["omega0_over_omega"])
            hi = fx(lo, 2) == fx(opt, 2)
            out.append([sweep if first else "", k if first else "", beta, bold(fx(lo, 2), hi),
                        bold(fx(opt, 2), hi),
                        omega0_fmt(num(r["best_omega0"])), pct(num(r["cp_share_3omega_at_best"]), 0, False)])
            first = False
    t = table(["sweep", "K*", "beta", "smallest ratio that flaps", "optimum's ratio", "optimum's omega0",
               "Cp at 3 omega there"], out)
    cases = [("fig5_cases_h002.csv", r) for r in d.rows("fig5_cases_h002.csv")] + \
            [("fig12_cases_h002.csv", r) for r in d.rows("fig12_cases_h002.csv")] + \
            [("fig12_k04_cases_h002.csv", r) for r in d.rows("fig12_k04_cases_h002.csv")]
    flapping = [num(r["omega0_over_omega"]) for _, r in cases
                if r["settling"] == "settled" and r["mode"] in FLAP and num(r["zeta"]) is not None
                and num(r["zeta"]) < 1 and num(r["omega0"]) > 0]
    b3 = d.row("fig12_optima_h002.csv", beta="3")
    bullets = "\n".join([
        bullet(ctx, f"""No settled flapping state with an underdamped circuit has omega0/omega below
            {fx(min(flapping), 2)}, in any of the three sweeps ({len(cases)} case rows, a few shared
            between them). Where (4.5)'s curve asks for 1.0 to 1.2 (zeta below 0.2), no state of
            the coupled flag exists."""),
        bullet(ctx, """Where the fundamental carries the power (K* = 0.4, beta >= 3), the optimum
            *is* the state with the smallest ratio. Cp rises as the flag's frequency nears the
            circuit's, as the fixed-motion formula (4.2) says, until the flapping state ends; the
            optimum sits at that edge."""),
        bullet(ctx, f"""Where the third harmonic can resonate (K* = 0.25, beta >= 3: 3 omega =
            {fx(3 * num(b3['omega_at_best']), 1)} against omega0 = {omega0_fmt(num(b3['best_omega0']))}),
            that resonance gives more than the edge does."""),
    ])
    return join(t, bullets)


@block("rlc_edge_k04")
def _(d, ctx):
    edge = {num(r["omega0"]): r for r in d.rows("rlc_edge_k04_b10_h002.csv")}
    for w in (0.75, 1.0, 1.5):
        r = d.row("fig12_k04_cases_h002.csv", beta="10", omega0=w)
        edge[w] = dict(r)
    ws = sorted(edge)
    rs = [edge[w] for w in ws]
    ratios = [num(r["omega0_over_omega"]) for r in rs]
    cps = [num(r["cp"]) for r in rs]
    lo, top = ratios.index(min(ratios)), cps.index(max(cps))
    t = table(["omega0"] + [omega0_fmt(w) for w in ws], [
        ["omega"] + [fx(num(r["omega"]), 3) for r in rs],
        ["omega0/omega"] + [bold(fx(x, 2), i == lo) for i, x in enumerate(ratios)],
        ["tip p2p"] + [fx(num(r["amplitude_p2p"]), 2) for r in rs],
        ["Cp"] + [bold(fx(x, 4), i == top) for i, x in enumerate(cps)]])
    all_sf = all(r["settling"] == "settled" and r["mode"] == "symmetric-flutter" for r in rs)
    floor = [omega0_fmt(w) for w, x in zip(ws, ratios) if fx(x, 2) == fx(min(ratios), 2)]
    best_coarse = num(d.row("fig12_k04_optima_h002.csv", beta="10")["cp_best_rlc"])
    below_w = d.row("fig12_k04_cases_h002.csv", beta="10", omega0="0.5")
    zeta = 1 / (2 * 10 * ws[lo])
    pi = math.sqrt(1 + zeta * zeta) + zeta
    where = floor[0] if len(floor) == 1 else f"{floor[0]} to {floor[-1]}"
    state = "All settled symmetric flutter." if all_sf else "Not all settled symmetric flutter."
    text = para(ctx, f"""{state} The ratio has a floor, {fx(min(ratios), 2)}, at omega0 = {where},
        and Cp peaks on it (omega0 = {omega0_fmt(ws[top])}: {fx(cps[top], 4)},
        {pct(cps[top] / best_coarse - 1, 1, False)} above the coarser sweep's best). Below the
        floor's omega0 the flag flaps less and slower and Cp collapses ({fx(cps[0], 4)} at
        {omega0_fmt(ws[0])}; {mode_name(below_w['mode'])} at 0.5). The ratio does not come down
        towards (4.5)'s {fx(pi, 2)} however finely omega0 is stepped.""")
    return join(t, text)


def cp_small(x):
    if x < 1e-4:
        m, e = f"{x:.0e}".split("e")
        return f"{m}e{int(e)}"
    return fx(x, 4)


@block("fig12_optima")
def _(d, ctx):
    rows = d.rows("fig12_optima_h002.csv")
    top = max(num(r["cp_rc"]) for r in rows)
    out = []
    for r in rows:
        rc = fx(num(r["cp_rc"]), 4)
        if r["rc_settled"] != "settled":
            rc += f" ({r['rc_settled']})"
        out.append([r["beta"], bold(rc, num(r["cp_rc"]) == top), omega0_fmt(num(r["best_omega0"])),
                    fx(num(r["cp_best_rlc"]), 4), fx(num(r["gain_over_rc"]), 2),
                    fx(num(r["omega0_over_omega"]), 2),
                    sig(num(r["zeta"]), 2), sig(num(r["pi_zeta_eq_4_5"]), 3),
                    pct(num(r["cp_share_3omega_at_best"]), 0, False)])
    return table(["beta", "Cp, RC", "best RLC: omega0", "Cp", "/ RC", "omega0/omega", "zeta", "(4.5)",
                  "Cp share at 3 omega"], out)


RC_MODE = {"symmetric-flutter": "SF", "small-deflection": "SD", "asymmetric-flutter": "AF",
           "large-deflection": "LD", "irregular": "irregular"}


@block("fig12_k04_optima")
def _(d, ctx):
    rows = d.rows("fig12_k04_optima_h002.csv")
    top = max(num(r["cp_best_rlc"]) for r in rows)
    out = []
    for r in rows:
        case = d.row("fig12_k04_cases_h002.csv", beta=r["beta"], omega0="0")
        mode = RC_MODE[case["mode"]]
        if r["rc_settled"] != "settled":
            mode += f", {r['rc_settled']}"
        zeta = num(r["zeta"])
        out.append([r["beta"], f"{cp_small(num(r['cp_rc']))} ({mode})", omega0_fmt(num(r["best_omega0"])),
                    bold(fx(num(r["cp_best_rlc"]), 4), num(r["cp_best_rlc"]) == top),
                    fx(num(r["omega0_over_omega"]), 2), sig(zeta, 2),
                    "-" if zeta > 1 else sig(num(r["pi_zeta_eq_4_5"]), 3),
                    pct(num(r["cp_share_3omega_at_best"]), 0, False)])
    return table(["beta", "Cp, RC (mode)", "best RLC: omega0", "Cp", "omega0/omega", "zeta", "(4.5)",
                  "Cp share at 3 omega"], out)


@block("sweep_grid_error_short")
def _(d, ctx):
    x, _, _ = sweeps_grid(d)
    s = x["sweeps"]
    return para(ctx, f"""On this setting the section 4 point's omega is {below(1 + s['omega'], 1)} and
        Cp {below(1 + s['cp'], 1)} below the grid-converged values ([convergence.md](convergence.md),
        "Where the chosen setting is used").""")


@block("fig5_sweep_cost")
def _(d, ctx):
    r = d.row("sweep_costs.csv", sweep="sweep_fig5_modes")
    if ctx["kind"] == "toml":
        return para(ctx, f"""Cost: {r['cases']} cases, about {r['wall_min']} min with -j {r['jobs']} (one
            thread each) on the 2-core development machine ({link(ctx, 'data/sweep_costs.csv')});
            resumable, and shardable over a cluster (docs/cluster.md).""")
    return para(ctx, f"""The {r['cases']} cases took about {r['wall_min']} min with {r['jobs']} workers
        on the development machine ({link(ctx, 'data/sweep_costs.csv')}).""")


# ---------------------------------------------------------------------------------------
# docs/validation.md


def tip(x):
    return fx(x, 2) if x >= 0.05 else fx(x, 3)


def win(d, run, t0):
    return d.row("open_circuit_windows_h002.csv", run=run, t0=t0)


@block("beta100_t400")
def _(d, ctx):
    spans = (40, 100, 160, 200, 280, 380)
    head = ["K*"] + [f"t = {t}-{t + 20}" if i == 0 else f"{t}-{t + 20}" for i, t in enumerate(spans)]
    rows = []
    for k, run in (("0.4", "k04_beta100_t400"), ("0.25", "k025_beta100_t400")):
        cells_ = []
        for t in spans:
            w = win(d, run, t)
            cells_.append(f"{fx(num(w['tip_mean']), 3)} ({tip(num(w['tip_p2p']))})")
        rows.append([f"{k}: tip mean (p2p)"] + cells_)
    return table(head, rows)


OPEN_CIRCUIT = (  # run, case, mode here, the paper's state at beta = 100
    ("k025_beta1e4", "K* 0.25, beta 1e4", "not settled: a small oscillation about a small deflection",
     "small deflection"),
    ("plain_k04525", "plain, K* 0.4525", None, ""),
    ("k025_beta100_t400", "K* 0.25, beta 100", None, ""),
    ("k04_beta1e4", "K* 0.4, beta 1e4", "at the initial kick (tip 0.01), held by the open circuit", "straight"),
    ("plain_k0724", "plain, K* 0.724", "straight", ""),
)


@block("open_circuit")
def _(d, ctx):
    out = []
    for run, case, mode, paper in OPEN_CIRCUIT:
        ws = [w for w in d.rows("open_circuit_windows_h002.csv") if w["run"] == run and num(w["t1"]) <= 80]
        parts, still = [], None
        for w in ws:
            m, p = num(w["tip_mean"]), num(w["tip_p2p"])
            if p < 1e-3:
                if still is None:
                    still = tip(m)
                continue
            parts.append(f"{tip(m)} ({tip(p)})")
        text = ", ".join(parts)
        if still is not None:
            text += f", then {still} (p2p < 1e-3)" if float(still) >= 1e-3 else ", then below 1e-3 (p2p < 1e-3)"
        if mode is None and run.startswith("plain"):
            r = d.row("open_circuit_h002.csv", label=run)
            mode = f"settled, omega {fx(num(r['omega']), 3)}"
        if mode is None:
            later = [w for w in d.rows("open_circuit_windows_h002.csv") if w["run"] == run]
            top = max(num(w["tip_p2p"]) for w in later)
            t_top = min(num(w["t0"]) for w in later if fx(num(w["tip_p2p"]), 2) == fx(top, 2))
            mode = f"growing to p2p {fx(top, 2)} by t ~ {t_top:g}"
        out.append([case, text, mode, paper])
    return table(["case", "tip mean (p2p), 20-unit windows over t = 0-80", "mode here",
                  "paper at beta = 100"], out)


@block("design_beta1_fitted")
def _(d, ctx):
    rows = [r for r in d.rows("fig12_cases_h002.csv") if r["beta"] == "1"]
    top = max(num(r["cp"]) for r in rows)
    cps = []
    for r in rows:
        c = fx(num(r["cp"]), 4)
        if r["settling"] != "settled":
            c += f" ({r['settling']})"
        cps.append(bold(c, num(r["cp"]) == top))
    t = table(["omega0"] + ["0 (RC)" if num(r["omega0"]) == 0 else omega0_fmt(num(r["omega0"])) for r in rows],
              [["Cp"] + cps, ["omega"] + [fx(num(r["omega"]), 3) for r in rows]])
    rc = [r for r in rows if num(r["omega0"]) == 0][0]
    best = max(rows, key=lambda r: num(r["cp"]))
    old = d.row("rc_beta_k025_h002.csv", beta="1")
    text = para(ctx, f"""Here the inductor helps: {ratio(num(best['cp']), num(rc['cp']))} times the RC Cp
        at omega0 = {omega0_fmt(num(best['omega0']))}, and the recommendation lies between the two
        best points. The RC run of the table above had {old['settling']} by t = 60 (its Cp
        {fx(num(old['cp']), 4)} against {fx(num(rc['cp']), 4)} {rc['settling']} here, in
        {link(ctx, 'data/rc_beta_k025_h002.csv')}), which is what turned the comparison.""")
    return join(t, text)


# ---------------------------------------------------------------------------------------
# docs/circuits.md


def span(s):
    a, b = [float(x) for x in s.strip("[]").split(",")]
    return f"[{a:g}, {b:g}]"


@block("electrode_coverage")
def _(d, ctx):
    rows = d.rows("electrode_coverage_h002.csv")
    full = num(rows[0]["cp"])
    out = []
    for i, r in enumerate(rows):
        sp = span(r["electrode.0.span"])
        if r["electrode.0.kind"] == "continuous":
            label = f"continuous on {sp}" + (" (the [circuit] field)" if sp == "[0, 1]" else "")
        else:
            label = f"one segment on {sp}"
        if num(r["electrode.0.beta"]) != 0.3:
            label += f", beta = {num(r['electrode.0.beta']):g}"
        out.append([label, r["fluid.cfl"], fx(num(r["omega"]), 4), fx(num(r["amplitude_p2p"]), 3),
                    fx(num(r["cp"]), 5), "1" if i == 0 else fx(num(r["cp"]) / full, 3)])
    return table(["electrodes", "fluid.cfl", "omega", "tip p2p", "Cp", "Cp / full"], out)


@block("electrode_rectifier")
def _(d, ctx):
    rc = d.row("electrode_coverage_h002.csv", **{"electrode.0.kind": "segment", "electrode.0.beta": "0.3"})
    out = [["RC, beta = 0.3", fx(num(rc["omega"]), 4), fx(num(rc["amplitude_p2p"]), 3), fx(num(rc["p_last"]), 4),
            fx(num(rc["cp"]), 4), "-", "-", fx(num(rc["v_max"]), 3)]]
    for r in d.rows("electrode_rectifier_h002.csv"):
        out.append([r["electrode.0.load_beta"], fx(num(r["omega"]), 4), fx(num(r["amplitude_p2p"]), 3),
                    fx(num(r["p_last"]), 4), fx(num(r["cp"]), 4), fx(num(r["vdc_mean"]), 3),
                    pct(num(r["vdc_ripple"]), 0, False), fx(num(r["v_max"]), 3)])
    return table(["load_beta", "omega", "tip p2p", "P (last 2 periods)", "Cp", "V_dc", "ripple",
                  "max \\|V\\|"], out)


# ---------------------------------------------------------------------------------------
# README.md, docs/performance.md and the fitted example's header


@block("readme_flag_accuracy")
def _(d, ctx):
    x = example_errors(d)
    q = quiet_cost(d)
    p, f = x["paper"], x["fitted"]
    return para(ctx, f"""Against the grid-converged values ({link(ctx, 'convergence.md')}, "Edge retraction"),
        the paper's grid gives omega {pct(p['omega'], 1)}, p2p {pct(p['p2p'], 1)} and Cp
        {pct(p['cp'], 1)}; the fitted grid omega {pct(f['omega'], 1)}, p2p {pct(f['p2p'], 1)} and Cp
        {pct(f['cp'], 1)}, for {fx(q['ratio'], 2)} times the paper grid's CPU time.""")


@block("flag_examples_accuracy")
def _(d, ctx):
    x = example_errors(d)
    q = quiet_cost(d)
    f, u, p = x["fitted"], x["unretracted"], x["paper"]
    return para(ctx, f"""In short: against the grid-converged values that the fitted family with and
        without edge retraction extrapolate to in common (10-period windows, four levels each;
        convergence.md "Edge retraction"), the fitted example (h = 0.0078, 356 cells across y,
        `coupling.edge_retraction = 0.75`) measures {pct(f['omega'])}, {pct(f['p2p'])} and
        {pct(f['cp'])} in omega, p2p and Cp, at {fx(q['ratio'], 2)} times the paper grid's CPU;
        without the retraction {pct(u['omega'])}, {pct(u['p2p'])} and {pct(u['cp'])}. The paper's
        grid measures {pct(p['omega'])}, {pct(p['p2p'])} and {pct(p['cp'])}.""")


@block("fitted_example_accuracy")
def _(d, ctx):
    x = example_errors(d)
    c = x["limit"]
    r = d.row("long_windows_retracted.csv", h="0.0078")
    f, u, p = x["fitted"], x["unretracted"], x["paper"]
    rows = d.rows("window_sampling_fitted_h002.csv")
    cps = [num(w["cp"]) for w in rows if num(w["t_to"]) - num(w["t_from"]) == 20]
    move = (max(cps) - min(cps)) / 2 / (sum(cps) / len(cps))
    return para(ctx, f"""Accuracy (measured over t = 20..100, 10 periods, CFL 0.8; docs/convergence.md
        "Edge retraction"): omega {r['omega']}, Cp {r['cp']}, p2p {r['tip_p2p']}. Against the
        grid-converged values that two families of grids (with and without the retraction)
        extrapolate to in common (omega {fx(c['omega'], 4)}, Cp {fx(c['cp'], 4)}, p2p
        {fx(c['p2p'], 4)}): {pct(f['omega'])}, {pct(f['cp'])}, {pct(f['p2p'])}. Without the
        retraction the same grid gives {pct(u['omega'])}, {pct(u['cp'])}, {pct(u['p2p'])}; the
        paper's grid (the default example) {pct(p['omega'])}, {pct(p['cp'])}, {pct(p['p2p'])}. These
        need --set run.t_end=100; the default t_end = 40 analyses about 3 periods, whose sampling
        error in Cp is near {fx(100 * move, 1)}%.""")


@block("fitted_example_cost")
def _(d, ctx):
    q = quiet_cost(d)
    ret = d.row("long_windows_retracted.csv", h="0.0078")
    nx, ny = (int(v) for v in ret["cells"].split("x"))
    return para(ctx, f"""Cost: {fx(q['ratio'], 2)} times the paper-grid default's CPU time
        ({fx(q['even_cpu'], 0)} s against {fx(q['paper_cpu'], 0)} s to t = 30, one after the other,
        one thread, nothing else running: {link(ctx, 'data/sidebyside_quiet_y356.csv')}),
        {fx(nx * ny / 1000, 0)}k cells against {fx(500 * 400 / 1000, 0)}k, {fx(q['steps_ratio'], 2)}
        times its steps. The even cell count across y ({ny}) makes the grid its own mirror image,
        which halves the pressure solve's transforms: with {ny - 1} cells the same setting cost
        {fx(q['odd_ratio'], 2)} times the default ({link(ctx, 'data/sidebyside_quiet.txt')}).""")


# ---------------------------------------------------------------------------------------
# Markers, check and rewrite

MD_BEGIN = re.compile(r"^([ \t]*)<!-- generated: ([A-Za-z0-9_.-]+) -->[ \t]*$")
MD_END = re.compile(r"^([ \t]*)<!-- end generated: ([A-Za-z0-9_.-]+) -->[ \t]*$")
TOML_BEGIN = re.compile(r"^#([ \t]*)<generated: ([A-Za-z0-9_.-]+)>[ \t]*$")
TOML_END = re.compile(r"^#([ \t]*)</generated: ([A-Za-z0-9_.-]+)>[ \t]*$")


def doc_files(root):
    root = Path(root)
    files = [root / "README.md"] if (root / "README.md").is_file() else []
    files += sorted((root / "docs").glob("*.md")) + sorted((root / "examples").glob("*.toml"))
    return files


def looks_like_marker(line, kind):
    s = line.strip()
    if kind == "md":
        return s.startswith("<!-- generated") or s.startswith("<!-- end generated")
    if s.startswith("#"):
        s = s[1:].lstrip()
        return s.startswith("<generated") or s.startswith("</generated")
    return False


def parse(path, rel, text):
    """The file's blocks: [(name, begin line index, end line index, prefix)], and errors."""
    kind = "toml" if path.suffix == ".toml" else "md"
    begin_re, end_re = (TOML_BEGIN, TOML_END) if kind == "toml" else (MD_BEGIN, MD_END)
    blocks, errors, open_ = [], [], None
    for i, line in enumerate(text.split("\n")):
        b, e = begin_re.match(line), end_re.match(line)
        where = f"{rel}:{i + 1}"
        if b:
            if open_:
                errors.append(f"{where}: block '{b.group(2)}' begins inside block '{open_[0]}' "
                              f"(opened at line {open_[1] + 1})")
                continue
            if b.group(2) not in BLOCKS:
                errors.append(f"{where}: unknown block '{b.group(2)}'")
            open_ = (b.group(2), i, b.group(1))
        elif e:
            if not open_:
                errors.append(f"{where}: end of block '{e.group(2)}' without its beginning")
            elif e.group(2) != open_[0]:
                errors.append(f"{where}: end of block '{e.group(2)}' inside block '{open_[0]}' "
                              f"(opened at line {open_[1] + 1})")
                open_ = None
            else:
                blocks.append((open_[0], open_[1], i, open_[2]))
                open_ = None
        elif looks_like_marker(line, kind):
            errors.append(f"{where}: malformed marker: {line.strip()}")
    if open_:
        errors.append(f"{rel}:{open_[1] + 1}: block '{open_[0]}' is not closed")
    return kind, blocks, errors


def render(name, data, kind, rel, indent):
    if kind == "toml":
        prefix = "#" + indent
        width = WIDTH - len(prefix)
    else:
        prefix = indent
        width = WIDTH - len(indent)
    text = BLOCKS[name](data, {"kind": kind, "file": rel, "width": width})
    out = []
    for line in text.split("\n"):
        if kind == "toml":
            out.append(prefix + line if line else "#")
        else:
            out.append(prefix + line if line else "")
    return out


def process(root, write):
    """Renders every block of every doc under root. Returns (differences, errors, uses):
    differences as (rel, name, line, diff text)."""
    root = Path(root)
    data = Data(root)
    diffs, errors, uses = [], [], {}
    for path in doc_files(root):
        rel = path.relative_to(root).as_posix()
        text = path.read_text(encoding="utf-8")
        kind, blocks, errs = parse(path, rel, text)
        if errs:
            errors += errs
            continue
        lines = text.split("\n")
        new = list(lines)
        for name, b, e, indent in reversed(blocks):
            uses.setdefault(name, []).append(f"{rel}:{b + 1}")
            try:
                want = render(name, data, kind, rel, indent)
            except DocError as ex:
                errors.append(f"{rel}:{b + 1}: block '{name}': {ex}")
                continue
            have = lines[b + 1:e]
            if have != want:
                diff = "\n".join(list(difflib.unified_diff(have, want, "doc", "data", lineterm="", n=0))[2:])
                diffs.append((rel, name, b + 1, diff))
                new[b + 1:e] = want
        if write and new != lines and not errors:
            path.write_text("\n".join(new), encoding="utf-8")
    diffs.sort(key=lambda x: (x[0], x[2]))
    return diffs, errors, uses


def short(diff, limit=24):
    lines = diff.split("\n")
    if len(lines) > limit:
        lines = lines[:limit] + [f"... ({len(lines) - limit} more diff lines)"]
    return "\n".join("    " + l for l in lines)


def main_check(root, out=sys.stdout, err_out=sys.stderr):
    diffs, errors, _ = process(root, write=False)
    if errors:
        for e in errors:
            print(f"docs_numbers.py: {e}", file=err_out)
        return 2
    for rel, name, line, diff in diffs:
        print(f"{rel}:{line}: block '{name}' differs from what the data gives:", file=out)
        print(short(diff), file=out)
    if diffs:
        print(f"{len(diffs)} block(s) differ; rewrite them with: python3 scripts/docs_numbers.py", file=out)
        return 1
    return 0


def main_write(root, out=sys.stdout, err_out=sys.stderr):
    diffs, errors, _ = process(root, write=False)
    if errors:
        for e in errors:
            print(f"docs_numbers.py: {e}", file=err_out)
        return 2
    process(root, write=True)
    for rel, name, line, _ in diffs:
        print(f"rewrote {rel}:{line} ({name})", file=out)
    return 0


def main_list(root):
    diffs, errors, uses = process(root, write=False)
    for name in sorted(BLOCKS):
        print(f"{name}: {', '.join(uses.get(name, ['(not used)']))}")
    for e in errors:
        print(f"docs_numbers.py: {e}", file=sys.stderr)
    return 2 if errors else 0


# ---------------------------------------------------------------------------------------
# Self-test


def expect(ok, what="self-test expectation failed"):
    if not ok:
        raise AssertionError(what)


def self_test():
    """A copy of docs/data and small docs in a temporary tree: a block written in place, a
    wrong number found by --check and fixed by the rewrite, a changed data file found,
    unknown names and unbalanced markers refused (exit 2, naming file:line)."""
    quiet = io.StringIO()

    def check(root):
        buf = io.StringIO()
        rc = main_check(root, out=buf, err_out=buf)
        return rc, buf.getvalue()

    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        shutil.copytree(ROOT / "docs" / "data", root / "docs" / "data")
        (root / "examples").mkdir()
        doc = root / "docs" / "t.md"
        toml = root / "examples" / "t.toml"
        doc.write_text("# T\n\nText.\n\n<!-- generated: window_sampling -->\n"
                       "<!-- end generated: window_sampling -->\n\nMore.\n", encoding="utf-8")
        toml.write_text("# Grid:\n#   <generated: sweep_grid_error>\n#   </generated: sweep_grid_error>\n"
                        "[sweep]\n", encoding="utf-8")
        rc, msg = check(root)
        expect(rc == 1 and "docs/t.md:5: block 'window_sampling'" in msg, msg)
        expect("examples/t.toml:2: block 'sweep_grid_error'" in msg, msg)
        expect(main_write(root, out=quiet, err_out=quiet) == 0)
        good_doc, good_toml = doc.read_text(encoding="utf-8"), toml.read_text(encoding="utf-8")
        expect("| 20-40 | 4 | 0.72842 | 0.063607 | 1.6590 |" in good_doc, good_doc)
        expect(good_doc.endswith("<!-- end generated: window_sampling -->\n\nMore.\n"), good_doc)
        expect(good_toml.startswith("# Grid:\n#   <generated: sweep_grid_error>\n"
                                    "#   At the section 4 point"), good_toml)
        expect(all(len(l) <= WIDTH for l in good_toml.split("\n")), good_toml)
        expect(check(root)[0] == 0, check(root)[1])
        # a wrong number in a doc
        doc.write_text(good_doc.replace("0.72842", "0.72843", 1), encoding="utf-8")
        rc, msg = check(root)
        expect(rc == 1 and "block 'window_sampling'" in msg and "-| 20-40 | 4 | 0.72843" in msg, msg)
        toml.write_text(re.sub(r"omega (\d)", r"omega 9", good_toml, count=1), encoding="utf-8")
        rc, msg = check(root)
        expect(rc == 1 and "block 'sweep_grid_error'" in msg, msg)
        expect(main_write(root, out=quiet, err_out=quiet) == 0)
        expect(doc.read_text(encoding="utf-8") == good_doc and toml.read_text(encoding="utf-8") == good_toml)
        expect(check(root)[0] == 0)
        # a changed data file
        csv_path = root / "docs" / "data" / "window_sampling_fitted_h002.csv"
        csv_path.write_text(csv_path.read_text(encoding="utf-8").replace("0.72842", "0.72000"), encoding="utf-8")
        rc, msg = check(root)
        expect(rc == 1 and "+| 20-40 | 4 | 0.72000" in msg, msg)
        shutil.copy(ROOT / "docs" / "data" / "window_sampling_fitted_h002.csv", csv_path)
        # marker errors: exit 2 naming file:line
        for bad, where in (
                (good_doc.replace("generated: window_sampling -->", "generated: no_such_block -->", 1),
                 "docs/t.md:5: unknown block 'no_such_block'"),
                (good_doc.replace("<!-- end generated: window_sampling -->\n", ""),
                 "docs/t.md:5: block 'window_sampling' is not closed"),
                (good_doc + "<!-- end generated: window_sampling -->\n",
                 "end of block 'window_sampling' without its beginning"),
                (good_doc.replace("<!-- end generated: window_sampling -->",
                                  "<!-- generated: sweep_grid_error -->", 1),
                 "begins inside block 'window_sampling'"),
                (good_doc.replace("<!-- end generated: window_sampling -->", "<!-- end generated: x", 1),
                 "malformed marker")):
            doc.write_text(bad, encoding="utf-8")
            rc, msg = check(root)
            expect(rc == 2 and where in msg, (where, msg))
            expect(main_write(root, out=quiet, err_out=quiet) == 2)
            expect(doc.read_text(encoding="utf-8") == bad, "a refused rewrite changed the file")
    print("docs_numbers.py self-test: ok")
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--check", action="store_true", help="exit 1 when a block differs from the data")
    g.add_argument("--list", action="store_true", help="list the blocks and where they are used")
    g.add_argument("--self-test", action="store_true", help="test the checker on a temporary tree")
    args = ap.parse_args(argv)
    try:
        if args.self_test:
            return self_test()
        if args.list:
            return main_list(ROOT)
        if args.check:
            return main_check(ROOT)
        return main_write(ROOT)
    except DocError as ex:
        print(f"docs_numbers.py: {ex}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
