"""A Monte Carlo campaign: an optimal ascent flown in 6-DOF under the mission's dispersions.

Reproducible: sample k draws its inputs (:mod:`.dispersions`) from
``numpy.random.default_rng(SeedSequence(seed).spawn(runs)[k])``, in the calling process, so the
inputs and outcomes do not depend on how many workers fly them or where (:mod:`.runners`). Every
sample keeps its inputs and outcome (:mod:`.samples`); the result adds summary statistics.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..jsonio import write_json
from ..simulate.autopilot import AttitudeHistory, as_history
from ..simulate.sixdof import SixDofSettings
from .dispersions import draw_inputs
from .nominal import optimum_to_fly, tolerances_of
from .plots import save_dispersion_plot
from .runners import Progress, run_dask, run_local
from .samples import Payload, fly_sample
from .statistics import INSERTION_ERRORS, summarise

if TYPE_CHECKING:
    from ..mission.problem import MissionProblem
    from ..results import AscentResult

__all__ = ["MonteCarloResult", "run_montecarlo"]

#: samples per task sent to a worker
BATCH = 8


@dataclass
class MonteCarloResult:
    """Inputs and outcomes of every sample, with summary statistics (see :meth:`to_dict`)."""

    problem_name: str
    runs: int
    seed: int
    samples: list[dict]
    tolerances: dict
    nominal: dict
    quantities: dict
    wall_seconds: float
    workers: int | str
    summary: dict = field(default_factory=dict)
    #: kg of flight-performance reserve the plan held back in the last burn (part of the margin)
    propellant_reserve_kg: float = 0.0

    def __post_init__(self):
        self.summary = self.summary or summarise(self.samples, self.runs)

    @property
    def inserted_fraction(self) -> float:
        return self.summary["inserted_fraction"]

    @property
    def failures(self) -> int:
        return self.summary["failures"]

    def to_dict(self) -> dict:
        return {"problem": self.problem_name, "runs": self.runs, "seed": self.seed,
                "inserted_fraction": self.summary["inserted_fraction"],
                "failures": self.summary["failures"],
                "failure_reasons": [{"index": s["index"], "reason": s["reason"]}
                                    for s in self.samples if s["status"] == "failed"],
                "summary": self.summary, "tolerances": self.tolerances,
                "dispersions": self.quantities, "nominal": self.nominal,
                "wall_seconds": self.wall_seconds, "workers": self.workers,
                "propellant_reserve_kg": self.propellant_reserve_kg,
                "samples": self.samples}

    def summary_text(self) -> str:
        s = self.summary
        lines = [f"{self.problem_name}: Monte Carlo, {self.runs} samples (seed {self.seed}), "
                 f"{self.wall_seconds:.1f} s on {self.workers} worker(s)",
                 f"  inserted within tolerance: {100 * s['inserted_fraction']:.1f} %   "
                 f"missed: {s['missed']}   failed: {s['failures']}",
                 "  insertion error            mean       3-sigma    tolerance"]
        for key in INSERTION_ERRORS:
            stats = s["insertion_error"].get(key)
            if stats:
                lines.append(f"    {key:<22} {stats['mean']:+10.4f} {stats['three_sigma']:10.4f}  "
                             f"{self.tolerances[key]:g}")
        margin = s.get("propellant_margin_kg")
        if margin:
            lines.append(f"  propellant margin at cut-off: mean {margin['mean']:.2f} kg, "
                         f"mean - 3 sigma {margin['mean_minus_three_sigma']:.2f} kg, "
                         f"min {margin['min']:.2f} kg"
                         + (f" (the plan held back a {self.propellant_reserve_kg:.2f} kg reserve)"
                            if self.propellant_reserve_kg > 0 else ""))
        return "\n".join(lines)

    def write(self, out_dir: str | Path) -> list[Path]:
        """``montecarlo.json`` and ``montecarlo.png`` (:func:`save_dispersion_plot`)."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        path = out / "montecarlo.json"
        write_json(path, self.to_dict(), indent=1)
        return [path, save_dispersion_plot(self, out / "montecarlo.png")]


def run_montecarlo(problem: MissionProblem, result: AscentResult | None = None, *,
                   history: AttitudeHistory | AscentResult | dict | None = None, runs: int = 100,
                   seed: int = 0, workers: int | None = None, scheduler: Any = None,
                   settings: SixDofSettings | None = None, payload_mass: float | None = None,
                   progress: bool = False) -> MonteCarloResult:
    """Fly ``runs`` dispersed samples of ``problem``'s optimum (solved here when neither
    ``result`` nor ``history`` is given).

    ``workers``: local processes (default: every core; 1 flies in this process);
    ``scheduler``: address of a Dask ``distributed`` scheduler (or a ``Client``/cluster), used
    instead of local processes. ``payload_mass`` flies a different payload than the optimum's
    (e.g. to study a performance reserve).
    """
    if runs < 1:
        raise ValueError("runs must be at least 1")
    if history is None:
        problem, result = optimum_to_fly(problem, result, "disperse")
    history = as_history(history if history is not None else result)
    if history.final_state() is None:
        raise ValueError("the attitude history has no reference trajectory")
    settings = settings or SixDofSettings.from_problem(problem, record_step=0.5)
    payload = Payload(problem, history.to_dict(), settings, payload_mass)
    payload.token = hashlib.sha1(pickle.dumps((payload.history, settings, payload_mass, problem.name,
                                               id(problem)))).hexdigest()
    started = time.perf_counter()
    nominal = fly_sample(payload, -1, {})          # also builds (and compiles) the model once here
    seeds = np.random.SeedSequence(seed).spawn(runs)
    jobs = [(k, draw_inputs(problem, np.random.default_rng(s))) for k, s in enumerate(seeds)]
    batches = [jobs[k:k + BATCH] for k in range(0, runs, BATCH)]
    bar = Progress(runs, progress)
    used: int | str
    try:
        if scheduler is not None:
            outcomes, used = run_dask(payload, batches, scheduler, bar)
        else:
            used = workers or os.cpu_count() or 1
            outcomes = run_local(payload, batches, used, bar)
    finally:
        bar.close()
    samples = sorted(outcomes, key=lambda s: s["index"])
    quantities = {d.name: {"distribution": d.distribution, "spread": d.spread, "mean": d.mean}
                  for d in problem.dispersions.entries}
    nominal.pop("inputs", None)
    nominal.pop("index", None)
    return MonteCarloResult(problem.name, runs, int(seed), samples, tolerances_of(problem), nominal,
                            quantities, time.perf_counter() - started, used,
                            propellant_reserve_kg=problem.propellant_reserve)


