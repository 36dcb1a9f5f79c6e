"""Read a `piezoflag optimize` study directory."""
import json
import os

from .rundir import _read_csv
from .sweepdir import Sweep


class Optimization:
    """One study directory of `piezoflag optimize`.

    status       "complete", "running" (a round to run) or "failed"
    report       optimize.json's "report" (dict; None until complete): model_optimum
                 (values, objective, objective_sd, near_optimal_range,
                 expected_improvement_left), best_evaluation, guideline, si, runs,
                 run_seconds, model
    optimum      report["model_optimum"]["values"]: {key: value}
    evaluations  optimize.csv as a DataFrame (case, round, kind, the keys, status,
                 objective, objective_sd, settling, ..., model_mean, model_sd), or None
    surrogate    surrogate.csv as a DataFrame (the first one or two keys, mean, sd), or None
    sweep        the evaluations' Sweep (OUT/evaluations), or None before any has run
    """

    def __init__(self, path):
        self.dir = os.fspath(path)
        state = os.path.join(self.dir, "optimize.json")
        if not os.path.isfile(state):
            raise FileNotFoundError(f"{state} not found (make it with `piezoflag optimize "
                                    f"OPT.toml --out {self.dir}`)")
        with open(state, encoding="utf-8") as fh:
            self.state = json.load(fh)
        self.status = self.state.get("status")
        self.report = self.state.get("report")
        self.optimum = self.report["model_optimum"]["values"] if self.report else None
        csv_path = os.path.join(self.dir, "optimize.csv")
        self.evaluations = (_read_csv(csv_path, drop_torn=False, text=("kind", "status",
                                      "settling", "settle_state", "seeded_from"))
                            if os.path.isfile(csv_path) else None)
        sur = os.path.join(self.dir, "surrogate.csv")
        self.surrogate = _read_csv(sur, drop_torn=False) if os.path.isfile(sur) else None
        ev = os.path.join(self.dir, "evaluations")
        self.sweep = Sweep(ev) if os.path.isfile(os.path.join(ev, "sweep.csv")) else None

    def __repr__(self):
        return (f"piezoflag.Optimization({self.dir!r}: {self.status}, "
                f"{len(self.state.get('evaluations', []))} evaluations)")


def read_optimization(path):
    """The study directory `path` (made by `piezoflag optimize`) as an Optimization."""
    return Optimization(path)
