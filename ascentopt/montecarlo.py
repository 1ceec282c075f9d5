"""Monte Carlo dispersion analysis of an optimal ascent flown in 6-DOF.

Inputs come from the mission's ``[dispersions]`` section (``problem.dispersions``): per
quantity a ``normal`` (sigma) or ``uniform`` (half-width) distribution about a mean. Drawn per
element (thrust, Isp, dry mass, propellant load of every stage and booster group), per event
(every upper-stage ignition, every jettison) or once per flight (C_A and C_N scale factors,
centre-of-mass offset, wind speed and direction of :meth:`WindProfile.design`).

Reproducible: sample k draws its inputs from ``numpy.random.default_rng(SeedSequence(seed).
spawn(runs)[k])`` in a fixed order, in the calling process, so the inputs and outcomes do not
depend on how many workers fly them or where. Samples are flown on local cores
(``concurrent.futures.ProcessPoolExecutor``, default) or on a Dask ``distributed`` cluster
(``scheduler=`` its address). Every sample keeps its inputs and outcome: ``inserted`` (every
insertion error within the mission's ``[verification]`` tolerances), ``missed`` (flown, some
error beyond tolerance) or ``failed`` (the flight could not be completed: its reason is kept:
an exception, a non-finite state, or loss of attitude control, an attitude error above
``LOSS_OF_CONTROL_DEG``).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import pickle
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .mission.problem import DISPERSION_QUANTITIES
from .results import make_insertion
from .simulate.autopilot import AttitudeHistory, as_history
from .simulate.sixdof import Perturbation, SixDofSettings, SixDofSimulator, WindProfile
from .verify import flight_peaks, insertion_errors, optimum_to_fly, tolerances_of, within_tolerances

__all__ = ["MonteCarloResult", "run_montecarlo", "draw_inputs", "perturbation_from_inputs",
           "propellant_needed", "size_propellant_reserve", "LOSS_OF_CONTROL_DEG"]

#: an attitude error above this (deg) during a burn is a loss of control: the sample failed
LOSS_OF_CONTROL_DEG = 30.0
#: samples per task sent to a worker
BATCH = 8
_ERRORS = ("altitude_km", "speed_m_s", "flight_path_angle_deg", "inclination_deg")
_PER_ELEMENT = ("thrust", "isp", "dry_mass", "propellant_mass")


# =============================================================================================
# inputs
# =============================================================================================

def _targets(problem, name: str) -> list[str | None]:
    """What one dispersed quantity is drawn for: element names, phase names, or [None]."""
    if name in _PER_ELEMENT:
        return [e.name for e in problem.vehicle.elements]
    phases = problem.phases
    if name == "ignition_delay":
        return [p.name for i, p in enumerate(phases) if i > 0 and p.burning
                and set(p.burning) - set(phases[i - 1].burning)]
    if name == "separation_delay":
        return [p.name for p in phases if p.jettison]
    return [None]


def draw_inputs(problem, rng: np.random.Generator) -> dict[str, float]:
    """One sample's dispersed values, keyed ``quantity`` or ``quantity[element or phase]``
    (SI; relative deviations for the dimensionless ones). Fixed draw order."""
    inputs = {}
    for name in DISPERSION_QUANTITIES:
        entry = problem.dispersions.get(name)
        if entry is None:
            continue
        for target in _targets(problem, name):
            unit = rng.standard_normal() if entry.distribution == "normal" else rng.uniform(-1.0, 1.0)
            inputs[name if target is None else f"{name}[{target}]"] = float(entry.mean + entry.spread * unit)
    return inputs


def perturbation_from_inputs(problem, inputs: dict[str, float]) -> Perturbation:
    """The :class:`Perturbation` a sample's inputs describe."""
    phase_index = {p.name: i for i, p in enumerate(problem.phases)}
    per = {name: {} for name in _PER_ELEMENT + ("ignition_delay", "separation_delay")}
    scalar = {}
    for key, value in inputs.items():
        name, _, target = key.partition("[")
        target = target.rstrip("]")
        if name in _PER_ELEMENT:
            per[name][target] = 1.0 + value
        elif name in ("ignition_delay", "separation_delay"):
            per[name][phase_index[target]] = value
        else:
            scalar[name] = value
    wind = None
    if "wind_speed" in scalar or "wind_azimuth" in scalar:
        wind = WindProfile.design(scalar.get("wind_speed", 0.0), scalar.get("wind_azimuth", 0.0))
    return Perturbation(thrust=per["thrust"], isp=per["isp"], dry_mass=per["dry_mass"],
                        propellant_mass=per["propellant_mass"],
                        axial_coefficient=1.0 + scalar.get("axial_coefficient", 0.0),
                        normal_coefficient=1.0 + scalar.get("normal_coefficient", 0.0),
                        centre_of_mass_offset=scalar.get("centre_of_mass_offset", 0.0),
                        ignition_delay=per["ignition_delay"],
                        separation_delay=per["separation_delay"], wind=wind)


