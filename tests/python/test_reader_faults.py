"""The Python reader on damaged files, and the TOML writer on text beyond ASCII.

No executable needed: the run and sweep directories are written here by hand.
- timeseries.csv (and the other tables of a run): a cell that is no number, an empty
  file, a first line that is not the header, a short or long row before the last, a
  column named twice each raise piezoflag.TableError (a ValueError) naming the file, the
  1-based line and the column; a torn last row (no line end) is dropped and reported.
- sweep.csv and cases.csv: the same checks (they are written whole, so a last row without
  its line end is read and checked, not dropped).
- dumps_toml / write_toml: strings written as UTF-8 that tomllib reads back unchanged,
  also under a C (ASCII) locale.
"""
import os
import subprocess
import sys
import tempfile
import textwrap
import tomllib
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
PYTHON_DIR = os.path.normpath(os.path.join(HERE, "..", "..", "python"))
sys.path.insert(0, PYTHON_DIR)
import numpy as np  # noqa: E402

import piezoflag  # noqa: E402
from piezoflag import TableError  # noqa: E402
from piezoflag.execute import _case_file  # noqa: E402

GOOD = "t,tip_y,mid_v\n0,0.1,0\n0.01,0.125,1e-3\n0.02,0.1,2e-3\n"


class Dir(unittest.TestCase):
    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory(prefix="piezoflag_faults_")
        self.dir = self._tmp.name

    def tearDown(self):
        self._tmp.cleanup()

    def write(self, name, text):
        path = os.path.join(self.dir, name)
        with open(path, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)
        return path

    def raises_at(self, load, path, line, column=None, *words):
        """load() raises TableError whose message starts "PATH:LINE:" and names `column`."""
        with self.assertRaises(TableError) as cm:
            load()
        e = cm.exception
        self.assertIsInstance(e, ValueError)
        msg = str(e)
        self.assertTrue(msg.startswith(f"{path}:{line}: "), msg)
        self.assertEqual((e.path, e.line), (path, line))
        if column is not None:
            self.assertEqual(e.column, column, msg)
            self.assertIn(column, msg)
            self.assertIn(f"column {e.column_number}", msg)
        for w in words:
            self.assertIn(w, msg)
        return e


