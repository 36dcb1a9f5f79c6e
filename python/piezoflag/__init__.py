"""Read and make piezoflag runs and sweeps from Python.

    import piezoflag
    r = piezoflag.read_run("runs/heave")        # a `piezoflag run` directory
    r.timeseries["tip_y"]                        # pandas DataFrame, one column per name
    r.summary["Cp"], r.analysis["omega"]         # summary.json, analysis.json (dicts)
    r.dmd, r.local                               # analysis_dmd.csv, analysis_local.csv
    r.shape(-1).x, r.shape_at(5.0).y             # the flag at a snapshot (N + 1 nodes)
    with r.fields() as f:                        # fields.h5, datasets read on demand
        w = f.fluid["vorticity"][k]              # (ny, nx) at f.fluid["time"][k]

    s = piezoflag.read_sweep("runs/sweep_heave") # sweep.csv, cases.csv, case_NNNN/
    s.table, s.varied, s.run(3), list(s.runs())

    r = piezoflag.run("examples/heave_cantilever_rc.toml", out="runs/h",
                      set={"run.t_end": 1})      # or a dict of the case's tables
    s = piezoflag.sweep({"sweep": {...}}, out="runs/s")

    o = piezoflag.optimize("examples/optimize_fig12.toml", out="runs/o")
    o.optimum, o.report["best_evaluation"], o.evaluations, o.surrogate
    o = piezoflag.read_optimization("runs/o")

A CSV file that is not as written (a cell that is no number, no header, a column named
twice, a row of too few cells) raises piezoflag.TableError, a ValueError naming the file,
the line and the column; a torn last row (no line end: a run stopped while writing it) is
left out. Case dicts are written as UTF-8 TOML (dumps_toml, write_toml).

Needs numpy, pandas and h5py (Debian: python3-numpy python3-pandas python3-h5py). The run
directory's files are described in docs/user-guide.md ("The run directory", "Sweeps").
"""
from .rundir import Fields, FlagShape, Run, TableError, read_run, read_table
from .sweepdir import Sweep, read_sweep
from .execute import PiezoflagError, executable, optimize, run, sweep
from .optimizedir import Optimization, read_optimization
from .toml_writer import dumps_toml, write_toml

__all__ = ["Fields", "FlagShape", "Run", "TableError", "read_run", "read_table", "Sweep",
           "read_sweep", "PiezoflagError", "executable", "run", "sweep", "dumps_toml",
           "write_toml"]
