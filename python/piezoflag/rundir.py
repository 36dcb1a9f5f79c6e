"""A `piezoflag run` directory: time series, summary, analysis, fields, flag shapes."""
import csv
import io
import json
import os
import re
from collections import namedtuple

# A run still going holds an HDF5 lock on fields.h5: read it without taking one (the
# writer flushes after each snapshot). Set before h5py opens anything.
os.environ.setdefault("HDF5_USE_FILE_LOCKING", "FALSE")

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

try:
    import tomllib
except ImportError:  # Python < 3.11: Run.config is unavailable
    tomllib = None

FlagShape = namedtuple("FlagShape", "k t s x y v curvature tension flag",
                       defaults=(None, 0))
FlagShape.__doc__ = ("Flag number `flag` at snapshot k: time t, arc length s, the node values "
                     "x, y, v, curvature (N + 1 each) and the tension per segment (N).")


# Cells read as NaN (empty, and the spellings of NaN that C and C++ print); every other
# cell of a number column must parse as a number.
NA_CELLS = ("", "nan", "NaN", "NAN", "-nan", "-NaN", "+nan")
_NUMBER_NAME = re.compile(r"^\s*[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?\s*$")


class TableError(ValueError):
    """A CSV file the reader refuses: `path`, `line` (1-based line of the file, or None),
    `column` (the column's name, or None) and `column_number` (1-based, or None). The
    message reads "PATH:LINE: ..." and names the column."""

    def __init__(self, path, line, what, column=None, column_number=None):
        self.path, self.line = os.fspath(path), line
        self.column, self.column_number = column, column_number
        super().__init__(f"{self.path}:{line}: {what}" if line else f"{self.path}: {what}")


def _cell(text):
    return repr(text if len(text) <= 40 else text[:37] + "...")


def _is_number(text):
    if text in NA_CELLS:
        return True
    try:
        float(text)
    except ValueError:
        return False
    return "_" not in text  # float() takes 1_000; C++'s reader does not


def _check_header(path, line, names):
    if not names:
        raise TableError(path, line, "no header: the first line is blank, not the names "
                                     "of the columns")
    seen = {}
    for j, name in enumerate(names, 1):
        if not name.strip():
            raise TableError(path, line, f"column {j} of the header has no name", "", j)
        if _NUMBER_NAME.match(name):
            raise TableError(path, line, f"no header: the first line is not the names of "
                                         f"the columns (column {j} is the number "
                                         f"{_cell(name)})", name, j)
        if name in seen:
            raise TableError(path, line, f"column {j} ({name}) is named twice in the header: "
                                         f"column {seen[name]} has the name too", name, j)
        seen[name] = j