# =============================================================================================
# flying samples (in any process)
# =============================================================================================

@dataclass
class _Payload:
    """What a worker needs to fly samples; ``token`` names it in the per-process cache."""

    problem: object
    history: dict
    settings: SixDofSettings
    payload_mass: float | None
    token: str = ""


_WORKERS: dict[str, tuple] = {}


def _context(payload: _Payload):
    """(simulator, reference insertion, tolerances) of a payload, built once per process."""
    if payload.token not in _WORKERS:
        while len(_WORKERS) >= 4:                  # a long-lived worker keeps the latest few
            _WORKERS.pop(next(iter(_WORKERS)))
        history = AttitudeHistory.from_dict(payload.history)
        simulator = SixDofSimulator(payload.problem, history, payload.settings, payload.payload_mass)
        final = history.final_state()
        reference = make_insertion(payload.problem.earth, history.end_time(len(history) - 1), final)
        _WORKERS[payload.token] = (simulator, reference, tolerances_of(payload.problem))
    return _WORKERS[payload.token]


def _fly(payload: _Payload, index: int, inputs: dict) -> dict:
    simulator, reference, tolerances = _context(payload)
    problem = payload.problem
    sample = {"index": index, "inputs": inputs}
    try:
        flight = simulator.fly(perturbation_from_inputs(problem, inputs))
        errors = insertion_errors(flight.insertion, reference)
        if not all(math.isfinite(v) for v in errors.values()):
            raise FloatingPointError("non-finite insertion state")
    except Exception as exc:   # noqa: BLE001 - every failure is kept with its reason
        sample.update(status="failed", reason=f"{type(exc).__name__}: {exc}")
        return sample
    peaks = flight_peaks(problem, flight)
    worst = int(np.argmax(flight.series["attitude_error"]))
    sample.update(insertion_error=errors, insertion=flight.insertion.to_dict(), cutoff=flight.cutoff,
                  propellant_margin_kg=flight.propellant_margin, **peaks)
    if flight.series["attitude_error"][worst] > LOSS_OF_CONTROL_DEG:
        sample.update(status="failed", reason=(
            f"loss of attitude control: attitude error {flight.series['attitude_error'][worst]:.1f} deg "
            f"at t = {flight.series['time'][worst]:.1f} s"))
        return sample
    beyond = within_tolerances(errors, tolerances)
    sample.update(status="missed" if beyond else "inserted",
                  reason="; ".join(f"{k} {errors[k]:+.4g} beyond {tolerances[k]:g}" for k in beyond) or None)
    return sample


def _fly_batch(payload: _Payload, jobs: list[tuple[int, dict]]) -> list[dict]:
    return [_fly(payload, index, inputs) for index, inputs in jobs]


_LOCAL_PAYLOAD: list = []


def _init_local(payload: _Payload) -> None:
    _LOCAL_PAYLOAD[:] = [payload]
    _context(payload)


