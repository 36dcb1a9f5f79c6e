"""Run the piezoflag executable: `piezoflag run`, `piezoflag sweep`, `piezoflag optimize`."""
import os
import shutil
import subprocess
import tempfile

from .rundir import Run
from .optimizedir import Optimization
from .sweepdir import Sweep
from .toml_writer import write_toml

_REPO_BUILD = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                            "..", "..", "build", "piezoflag"))


class PiezoflagError(RuntimeError):
    """The executable exited non-zero: `returncode`, `stderr`, `args`; `result` is the Run
    or Sweep directory it left (a run that blew up keeps its files, exit 3)."""

    def __init__(self, args, returncode, stderr, result=None):
        tail = "\n".join(stderr.strip().splitlines()[-15:])
        super().__init__(f"{' '.join(map(str, args))} exited {returncode}:\n{tail}")
        self.args_ = args
        self.returncode = returncode
        self.stderr = stderr
        self.result = result


def executable(exe=None):
    """The piezoflag executable: `exe`, else $PIEZOFLAG_EXE, else this repository's
    build/piezoflag, else `piezoflag` on PATH."""
    for cand in (exe, os.environ.get("PIEZOFLAG_EXE"), _REPO_BUILD):
        if cand and os.path.isfile(cand) and os.access(cand, os.X_OK):
            return os.fspath(cand)
    found = shutil.which("piezoflag")
    if found:
        return found
    raise FileNotFoundError("no piezoflag executable: build it (scripts/setup_and_build.sh), "
                            "set PIEZOFLAG_EXE or pass exe=")


def _case_file(case, tmp, name, rebase_key=None):
    """A path for `case`: itself when it is a path, else the dict written as TOML in tmp."""
    if isinstance(case, (str, os.PathLike)):
        return os.fspath(case)
    if not isinstance(case, dict):
        raise TypeError("case must be a path or a dict of the case file's tables")
    if rebase_key:  # a sweep's base is relative to the sweep file: make it absolute
        sec = dict(case.get("sweep", {}))
        if isinstance(sec.get("base"), (str, os.PathLike)):
            sec["base"] = os.path.abspath(os.fspath(sec["base"]))
            case = {**case, "sweep": sec}
    return write_toml(os.path.join(tmp, name), case)  # UTF-8, whatever the locale


def _call(cmd, check, make_result):
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        result = make_result()
    except (FileNotFoundError, ValueError):
        result = None
    if result is not None:
        result.returncode = proc.returncode
        result.stdout, result.stderr = proc.stdout, proc.stderr
    if check and proc.returncode != 0:
        raise PiezoflagError(cmd, proc.returncode, proc.stderr, result)
    return result


def _overrides(values):
    out = []
    for k, v in (values or {}).items():
        if isinstance(v, bool):
            v = "true" if v else "false"
        elif isinstance(v, (list, tuple, dict)) or hasattr(v, "tolist"):
            from .toml_writer import _value
            v = _value(v)
        out += ["--set", f"{k}={v}"]
    return out


def run(case, out=None, set=None, quiet=True, exe=None, check=True, extra=()):
    """`piezoflag run CASE --out OUT [--set k=v ...] [-q]`; returns the Run of OUT.

    case: a case file's path, or a dict of its tables ({"run": {"t_end": 1}, "flag": {...}})
    written as TOML. out: the run directory (default: a new temporary directory). set:
    {key: value} overrides ("run.t_end": 1). check: raise PiezoflagError on a non-zero
    exit (its .result is the Run). The Run carries returncode, stdout and stderr."""
    out = os.fspath(out) if out is not None else tempfile.mkdtemp(prefix="piezoflag_run_")
    with tempfile.TemporaryDirectory(prefix="piezoflag_case_") as tmp:
        cmd = [executable(exe), "run", _case_file(case, tmp, "case.toml"), "--out", out]
        cmd += _overrides(set) + (["-q"] if quiet else []) + list(extra)
        return _call(cmd, check, lambda: Run(out))


def sweep(sweep_file, out=None, jobs=None, exe=None, check=True, extra=()):
    """`piezoflag sweep FILE --out OUT [-j JOBS]`; returns the Sweep of OUT.

    sweep_file: a path, or a dict {"sweep": {"base": ..., "vary": {...}, "set": {...}}}
    (a relative base is taken from the working directory). out: default a new temporary
    directory."""
    out = os.fspath(out) if out is not None else tempfile.mkdtemp(prefix="piezoflag_sweep_")
    with tempfile.TemporaryDirectory(prefix="piezoflag_case_") as tmp:
        cmd = [executable(exe), "sweep", _case_file(sweep_file, tmp, "sweep.toml", True),
               "--out", out]
        if jobs is not None:
            cmd += ["--jobs", str(int(jobs))]
        return _call(cmd, check, lambda: Sweep(out))


def optimize(optimize_file, out=None, jobs=None, exe=None, check=True, extra=()):
    """`piezoflag optimize FILE --out OUT [-j JOBS]`; returns the Optimization of OUT.

    optimize_file: a path, or a dict {"optimize": {"base": ..., "vary": {"circuit.beta":
    {"min": 0.1, "max": 30, "scale": "log"}}, "set": {...}}} (a relative base is taken from
    the working directory). out: default a new temporary directory. The answer is in
    .report (and .optimum); .stdout has the printed summary."""
    out = os.fspath(out) if out is not None else tempfile.mkdtemp(prefix="piezoflag_optimize_")
    if isinstance(optimize_file, dict):
        sec = dict(optimize_file.get("optimize", {}))
        if isinstance(sec.get("base"), (str, os.PathLike)):
            sec["base"] = os.path.abspath(os.fspath(sec["base"]))
        optimize_file = {**optimize_file, "optimize": sec}
    with tempfile.TemporaryDirectory(prefix="piezoflag_case_") as tmp:
        cmd = [executable(exe), "optimize", _case_file(optimize_file, tmp, "optimize.toml"),
               "--out", out]
        if jobs is not None:
            cmd += ["--jobs", str(int(jobs))]
        cmd += list(extra)
        return _call(cmd, check, lambda: Optimization(out))