def _read_csv(path, comment=None, text=None, free=(), drop_torn=True, layout=None):
    """`path` as a DataFrame, checked: a header of distinct names on the first line (after
    any comment lines), as many cells in every row as in the header, a number (or an empty
    cell, NaN) in every cell of a number column. Raises TableError naming the file, the
    line and the column.

    text: the columns kept as text (str, "" for empty), every other is a number column
    except those in `free` (pandas' own reading); text=None: the columns without a single
    number in them are text columns (a table like work_precision.csv's `method`).
    drop_torn: a last line without its line end (the row a run was writing when it was
    stopped) is left out and described in the frame's attrs["torn_row"].
    layout(names) -> (text, free), called with the header (raises on a wrong one)."""
    path = os.fspath(path)
    with open(path, newline="", encoding="utf-8", errors="replace") as fh:
        raw = fh.read()
    if not raw.strip():
        raise TableError(path, 1, "empty file, no header")
    torn = None
    if drop_torn and not raw.endswith("\n") and "\n" in raw:
        cut = raw.rindex("\n") + 1
        torn = (f"{path}: dropped the torn last row ({path}:{raw.count(chr(10)) + 1}: no "
                f"line end; the run was stopped while writing it)")
        raw = raw[:cut]
    if comment:  # blanked, not removed, so that line numbers stay those of the file
        raw = re.sub(f"(?m)^{re.escape(comment)}[^\r\n]*", "", raw)

    names, lines = _rows(path, raw, comment)
    if layout is not None:
        text, free = layout(names)

    try:
        frame = pd.read_csv(io.StringIO(raw), float_precision="round_trip",
                            keep_default_na=False, na_values=list(NA_CELLS),
                            converters={c: str for c in (text or ()) if c in names})
    except (pd.errors.ParserError, pd.errors.EmptyDataError) as e:
        raise TableError(path, None, str(e).strip()) from None
    if len(frame) != len(lines) or list(frame.columns) != names:
        raise TableError(path, None, f"read {len(frame)} rows, expected {len(lines)}")

    bad = [c for c in names if c not in free and (text is None or c not in text)
           and (not pd.api.types.is_numeric_dtype(frame[c])
                or pd.api.types.is_bool_dtype(frame[c]))]
    if bad:
        cells = _column_cells(raw, names, bad, comment)
        for c in bad:
            j = names.index(c)
            values = cells[c]
            numbers = [_is_number(v) for v in values]
            if text is None and not any(numbers[k] and values[k] not in NA_CELLS
                                        for k in range(len(values))):
                continue  # a text column
            for k, ok in enumerate(numbers):
                if not ok:
                    raise TableError(path, int(lines[k]), f"column {j + 1} ({c}): "
                                                     f"{_cell(values[k])} is not a number",
                                     c, j + 1)
            frame[c] = np.array([np.nan if v in NA_CELLS else float(v) for v in values])
    if torn:
        frame.attrs["torn_row"] = torn
    return frame


def _row_length(path, line, n, names, header_line):
    """Raises TableError for a row of n cells when the header has len(names)."""
    if n < len(names):
        raise TableError(path, line, f"{n} cells, the header (line {header_line}) has "
                                     f"{len(names)}: no cell for column {n + 1} "
                                     f"({names[n]})", names[n], n + 1)
    if n > len(names):
        raise TableError(path, line, f"{n} cells, the header (line {header_line}) has "
                                     f"{len(names)}: column {len(names) + 1} has no name",
                         None, len(names) + 1)


def _rows(path, raw, comment):
    """The header's names and the line numbers of the data rows of `raw` (blank lines are
    no rows; with `comment`, the comment lines are blank here and may precede the header).
    Checks the header and the number of cells in every row."""
    if '"' not in raw:  # no quoted cells (timeseries.csv): a row is a line, cells by commas
        physical = raw.split("\n")
        if physical[-1] == "":
            physical.pop()
        blank = np.array([ln == "" or ln == "\r" for ln in physical], dtype=bool)
        if comment and blank.all():
            raise TableError(path, None, "no header (only comment lines)")
        h = int(np.argmin(blank)) if comment else 0
        names = physical[h].rstrip("\r").split(",") if not blank[h] else []
        _check_header(path, h + 1, names)
        commas = np.array([ln.count(",") for ln in physical], dtype=np.int64)
        data = ~blank
        data[:h + 1] = False
        wrong = np.nonzero(data & (commas != len(names) - 1))[0]
        if len(wrong):
            k = int(wrong[0])
            _row_length(path, k + 1, int(commas[k]) + 1, names, h + 1)
        return names, np.nonzero(data)[0] + 1

    names, header_line, lines, prev = None, None, [], 0
    reader = csv.reader(io.StringIO(raw))
    try:
        for row in reader:
            line, prev = prev + 1, reader.line_num
            if names is None:
                if not row and comment:
                    continue  # a comment line (or a blank one) before the header
                _check_header(path, line, row)
                names, header_line = row, line
            elif row:  # not a blank line
                _row_length(path, line, len(row), names, header_line)
                lines.append(line)
    except csv.Error as e:
        raise TableError(path, reader.line_num, str(e)) from None
    if names is None:
        raise TableError(path, None, "no header (only comment lines)")
    return names, np.array(lines, dtype=np.int64)