def _local_batch(jobs):
    return _fly_batch(_LOCAL_PAYLOAD[0], jobs)


# =============================================================================================
# running
# =============================================================================================

class _Progress:
    """A one-line progress bar on stderr (built in: no dependency)."""

    def __init__(self, total: int, enabled: bool, label: str = "montecarlo", stream=None):
        self.total, self.enabled, self.label = total, enabled, label
        self.stream = stream or sys.stderr
        self.done, self.started, self.shown = 0, time.perf_counter(), 0.0

    def update(self, count: int) -> None:
        self.done += count
        now = time.perf_counter()
        if self.enabled and (now - self.shown > 0.2 or self.done >= self.total):
            self.shown = now
            width = 30
            filled = int(width * self.done / max(self.total, 1))
            self.stream.write(f"\r{self.label} {self.done:>{len(str(self.total))}}/{self.total} "
                              f"[{'#' * filled}{'.' * (width - filled)}] {now - self.started:6.1f} s")
            self.stream.flush()

    def close(self) -> None:
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()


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
        self.summary = self.summary or _summarise(self.samples, self.runs)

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
        for key in _ERRORS:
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

    def write(self, out_dir) -> list[Path]:
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        path = out / "montecarlo.json"
        path.write_text(json.dumps(_jsonable(self.to_dict()), indent=1))
        return [path, _save_dispersion_plot(self, out / "montecarlo.png")]


def run_montecarlo(problem, result=None, *, history=None, runs: int = 100, seed: int = 0,
                   workers: int | None = None, scheduler=None, settings: SixDofSettings | None = None,
                   payload_mass: float | None = None, progress: bool = False) -> MonteCarloResult:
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
    payload = _Payload(problem, history.to_dict(), settings, payload_mass)
    payload.token = hashlib.sha1(pickle.dumps((payload.history, settings, payload_mass, problem.name,
                                               id(problem)))).hexdigest()
    started = time.perf_counter()
    nominal = _fly(payload, -1, {})          # also builds (and compiles) the model once here
    seeds = np.random.SeedSequence(seed).spawn(runs)
    jobs = [(k, draw_inputs(problem, np.random.default_rng(s))) for k, s in enumerate(seeds)]
    batches = [jobs[k:k + BATCH] for k in range(0, runs, BATCH)]
    bar = _Progress(runs, progress)
    try:
        if scheduler is not None:
            outcomes, used = _run_dask(payload, batches, scheduler, bar)
        else:
            used = workers or os.cpu_count() or 1
            outcomes = _run_local(payload, batches, used, bar)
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


def _run_local(payload, batches, workers: int, bar: _Progress) -> list[dict]:
    outcomes = []
    if workers <= 1:
        for batch in batches:
            outcomes += _fly_batch(payload, batch)
            bar.update(len(batch))
        return outcomes
    with ProcessPoolExecutor(max_workers=workers, initializer=_init_local, initargs=(payload,)) as pool:
        futures = {pool.submit(_local_batch, batch): len(batch) for batch in batches}
        for future in as_completed(futures):
            outcomes += future.result()
            bar.update(futures[future])
    return outcomes


def _run_dask(payload, batches, scheduler, bar: _Progress) -> tuple[list[dict], str]:
    try:
        from distributed import Client, as_completed as dask_completed
    except ImportError:   # pragma: no cover - the extra is not installed
        raise RuntimeError("a Dask scheduler needs the 'distributed' extra: "
                           "pip install 'ascentopt[distributed]'") from None
    own = not hasattr(scheduler, "submit")
    address = getattr(scheduler, "scheduler_address", scheduler)
    if own:
        _probe(address)
    client = Client(address, timeout=30) if own else scheduler
    try:
        shared = client.scatter(payload, broadcast=True)
        futures = client.map(_fly_batch, [shared] * len(batches), batches, pure=False)
        sizes = {f.key: len(b) for f, b in zip(futures, batches)}
        outcomes = []
        for future in dask_completed(futures):
            outcomes += future.result()
            bar.update(sizes[future.key])
        info = client.scheduler_info()
    finally:
        if own:
            client.close()
    return outcomes, f"dask ({len(info.get('workers', {}))} workers at {info.get('address', address)})"


