"""A `piezoflag sweep` directory: sweep.csv, cases.csv and one case_NNNN/ run per case."""
import os

from .rundir import Run, TableError, _read_csv

# Text columns of sweep.csv: an empty cell stays "" (every other empty cell is NaN).
TEXT_COLUMNS = ("status", "mode", "settling", "settle_state", "seeded_from", "rest_mode",
                "hysteresis")


def _sweep_layout(path):
    """sweep.csv's header: case, the varied keys, status, the results. The text columns
    are TEXT_COLUMNS, the varied keys are read as they come; case and the results are
    numbers."""
    def layout(names):
        for col in ("case", "status"):
            if col not in names:
                raise TableError(path, 1, f"column '{col}' is missing "
                                          f"(header: {','.join(names)})", col)
        if names[0] != "case":
            raise TableError(path, 1, f"the first column must be 'case', got '{names[0]}'",
                             names[0], 1)
        return tuple(c for c in TEXT_COLUMNS if c in names), names[1:names.index("status")]
    return layout


def _cases_layout(path):
    """cases.csv's header: case (a number), then the varied keys (read as they come)."""
    def layout(names):
        if names[0] != "case":
            raise TableError(path, 1, f"the first column must be 'case', got '{names[0]}'",
                             names[0], 1)
        return (), names[1:]
    return layout


class Sweep:
    """One sweep directory.

    table   sweep.csv as a DataFrame: case, the varied keys (named like the keys),
            status, then the results (omega, amplitude, ..., cp, mode, dmdK_..., wall_time,
            settling, settle_state, settle_window_begin, settle_window_end, t_reached,
            seeded_from, seeded_at)
    varied  the varied keys (the columns between `case` and `status`)
    cases   cases.csv (DataFrame, or None when not there)
    A bad cell (not a number in case or a result column), a missing or wrong header, a
    column named twice or a row of too few or too many cells raises TableError (a
    ValueError) naming the file, the line and the column.
    case_dir(i), run(i)   case i's directory and its Run; runs() yields (row, Run)
    """

    def __init__(self, path):
        self.dir = os.fspath(path)
        csv_path = os.path.join(self.dir, "sweep.csv")
        if not os.path.isfile(csv_path):
            raise FileNotFoundError(f"{csv_path} not found (make it with `piezoflag sweep "
                                    f"SWEEP.toml --out {self.dir}`)")
        # Written whole (atomically) by `piezoflag sweep`: no torn rows, every row is read
        # and checked. The varied keys' cells are read as pandas reads them (numbers, text).
        self.table = _read_csv(csv_path, drop_torn=False, layout=_sweep_layout(csv_path))
        if len(self.table) == 0:
            raise TableError(csv_path, None, "no cases (a header and no rows)")
        self.csv_path = csv_path
        names = list(self.table.columns)
        self.varied = names[1:names.index("status")]
        cases_path = os.path.join(self.dir, "cases.csv")
        self.cases = (_read_csv(cases_path, drop_torn=False, layout=_cases_layout(cases_path))
                      if os.path.isfile(cases_path) else None)
        n = len(self.cases) if self.cases is not None else len(self.table)
        self._digits = max(4, len(str(max(n - 1, 0))))
        self._runs = {}

    def __repr__(self):
        return f"piezoflag.Sweep({self.dir!r}: {len(self.table)} cases, varied {self.varied})"

    def __len__(self):
        return len(self.table)

    def case_dir(self, case):
        """case_NNNN (as many digits as the sweep's case count needs, at least 4)."""
        return os.path.join(self.dir, f"case_{int(case):0{self._digits}d}")

    def run(self, case):
        """Case `case`'s run directory as a Run (its files are read when asked for)."""
        case = int(case)
        if case not in self._runs:
            self._runs[case] = Run(self.case_dir(case))
        return self._runs[case]

    def runs(self, status=None):
        """(row, Run) per case in sweep.csv (only those of `status` if given); cases
        without a directory are skipped."""
        for _, row in self.table.iterrows():
            if status is not None and row["status"] != status:
                continue
            if os.path.isdir(self.case_dir(row["case"])):
                yield row, self.run(row["case"])


def read_sweep(path):
    """The sweep directory `path` (made by `piezoflag sweep`) as a Sweep."""
    return Sweep(path)
