"""A `piezoflag sweep` directory: sweep.csv, cases.csv and one case_NNNN/ run per case."""
import io
import os

import pandas as pd

from .rundir import Run

# Text columns of sweep.csv: an empty cell stays "" (every other empty cell is NaN).
TEXT_COLUMNS = ("status", "mode")


class Sweep:
    """One sweep directory.

    table   sweep.csv as a DataFrame: case, the varied keys (named like the keys),
            status, then the results (omega, amplitude, ..., cp, mode, dmdK_..., wall_time)
    varied  the varied keys (the columns between `case` and `status`)
    cases   cases.csv (DataFrame, or None when not there)
    case_dir(i), run(i)   case i's directory and its Run; runs() yields (row, Run)
    """

    def __init__(self, path):
        self.dir = os.fspath(path)
        csv_path = os.path.join(self.dir, "sweep.csv")
        if not os.path.isfile(csv_path):
            raise FileNotFoundError(f"{csv_path} not found (make it with `piezoflag sweep "
                                    f"SWEEP.toml --out {self.dir}`)")
        with open(csv_path, newline="") as fh:
            text = fh.read()
        header = text.split("\n", 1)[0].strip()
        if not header:
            raise ValueError(f"{csv_path} is empty")
        names = pd.read_csv(io.StringIO(header + "\n"), nrows=0).columns
        for col in ("case", "status"):
            if col not in names:
                raise ValueError(f"{csv_path}: column '{col}' is missing "
                                 f"(header: {','.join(names)})")
        if names[0] != "case":
            raise ValueError(f"{csv_path}: the first column must be 'case', got '{names[0]}'")
        try:
            self.table = pd.read_csv(io.StringIO(text), float_precision="round_trip",
                                     converters={c: str for c in TEXT_COLUMNS if c in names})
        except pd.errors.ParserError as e:
            raise ValueError(f"{csv_path}: {e}") from None
        if len(self.table) == 0:
            raise ValueError(f"{csv_path} has no cases")
        self.csv_path = csv_path
        self.varied = list(names[1:list(names).index("status")])
        cases_path = os.path.join(self.dir, "cases.csv")
        self.cases = (pd.read_csv(cases_path, float_precision="round_trip")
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
