"""The piezoflag Python package against runs of the built executable.

Run by ctest (python_package, label unit) through run_tests.py; by hand:
    PIEZOFLAG_EXE=build/piezoflag /usr/bin/python3 -m unittest discover -s tests/python -v
(the repository's python/ is put on the path here; the executable defaults to build/).
Makes, in a temporary directory: a heaved cantilever to t = 1 (structure only, N = 20,
field snapshots every 0.1), a flow-structure run of the inverted piezoelectric flag on a
coarse grid to t = 0.05, and a 2-case sweep; reads them back and checks columns, shapes,
the flag at a snapshot (N + 1 nodes) and values against the CSV and JSON files as written.
"""
import csv
import json
import math
import os
import shutil
import sys
import tempfile
import tomllib
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(REPO, "python"))
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

import piezoflag  # noqa: E402

EXAMPLES = os.path.join(REPO, "examples")
N = 20


def plain_csv(path):
    """{column: [float]} of a CSV, by the csv module (the reference the package is held to)."""
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return {c: [float(r[i]) for r in rows[1:]] for i, c in enumerate(rows[0])}


class Base(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        try:
            piezoflag.executable()
        except FileNotFoundError as e:
            raise unittest.SkipTest(str(e))
        cls.tmp = tempfile.mkdtemp(prefix="piezoflag_pytest_")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)


class HeaveRun(Base):
    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.out = os.path.join(cls.tmp, "heave")
        cls.r = piezoflag.run(os.path.join(EXAMPLES, "heave_cantilever_rc.toml"), out=cls.out,
                                set={"run.t_end": 1, "flag.n_segments": N,
                                     "run.field_dt": 0.1})

    @classmethod
    def tearDownClass(cls):
        cls.r.close()
        super().tearDownClass()

    def test_returned_run(self):
        self.assertEqual(self.r.returncode, 0)
        self.assertEqual(self.r.dir, self.out)
        self.assertEqual(self.r.status, "complete")
        again = piezoflag.read_run(self.out)
        self.assertEqual(again.summary, self.r.summary)

    def test_timeseries_matches_csv(self):
        ts = self.r.timeseries
        ref = plain_csv(os.path.join(self.out, "timeseries.csv"))
        self.assertEqual(list(ts.columns), list(ref))
        for col in ("t", "tip_x", "tip_y", "mid_y", "mid_v", "power", "e_mech", "w_r"):
            self.assertIn(col, ts.columns)
            np.testing.assert_array_equal(ts[col].to_numpy(), np.array(ref[col]))
        self.assertAlmostEqual(ts["t"].iloc[-1], 1.0, places=9)

    def test_summary_and_analysis(self):
        with open(os.path.join(self.out, "summary.json")) as fh:
            self.assertEqual(self.r.summary, json.load(fh))
        a = self.r.analysis
        self.assertIsInstance(a, dict)
        self.assertIn("omega", a)
        local = self.r.local
        self.assertEqual(list(local.columns), ["s", "energy", "curvature"])
        self.assertEqual(len(local), N + 1)
        if self.r.has("analysis_dmd.csv"):
            self.assertEqual(len(self.r.dmd), len(a.get("dmd", [])))

    def test_config(self):
        self.assertEqual(self.r.config["flag"]["n_segments"], N)
        self.assertEqual(self.r.config["run"]["t_end"], 1.0)

    def test_flag_shape(self):
        t = self.r.snapshot_times
        self.assertGreaterEqual(len(t), 10)
        last = self.r.shape(-1)
        self.assertEqual(last.k, len(t) - 1)
        for name in ("s", "x", "y", "v", "curvature"):
            self.assertEqual(getattr(last, name).shape, (N + 1,), name)
        np.testing.assert_allclose(last.s, np.linspace(0, 1, N + 1), atol=1e-12)
        # The snapshot at t = 1 against the time series' last row (the free end; the
        # heaved cantilever is clamped at s = 0).
        ts = self.r.timeseries
        self.assertAlmostEqual(last.t, ts["t"].iloc[-1], places=9)
        self.assertAlmostEqual(last.y[-1], ts["tip_y"].iloc[-1], places=9)
        self.assertAlmostEqual(last.x[-1], ts["tip_x"].iloc[-1], places=9)
        self.assertEqual(self.r.shape_at(0.52).k, int(np.argmin(np.abs(t - 0.52))))
        with self.assertRaises(IndexError):
            self.r.shape(len(t))

    def test_fields(self):
        with self.r.fields() as f:
            self.assertEqual(f.status, "complete")
            self.assertEqual(f.flag["x"].shape, (len(f.flag["time"]), N + 1))
            self.assertEqual(f.flag["tension"].shape[1], N)
            self.assertEqual(f.fluid, {})

    def test_missing(self):
        with self.assertRaises(FileNotFoundError):
            piezoflag.read_run(os.path.join(self.tmp, "nowhere"))
        with self.assertRaises(FileNotFoundError):
            piezoflag.read_run(self.tmp).timeseries