def _probe(address: str, timeout: float = 5.0) -> None:
    """Fail fast (OSError) when a tcp:// scheduler address does not accept connections
    (the Dask client would retry for its whole timeout)."""
    import socket
    from urllib.parse import urlsplit
    if not isinstance(address, str) or not address.startswith("tcp://"):
        return
    parts = urlsplit(address)
    if parts.hostname is None or parts.port is None:
        raise OSError(f"not a scheduler address (tcp://host:port): {address}")
    with socket.create_connection((parts.hostname, parts.port), timeout=timeout):
        pass


# =============================================================================================
# sizing a flight-performance reserve from a campaign
# =============================================================================================

def propellant_needed(problem, sample: dict, reserve: float | None = None) -> float | None:
    """kg of last-burn propellant a flown sample needed beyond what the plan burns (None for a
    failed sample). A sample that burned out short of the target energy needed the plan's
    ``reserve`` (default: the mission's) plus the propellant that would have given the missing
    speed, dv = (target energy - energy) / speed, through the rocket equation at its burn-out mass
    and dispersed exhaust speed: m (exp(dv / c) - 1). One that cut off on the energy needed the
    reserve less the propellant it had left (negative: it had more than the plan's reserve)."""
    if "insertion" not in sample:
        return None
    reserve = problem.propellant_reserve if reserve is None else reserve
    if sample.get("cutoff") != "burn-out":
        return reserve - sample["propellant_margin_kg"]
    insertion, inputs = sample["insertion"], sample.get("inputs", {})
    mu = problem.earth.mu
    shortfall = (-mu / (2 * problem.target.semi_major_axis) + mu / (2 * insertion["a_m"])) / insertion["speed_m_s"]
    thrust = flow = 0.0          # dispersed last burn: thrust x k_T, flow x k_T / k_I
    for name in problem.phases[-1].burning:
        element = problem.vehicle.element(name)
        k_thrust = 1.0 + inputs.get(f"thrust[{name}]", 0.0)
        k_isp = 1.0 + inputs.get(f"isp[{name}]", 0.0)
        thrust += element.vacuum_thrust * k_thrust
        flow += element.mass_flow * k_thrust / k_isp
    exhaust = thrust / flow
    return reserve + insertion["mass_kg"] * math.expm1(max(shortfall, 0.0) / exhaust)


def size_propellant_reserve(problem, result: MonteCarloResult, sigmas: float = 3.0) -> dict:
    """A flight-performance reserve for the last burn from a campaign: statistics of every flown
    sample's :func:`propellant_needed` and the reserve that covers ``sigmas`` standard deviations
    above their mean (``reserve_kg``, not below zero), beside the empirical 99.7th percentile."""
    needed = [n for n in (propellant_needed(problem, s) for s in result.samples) if n is not None]
    if len(needed) < 2:
        raise ValueError("sizing a reserve needs at least two flown samples")
    stats = _stats(needed)
    return {"samples": len(needed), "sigmas": float(sigmas), "mean_kg": stats["mean"],
            "std_kg": stats["std"], "max_kg": stats["max"],
            "percentile_99_7_kg": float(np.percentile(needed, 99.7)),
            "reserve_kg": max(stats["mean"] + sigmas * stats["std"], 0.0),
            "campaign_reserve_kg": problem.propellant_reserve}


# =============================================================================================
# statistics, JSON, plots
# =============================================================================================

def _stats(values) -> dict:
    values = np.asarray(values, float)
    if values.size == 0:
        return {}
    std = float(values.std(ddof=1)) if values.size > 1 else 0.0
    mean = float(values.mean())
    return {"mean": mean, "std": std, "three_sigma": 3 * std, "mean_minus_three_sigma": mean - 3 * std,
            "mean_plus_three_sigma": mean + 3 * std, "min": float(values.min()), "max": float(values.max())}