def _column_cells(raw, names, columns, comment):
    """The cells (str) of `columns` in the data rows, as _read_csv counted them."""
    idx = {c: names.index(c) for c in columns}
    out = {c: [] for c in columns}
    header = False
    for row in csv.reader(io.StringIO(raw)):
        if not header:
            header = bool(row) or not comment
            continue
        if row:
            for c, j in idx.items():
                out[c].append(row[j])
    return out


def read_table(path, comment=None, text=None):
    """A CSV with a header row as a DataFrame (one column per name; empty cells NaN).

    Checked (a TableError, a ValueError, names the file, the line and the column): the
    first line is a header of distinct column names; every row has as many cells as the
    header; every cell of a number column is a number or empty. text: the names of the
    text columns (every other column is a number column); text=None: a column none of
    whose cells is a number is text. A last line without its newline (the row a run was
    writing when it stopped) is left out and described in `frame.attrs["torn_row"]`;
    with `comment="#"`, lines starting with # are too (reference tables)."""
    return _read_csv(path, comment, text)


class Fields:
    """fields.h5, opened read-only; datasets are h5py datasets (sliced on demand).

    `flag` and `fluid` map names to datasets: flag "time", "s", "s_mid", "x", "y", "v",
    "curvature", "tension" (x[k] has N + 1 values); fluid "xc", "yc", "time", "u", "v", "p",
    "vorticity", "velocity" (u[k] is (ny, nx)). Either is {} when the run has no such part.
    `flags` lists every flag the same way (flags[0] is `flag`; each also has "segments" and
    "xyz" where the file has /flags/m), `bodies` each fixed body's outline, an (M, 2) array.
    Use as a context manager, or call close()."""

    FLAG = ("time", "s", "s_mid", "x", "y", "v", "curvature", "tension")
    FLAG_GROUP = ("s", "s_mid", "x", "y", "v", "curvature", "tension", "segments", "xyz")

    def __init__(self, path):
        import h5py
        self.path = path
        self.file = h5py.File(path, "r")
        self.status = self.file.attrs.get("status")
        if isinstance(self.status, bytes):
            self.status = self.status.decode()
        self.flag = {k: self.file[k] for k in self.FLAG if k in self.file}
        g = self.file.get("fluid")
        self.fluid = {k: g[k] for k in g.keys()} if g is not None else {}
        self.flags = []
        groups = self.file.get("flags")
        if groups is not None:
            for m in sorted(groups.keys(), key=int):
                d = {k: groups[m][k] for k in self.FLAG_GROUP if k in groups[m]}
                d["time"] = self.file["time"]
                self.flags.append(d)
        elif self.flag:  # a file from before /flags: the root datasets are the one flag
            self.flags.append(self.flag)
        b = self.file.get("bodies")
        self.bodies = ([b[k]["xyz"][:, :2] for k in sorted(b.keys(), key=int)]
                       if b is not None else [])

    def __getitem__(self, name):
        return self.file[name]

    def __contains__(self, name):
        return name in self.file

    def close(self):
        self.file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class Run:
    """One run directory. Every file is read when first asked for and kept.

    timeseries  timeseries.csv (DataFrame)        summary   summary.json (dict)
    analysis    analysis.json (dict or None)       local     analysis_local.csv (or None)
    dmd         analysis_dmd.csv (or None)         config    config.toml (dict)
    lines       {name: DataFrame} of line_<name>.csv
    fields()    fields.h5 (a Fields; close it)     shape(k, flag), shape_at(t, flag),
    n_flags, bodies, snapshot_times
    settle      summary.json's settle verdict (dict or None); settled: its verdict is "settled"
    Every column of the CSV files is a number column: a bad cell, header or row raises
    TableError (see read_table); a torn last row of timeseries.csv is left out.
    """

    def __init__(self, path):
        self.dir = os.fspath(path)
        if not os.path.isdir(self.dir):
            raise FileNotFoundError(f"run directory {self.dir} not found")
        self._cache = {}
        self.returncode = None  # set by piezoflag.run()

    def __repr__(self):
        return f"piezoflag.Run({self.dir!r})"

    def path(self, name):
        return os.path.join(self.dir, name)

    def has(self, name):
        return os.path.isfile(self.path(name))

    def _cached(self, key, load):
        if key not in self._cache:
            self._cache[key] = load()
        return self._cache[key]

    def _need(self, name):
        p = self.path(name)
        if not os.path.isfile(p):
            raise FileNotFoundError(f"{p} not found")
        return p

    def _json(self, name, required):
        if not required and not self.has(name):
            return None
        with open(self._need(name), encoding="utf-8") as fh:
            return json.load(fh)

    @property
    def timeseries(self):
        return self._cached("ts", lambda: read_table(self._need("timeseries.csv"), text=()))

    @property
    def summary(self):
        return self._cached("summary", lambda: self._json("summary.json", True))

    @property
    def status(self):
        return self.summary.get("status")

    @property
    def settle(self):
        """summary.json's settle verdict (dict: verdict, state, reason, window, earlier,
        later, periods, tolerance, stopped_early), or None for a run without one."""
        return self.summary.get("settle")

    @property
    def settled(self):
        """True when the settle test found the run's statistics settled."""
        s = self.settle
        return bool(s) and s.get("verdict") == "settled"

    @property
    def analysis(self):
        return self._cached("analysis", lambda: self._json("analysis.json", False))

    def _opt_table(self, name):
        return read_table(self.path(name), text=()) if self.has(name) else None

    @property
    def local(self):
        return self._cached("local", lambda: self._opt_table("analysis_local.csv"))

    @property
    def dmd(self):
        return self._cached("dmd", lambda: self._opt_table("analysis_dmd.csv"))

    @property
    def config(self):
        def load():
            if tomllib is None:
                raise RuntimeError("reading config.toml needs Python >= 3.11 (tomllib)")
            with open(self._need("config.toml"), "rb") as fh:
                return tomllib.load(fh)
        return self._cached("config", load)

    @property
    def lines(self):
        def load():
            out = {}
            for n in sorted(os.listdir(self.dir)):
                if n.startswith("line_") and n.endswith(".csv"):
                    out[n[5:-4]] = read_table(self.path(n), text=())
            return out
        return self._cached("lines", load)

    def fields(self):
        """fields.h5 as a Fields (use `with run.fields() as f:`)."""
        return Fields(self._need("fields.h5"))

    def _flag_arrays(self):
        """The open Fields and the snapshot times, from fields.h5 (kept open: the flag
        datasets are sliced one snapshot at a time)."""
        if "flag" not in self._cache:
            f = self.fields()
            if "time" not in f.flag:
                f.close()
                raise KeyError(f"{self.path('fields.h5')} holds no flag snapshots")
            self._cache["flag"] = (f, f.flag["time"][()])
        return self._cache["flag"]

    @property
    def snapshot_times(self):
        """Times of the flag snapshots in fields.h5."""
        return self._flag_arrays()[1]

    @property
    def n_flags(self):
        """How many flags fields.h5 holds."""
        return len(self._flag_arrays()[0].flags)

    @property
    def bodies(self):
        """Each fixed body's outline as an (M, 2) array of x, y."""
        return self._flag_arrays()[0].bodies

    def shape(self, k, flag=0):
        """Flag `flag` at snapshot k (negative counts from the end): a FlagShape."""
        f, t = self._flag_arrays()
        if not 0 <= flag < len(f.flags):
            raise IndexError(f"flag {flag} of {len(f.flags)}")
        n = len(t)
        if not -n <= k < n:
            raise IndexError(f"snapshot {k} of {n}")
        k %= n
        d = f.flags[flag]
        return FlagShape(k, float(t[k]), d["s"][()], d["x"][k], d["y"][k], d["v"][k],
                         d["curvature"][k], d["tension"][k], flag)

    def shape_at(self, time, flag=0):
        """Flag `flag` at the stored snapshot nearest to `time`."""
        return self.shape(int(np.argmin(np.abs(self.snapshot_times - time))), flag)

    def close(self):
        """Close fields.h5 if shape() opened it."""
        flag = self._cache.pop("flag", None)
        if flag:
            flag[0].close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass


def read_run(path):
    """The run directory `path` (made by `piezoflag run`) as a Run."""
    return Run(path)