class FlowRun(Base):
    """The inverted piezoelectric flag in a coarse Navier-Stokes grid, a few steps, from a
    dict written as TOML (the example's tables, grid and time changed)."""

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        with open(os.path.join(EXAMPLES, "inverted_piezo_flag_re200.toml"), "rb") as fh:
            case = tomllib.load(fh)
        case["run"].update(t_end=0.05, sample_dt=0.01, field_dt=0.02)
        case["flag"]["n_segments"] = N
        case["fluid"]["x"] = {"range": [-2.0, 4.0], "cells": 64, "uniform": [-0.2, 1.2],
                              "spacing": 0.05}
        case["fluid"]["y"] = {"range": [-2.0, 2.0], "cells": 64, "uniform": [-0.6, 0.6],
                              "spacing": 0.05}
        cls.case = case
        cls.out = os.path.join(cls.tmp, "flow")
        cls.r = piezoflag.run(case, out=cls.out)

    @classmethod
    def tearDownClass(cls):
        cls.r.close()
        super().tearDownClass()

    def test_timeseries(self):
        ts = self.r.timeseries
        ref = plain_csv(os.path.join(self.out, "timeseries.csv"))
        for col in ("t", "fluid_dt", "cfl", "slip", "tip_x", "tip_y", "fx", "fy"):
            self.assertIn(col, ts.columns)
            np.testing.assert_array_equal(ts[col].to_numpy(), np.array(ref[col]))

    def test_case_written_as_toml(self):
        cfg = self.r.config
        self.assertEqual(cfg["fluid"]["x"]["cells"], 64)
        self.assertEqual(cfg["flag"]["orientation"], "inverted")
        self.assertEqual(cfg["coupling"]["feedback_a"], self.case["coupling"]["feedback_a"])

    def test_fluid_and_flag_fields(self):
        with self.r.fields() as f:
            n = len(f.fluid["time"])
            self.assertGreaterEqual(n, 2)
            ny, nx = len(f.fluid["yc"]), len(f.fluid["xc"])
            for name in ("u", "v", "p", "vorticity"):
                self.assertEqual(f.fluid[name].shape, (n, ny, nx), name)
            self.assertEqual(f.fluid["u"][-1].shape, (ny, nx))
        shape = self.r.shape(-1)
        self.assertEqual(shape.x.shape, (N + 1,))
        self.assertTrue(np.all(np.isfinite(shape.y)))


class SweepDir(Base):
    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.out = os.path.join(cls.tmp, "sweep")
        cls.sweep = piezoflag.sweep({"sweep": {
            "base": os.path.join(EXAMPLES, "heave_cantilever_rc.toml"),
            "jobs": 2,
            "set": {"run.t_end": 1.0, "run.field_dt": 0.0, "flag.n_segments": N},
            "vary": {"flag.heave.omega": [3.0, 5.0]}}}, out=cls.out)

    def test_table(self):
        s = self.sweep
        self.assertEqual(s.varied, ["flag.heave.omega"])
        self.assertEqual(len(s), 2)
        self.assertEqual(list(s.table["case"]), [0, 1])
        self.assertEqual(list(s.table["flag.heave.omega"]), [3.0, 5.0])
        self.assertEqual(list(s.table["status"]), ["complete", "complete"])
        self.assertIsNotNone(s.cases)
        self.assertTrue(s.case_dir(1).endswith("case_0001"))

    def test_runs(self):
        pairs = list(self.sweep.runs())
        self.assertEqual(len(pairs), 2)
        for row, run in pairs:
            self.assertEqual(run.config["flag"]["heave"]["omega"], row["flag.heave.omega"])
            ts = run.timeseries
            self.assertAlmostEqual(ts["t"].iloc[-1], 1.0, places=9)
            amp = row["amplitude"]
            if isinstance(amp, float) and not math.isnan(amp) and run.analysis:
                self.assertAlmostEqual(amp, run.analysis["amplitude"], places=5)
        again = piezoflag.read_sweep(self.out)
        pd.testing.assert_frame_equal(again.table, self.sweep.table)

    def test_missing(self):
        with self.assertRaises(FileNotFoundError):
            piezoflag.read_sweep(self.tmp)