class TimeseriesFaults(Dir):
    def ts(self, text):
        """(path, loader) of timeseries.csv holding `text`, read through a Run."""
        path = self.write("timeseries.csv", text)
        return path, lambda: piezoflag.read_run(self.dir).timeseries

    def test_good_file_reads(self):
        _, load = self.ts(GOOD)
        t = load()
        self.assertEqual(list(t.columns), ["t", "tip_y", "mid_v"])
        self.assertEqual(list(t["tip_y"]), [0.1, 0.125, 0.1])
        self.assertNotIn("torn_row", t.attrs)

    def test_bad_cell_names_file_line_and_column(self):
        path, load = self.ts("t,tip_y,mid_v\n0,0.1,0\n0.01,abc,1e-3\n0.02,0.1,2e-3\n")
        e = self.raises_at(load, path, 3, "tip_y", "'abc'", "not a number")
        self.assertEqual(e.column_number, 2)
        # read_table too, whether the columns are declared numbers or left to it
        self.raises_at(lambda: piezoflag.read_table(path), path, 3, "tip_y")
        self.raises_at(lambda: piezoflag.read_table(path, text=()), path, 3, "tip_y")

    def test_bad_cell_in_the_first_row_of_a_number_column(self):
        # One row only: the column holds no number at all, still a bad cell in a run file.
        path, load = self.ts("t,tip_y\n0,abc\n0.01,\n")
        self.raises_at(load, path, 2, "tip_y")

    def test_bad_last_row_with_its_line_end_fails(self):
        path, load = self.ts("t,tip_y\n0,0.1\n0.01,0.1x\n")
        self.raises_at(load, path, 3, "tip_y", "'0.1x'")

    def test_bad_cell_line_counts_blank_lines(self):
        path, load = self.ts("t,tip_y\n0,0.1\n\n0.01,0.2\n0.02,true\n0.03,0.1\n")
        self.raises_at(load, path, 5, "tip_y", "'true'")

    def test_empty_file(self):
        for text in ("", "\n", "  \n\n"):
            path, load = self.ts(text)
            self.raises_at(load, path, 1, None, "empty file", "no header")

    def test_first_line_not_a_header(self):
        path, load = self.ts("0,0.1\n0.01,0.125\n0.02,0.1\n")
        self.raises_at(load, path, 1, None, "no header")
        path, load = self.ts("\nt,tip_y\n0,0.1\n")
        self.raises_at(load, path, 1, None, "no header", "blank")

    def test_short_middle_row(self):
        path, load = self.ts("t,tip_y,mid_v\n0,0.1,0\n0.01,0.125\n0.02,0.1,2e-3\n")
        e = self.raises_at(load, path, 3, "mid_v", "2 cells", "has 3")
        self.assertEqual(e.column_number, 3)

    def test_short_last_row_with_its_line_end(self):
        path, load = self.ts("t,tip_y,mid_v\n0,0.1,0\n0.01,0.125\n")
        self.raises_at(load, path, 3, "mid_v")

    def test_long_middle_row(self):
        path, load = self.ts("t,tip_y\n0,0.1\n0.01,0.125,7\n0.02,0.1\n")
        e = self.raises_at(load, path, 3, None, "3 cells", "column 3")
        self.assertEqual(e.column_number, 3)

    def test_duplicated_column(self):
        path, load = self.ts("t,tip_y,mid_v,tip_y\n0,0.1,0,1\n")
        e = self.raises_at(load, path, 1, "tip_y", "twice")
        self.assertEqual(e.column_number, 4)

    def test_column_without_name(self):
        path, load = self.ts("t,,mid_v\n0,0.1,0\n")
        self.raises_at(load, path, 1, None, "column 2", "no name")

    def test_torn_last_row_is_dropped_and_reported(self):
        # A run stopped while writing row 4: cut in a number, after a comma, in the first
        # cell, or with NUL bytes the file system left; whatever is cut, the row is left out.
        for torn in ("0.03,0.1", "0.03,0.", "0.03,", "0.0", "0.03,ab", "0.03\0\0\0"):
            path, load = self.ts(GOOD + torn)
            t = load()
            self.assertEqual(list(t["tip_y"]), [0.1, 0.125, 0.1], repr(torn))
            self.assertIn(f"{path}:5: no line end", t.attrs["torn_row"])
            self.assertIn("torn last row", t.attrs["torn_row"])
            self.assertEqual(len(piezoflag.read_table(path)), 3)

    def test_only_the_last_row_may_be_torn(self):
        # The torn row is dropped, but a bad row before it still fails.
        path, load = self.ts("t,tip_y\n0,0.1\n0.01,abc\n0.02,0.1")
        self.raises_at(load, path, 3, "tip_y")
        path, load = self.ts("t,tip_y,mid_v\n0,0.1,0\n0.01,0.1\n0.02,0.1")
        self.raises_at(load, path, 3, "mid_v")

    def test_non_finite_and_empty_cells_are_numbers(self):
        _, load = self.ts("t,a,b\n0,nan,inf\n1,-nan,-inf\n2,,1e400\n")
        t = load()
        self.assertTrue(np.isnan(t["a"]).all())
        self.assertEqual(list(t["b"]), [np.inf, -np.inf, np.inf])

    def test_other_run_tables_are_checked(self):
        path = self.write("analysis_local.csv", "s,energy,curvature\n0,1,2\n0.5,x,1\n")
        self.raises_at(lambda: piezoflag.read_run(self.dir).local, path, 3, "energy")
        path = self.write("line_probe.csv", "x,y,u,v,p\n0,0,1,2,3\n0,1,1,2\n")
        self.raises_at(lambda: piezoflag.read_run(self.dir).lines, path, 3, "p")

    def test_read_table_keeps_text_columns(self):
        # A table such as work_precision.csv: a column without a number in it is text, a
        # column of numbers with a word in it is a bad cell.
        path = self.write("wp.csv", "method,setting,status,cpu_s\nida,1e-6,complete,0.5\n"
                                    "fixed_step,0.01,failed,\n")
        t = piezoflag.read_table(path)
        self.assertEqual(list(t["method"]), ["ida", "fixed_step"])
        self.assertEqual(t["setting"].dtype, np.float64)
        path = self.write("wp.csv", "method,setting\nida,1e-6\nfixed_step,small\n")
        self.raises_at(lambda: piezoflag.read_table(path), path, 3, "setting")
        t = piezoflag.read_table(path, text=("method", "setting"))
        self.assertEqual(list(t["setting"]), ["1e-6", "small"])

    def test_comment_lines_keep_the_file_line_numbers(self):
        path = self.write("ref.csv", "# a reference table\n#\ntable,x\nu,0.5\nu,0.5.1\n")
        self.raises_at(lambda: piezoflag.read_table(path, comment="#"), path, 5, "x")
        path = self.write("ref.csv", "# only comments\n")
        with self.assertRaises(TableError):
            piezoflag.read_table(path, comment="#")


SWEEP_HEADER = ("case,flag.heave.omega,flag.orientation,status,omega,amplitude,"
                "mean_deflection,cp,cp_stderr,mode,wall_time\n")
SWEEP_ROWS = ("0,3,normal,complete,3.01,0.2,0,0.01,1e-4,flutter,1.5\n"
              "1,5,inverted,failed,,,,,,,0.2\n")
CASES = "case,flag.heave.omega,flag.orientation\n0,3,normal\n1,5,inverted\n"