def _summarise(samples: list[dict], runs: int) -> dict:
    flown = [s for s in samples if "insertion_error" in s]
    counts = {status: sum(s["status"] == status for s in samples) for status in ("inserted", "missed", "failed")}
    return {"inserted_fraction": counts["inserted"] / max(runs, 1), "inserted": counts["inserted"],
            "missed": counts["missed"], "failures": counts["failed"],
            "insertion_error": {k: _stats([s["insertion_error"][k] for s in flown]) for k in _ERRORS},
            "propellant_margin_kg": _stats([s["propellant_margin_kg"] for s in flown]),
            "max_q_kpa": _stats([s["max_q_kpa"] for s in flown]),
            "max_q_alpha_kpa_deg": _stats([s["max_q_alpha_kpa_deg"] for s in flown]),
            "max_alpha_deg": _stats([s["max_alpha_deg"] for s in flown]),
            "max_gimbal_deg": _stats([s["max_gimbal_deg"] for s in flown])}


def _jsonable(value):
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _save_dispersion_plot(result: MonteCarloResult, path: Path) -> Path:
    """Histograms of the four insertion errors (tolerances dashed), altitude vs speed error,
    and the propellant margin."""
    from matplotlib.patches import Rectangle

    from .plotting import new_figure, save_figure

    flown = [s for s in result.samples if "insertion_error" in s]
    inserted = np.array([s["status"] == "inserted" for s in flown], bool)
    errors = {k: np.array([s["insertion_error"][k] for s in flown]) for k in _ERRORS}
    fig, axes = new_figure(3, 2, figsize=(11, 10))
    labels = {"altitude_km": "altitude error [km]", "speed_m_s": "speed error [m/s]",
              "flight_path_angle_deg": "flight-path angle error [deg]",
              "inclination_deg": "inclination error [deg]"}
    for ax, key in zip(axes.ravel()[:4], _ERRORS):
        if errors[key].size:
            ax.hist(errors[key], bins=min(40, max(5, errors[key].size // 5)), color="tab:blue", alpha=0.8)
        for sign in (1, -1):
            ax.axvline(sign * result.tolerances[key], color="tab:red", ls="--", lw=1)
        ax.set_xlabel(labels[key])
        ax.set_ylabel("samples")
        ax.grid(True, alpha=0.3)
    ax = axes[2, 0]
    if flown:
        ax.scatter(errors["altitude_km"][inserted], errors["speed_m_s"][inserted], s=8, label="inserted")
        ax.scatter(errors["altitude_km"][~inserted], errors["speed_m_s"][~inserted], s=8, c="tab:red",
                   label="missed")
        ax.legend(fontsize=7)
    ax.add_patch(Rectangle((-result.tolerances["altitude_km"], -result.tolerances["speed_m_s"]),
                           2 * result.tolerances["altitude_km"], 2 * result.tolerances["speed_m_s"],
                           fill=False, ec="tab:red", ls="--"))
    ax.set_xlabel(labels["altitude_km"])
    ax.set_ylabel(labels["speed_m_s"])
    ax.grid(True, alpha=0.3)
    ax = axes[2, 1]
    margins = [s["propellant_margin_kg"] for s in flown]
    if margins:
        ax.hist(margins, bins=min(40, max(5, len(margins) // 5)), color="tab:green", alpha=0.8)
    ax.set_xlabel("propellant left at cut-off [kg]")
    ax.set_ylabel("samples")
    ax.grid(True, alpha=0.3)
    fig.suptitle(f"{result.problem_name}: {result.runs} samples, "
                 f"{100 * result.inserted_fraction:.1f} % inserted, {result.failures} failed")
    fig.tight_layout()
    return save_figure(fig, path, dpi=90)