class OptimizeDir(Base):
    """`piezoflag optimize` from Python: the RC load of the heaved beam (6 runs)."""

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.out = os.path.join(cls.tmp, "optimize")
        cls.opt = piezoflag.optimize({"optimize": {
            "base": os.path.join(EXAMPLES, "heave_cantilever_rc.toml"),
            "evaluations": 6, "initial": 4, "batch": 2, "jobs": 2, "seed": 2,
            "set": {"run.t_end": 8.0, "run.field_dt": 0.0, "flag.n_segments": N},
            "vary": {"circuit.beta": {"min": 0.03, "max": 3.0, "scale": "log"}}}},
            out=cls.out)

    def test_report(self):
        o = self.opt
        self.assertEqual(o.status, "complete")
        self.assertEqual(o.returncode, 0)
        self.assertIn("optimum of cp", o.stdout)
        beta = o.optimum["circuit.beta"]
        self.assertTrue(0.03 <= beta <= 3.0)
        best = o.report["best_evaluation"]
        self.assertEqual(best["objective"], o.evaluations["objective"].max())
        self.assertEqual(len(o.evaluations), 6)
        self.assertEqual(list(o.evaluations["kind"][:4]), ["initial"] * 4)
        self.assertEqual(len(o.surrogate), 41)
        self.assertEqual(len(o.sweep), 6)
        again = piezoflag.read_optimization(self.out)
        self.assertEqual(again.report, o.report)

    def test_missing(self):
        with self.assertRaises(FileNotFoundError):
            piezoflag.read_optimization(self.tmp)

    def test_plot(self):
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            self.skipTest("no matplotlib")
        import subprocess
        png = os.path.join(self.tmp, "optimize.png")
        subprocess.run([sys.executable, os.path.join(REPO, "scripts", "plot_optimize.py"),
                        self.out, "--out", png], check=True, capture_output=True)
        with open(png, "rb") as fh:
            self.assertEqual(fh.read(8), b"\x89PNG\r\n\x1a\n")
        # A study that has not finished is named, not plotted.
        os.makedirs(os.path.join(self.tmp, "empty"), exist_ok=True)
        r = subprocess.run([sys.executable, os.path.join(REPO, "scripts", "plot_optimize.py"),
                            os.path.join(self.tmp, "empty")], capture_output=True, text=True)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("optimize.json not found", r.stderr)


class Errors(Base):
    def test_bad_case_raises_with_the_message(self):
        with self.assertRaises(piezoflag.PiezoflagError) as cm:
            piezoflag.run(os.path.join(EXAMPLES, "heave_cantilever_rc.toml"),
                          out=os.path.join(self.tmp, "bad"), set={"run.no_such_key": 1})
        self.assertEqual(cm.exception.returncode, 2)
        self.assertIn("no_such_key", str(cm.exception))


class Table(unittest.TestCase):
    def test_row_cut_short_is_left_out(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "timeseries.csv")
            with open(path, "w") as fh:
                fh.write("t,tip_y\n0,0.1\n0.01,0.125\n0.02,0.1")  # a run writing row 3
            t = piezoflag.read_table(path)
            self.assertEqual(list(t.columns), ["t", "tip_y"])
            self.assertEqual(list(t["tip_y"]), [0.1, 0.125])


class Toml(unittest.TestCase):
    def test_round_trip(self):
        d = {"title": "a \"q\"", "n": 3, "x": 0.1, "on": True, "v": [1.0, 2.5],
             "flag": {"stiffness": 0.25, "initial": {"shape": "arc"}},
             "sweep": {"set": {"run.t_end": 1.0}},
             "body": [{"kind": "cylinder", "center": [0.0, 0.0]}, {"kind": "cylinder"}]}
        self.assertEqual(tomllib.loads(piezoflag.dumps_toml(d)), d)
        self.assertEqual(tomllib.loads(piezoflag.dumps_toml({"a": np.array([1.0, 2.0])})),
                         {"a": [1.0, 2.0]})


if __name__ == "__main__":
    unittest.main()