class SweepFaults(Dir):
    def sweep(self, table, cases=CASES):
        path = self.write("sweep.csv", table)
        if cases is not None:
            self.write("cases.csv", cases)
        return path, lambda: piezoflag.read_sweep(self.dir)

    def test_good_sweep_reads(self):
        _, load = self.sweep(SWEEP_HEADER + SWEEP_ROWS)
        s = load()
        self.assertEqual(s.varied, ["flag.heave.omega", "flag.orientation"])
        self.assertEqual(list(s.table["flag.orientation"]), ["normal", "inverted"])
        self.assertEqual(list(s.table["mode"]), ["flutter", ""])
        self.assertEqual(list(s.table["case"]), [0, 1])
        self.assertTrue(np.isnan(s.table["cp"][1]))
        self.assertEqual(list(s.cases["flag.orientation"]), ["normal", "inverted"])

    def test_bad_result_cell(self):
        path, load = self.sweep(SWEEP_HEADER + SWEEP_ROWS.replace("0.01,1e-4", "abc,1e-4"))
        self.raises_at(load, path, 2, "cp", "'abc'")

    def test_bad_case_cell(self):
        path, load = self.sweep(SWEEP_HEADER + SWEEP_ROWS.replace("1,5,", "one,5,"))
        self.raises_at(load, path, 3, "case")

    def test_empty_and_headerless(self):
        path, load = self.sweep("")
        self.raises_at(load, path, 1, None, "empty file")
        path, load = self.sweep(SWEEP_ROWS)
        self.raises_at(load, path, 1, None, "no header")

    def test_short_row(self):
        path, load = self.sweep(SWEEP_HEADER + "0,3,normal,complete,3.01\n" + SWEEP_ROWS)
        self.raises_at(load, path, 2, "amplitude", "5 cells")

    def test_last_row_without_line_end_is_read_and_checked(self):
        # sweep.csv is written whole: no torn row to drop.
        _, load = self.sweep(SWEEP_HEADER + SWEEP_ROWS.rstrip("\n"))
        self.assertEqual(len(load()), 2)
        path, load = self.sweep(SWEEP_HEADER + SWEEP_ROWS + "2,7,normal,comp")
        self.raises_at(load, path, 4, "omega")

    def test_duplicated_column(self):
        path, load = self.sweep(SWEEP_HEADER.replace("mean_deflection", "cp"))
        self.raises_at(load, path, 1, "cp", "twice")

    def test_cases_csv_checked(self):
        path = os.path.join(self.dir, "cases.csv")
        _, load = self.sweep(SWEEP_HEADER + SWEEP_ROWS, CASES.replace("\n1,", "\nx1,"))
        self.raises_at(load, path, 3, "case")
        _, load = self.sweep(SWEEP_HEADER + SWEEP_ROWS, "case,a,a\n0,1,2\n")
        self.raises_at(load, path, 1, "a", "twice")


class TomlUtf8(unittest.TestCase):
    CASE = {"run": {"title": "Ωmega ü", "note": "emoji 😀, DEL \x7f, NUL \x00, tab \t"},
            "Ωkey": {"a b": "ü"}, "v": ["β", "q\"uote\\"]}

    def test_round_trip_through_a_file(self):
        with tempfile.TemporaryDirectory() as d:
            path = piezoflag.write_toml(os.path.join(d, "case.toml"), self.CASE)
            with open(path, "rb") as fh:
                data = fh.read()
            self.assertIn("Ωmega ü".encode("utf-8"), data)  # UTF-8 itself, not \u escapes
            self.assertNotIn(b"\\u03a9", data.lower())
            with open(path, "rb") as fh:
                self.assertEqual(tomllib.load(fh), self.CASE)
            path = _case_file(self.CASE, d, "from_dict.toml")
            with open(path, "rb") as fh:
                self.assertEqual(tomllib.load(fh), self.CASE)
        self.assertEqual(tomllib.loads(piezoflag.dumps_toml(self.CASE)), self.CASE)

    def test_lone_surrogate_is_refused(self):
        with self.assertRaises(ValueError):
            piezoflag.dumps_toml({"a": "x\ud800"})

    def test_ascii_locale(self):
        # The files are UTF-8 whatever the locale: under C with Python's UTF-8 mode off,
        # open() without an encoding would write ASCII and fail on Ω.
        with tempfile.TemporaryDirectory() as d:
            script = textwrap.dedent(f"""
                import json, os, sys
                sys.path.insert(0, {PYTHON_DIR!r})
                import piezoflag
                from piezoflag.execute import _case_file
                case = {{"run": {{"title": "\\u03a9mega \\u00fc"}}}}
                piezoflag.write_toml(os.path.join({d!r}, "a.toml"), case)
                _case_file(case, {d!r}, "b.toml")
                with open(os.path.join({d!r}, "summary.json"), "wb") as fh:
                    fh.write(json.dumps({{"reason": "\\u03a9"}}, ensure_ascii=False)
                             .encode("utf-8"))
                print(piezoflag.read_run({d!r}).summary["reason"] == "\\u03a9")
                """)
            env = dict(os.environ, LC_ALL="C", LANG="C", PYTHONUTF8="0",
                       PYTHONCOERCECLOCALE="0")
            proc = subprocess.run([sys.executable, "-c", script], env=env,
                                  capture_output=True, text=True, encoding="utf-8")
            self.assertEqual(proc.returncode, 0, proc.stderr)
            self.assertEqual(proc.stdout.strip(), "True")
            for name in ("a.toml", "b.toml"):
                with open(os.path.join(d, name), "rb") as fh:
                    self.assertEqual(tomllib.load(fh), {"run": {"title": "Ωmega ü"}})


if __name__ == "__main__":
    unittest.main()
