"""Newton iterative design of an ascent (seed 001, Chen Kejun, eqs 12-23).

The steering program of :mod:`ascentopt.engineering.newton_law` has a few free numbers; Newton's
method with finite-difference Jacobians picks them so that the forward-simulated flight meets

- the orbit inclination i* (unknown: the launch azimuth psi_0, eqs 12-15), when the target sets
  one. Start: eq. (15) corrected for the Earth's rotation (the azimuth of v_orbit - v_pad, which
  is where an inertially fixed thrust azimuth must point); ``azimuth_start="eq15"`` for eq. (15).
  At i = latitude (Delta III) psi_0 = 90 deg exactly and di/dpsi_0 = 0: psi_0 is then fixed and i
  only checked;
- the stage-1 cut-off flight-path angle theta_1k* (unknown: alpha_m of eq. 8, eqs 16-18), a design
  input: the inertial flight-path angle above the local horizontal at the end of stage 1;
- the flight-path angle theta_k* and radius r_k* at cut-off, the final burn being cut when the
  inertial speed reaches v_k* (eqs 19-23). Unknowns: the two upper-stage pitch rates of eq. (10)
  or, when a free coast precedes the final burn (the thesis vehicle), the pitch rate of the burn(s)
  before the coast and the coast length (= the final stage's ignition time); the final burn then
  pitches at a fixed rate (default v*/r*) from the prograde direction at ignition.

Targets (:func:`~.newton_law.injection_target`): circular orbits are entered at their radius with
v* = sqrt(mu / r*), theta* = 0; elliptic ones at perigee (r_p, vis-viva speed, theta* = 0) or at the
target's ``insertion_altitude``; (r, v, theta) then fix a and e. When the target also fixes the
argument of perigee of an elliptic orbit (``kind = "elements"``, e >= 0.01, no insertion altitude or
flight-path angle of its own; Delta III), the point of the ellipse where the burn is cut becomes one
more unknown: its true anomaly nu* sets (r*, v*, theta*) and the cut-off speed, and solves
omega = omega* (the flight lands at an argument of latitude u; omega = u - nu). RAAN is not
targeted (it follows from the launch time and the azimuth).

The paper solves the groups one at a time (psi_0, then alpha_m, then the two rates); here all
unknowns take one joint Newton step per iteration with one forward-difference Jacobian (n + 1
simulations for n unknowns). The stage-1 rows have exact zeros in the upper-stage columns, so the
joint step contains the paper's sequential ones; once theta_1k is settled, alpha_m is frozen (see
:meth:`_Design._active`). Steps are capped per unknown and halved (at most three times) while
they do not reduce the largest residual measured in Table-1 tolerances. Starting values: see
:func:`design_newton`.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..mission.targets import TARGET_KINDS
from ..orbit import launch_azimuth, launch_azimuth_rotating
from ..simulate.forward import FlightModel, simulate
from .newton_law import (NewtonSteering, ProgramLayout, ProgramSettings, TrajectoryAborted, VerticalLaw,
                         flight_path_angle, injection_target, merge_flight, time_to_apogee)

__all__ = ["TOLERANCES", "NewtonResult", "design_newton", "propellant_margin",
           "write_newton_report", "forward_difference_jacobian", "default_stage1_cutoff_fpa"]

#: seed 001 Table 1: accuracies required of the design (the argument of perigee, which the paper
#: does not target, gets the accuracy of its other angles)
TOLERANCES = {"inclination_deg": 0.01, "flight_path_angle_deg": 0.01, "speed_m_s": 0.01,
              "radius_m": 0.5, "stage1_flight_path_angle_deg": 0.01, "argument_of_perigee_deg": 0.01}
#: smallest target eccentricity whose argument of perigee the design targets (below it the
#: perigee direction is ill-defined)
ARGP_MIN_ECCENTRICITY = 0.01
#: Mach number that ends the program turn by default ("just before transonic")
TURN_END_MACH = 0.8
#: default a (t2 - t1): alpha(t2) = 4 e^-5 (1 - e^-5) alpha_m = 0.027 alpha_m
TURN_DECAY = 5.0
#: default t3: the zero-alpha turn lasts until the dynamic pressure, past its peak, is below this, Pa
DENSE_ATMOSPHERE_Q = 5e3
#: step halvings tried when a Newton step does not reduce the largest scaled residual
HALVINGS = 3
_DEG = math.pi / 180.0
#: unknown -> (reported name, factor SI -> reported, finite-difference step SI, largest step SI)
_UNKNOWNS = {
    "azimuth": ("azimuth_deg", 1 / _DEG, 1e-5, 5 * _DEG),
    "alpha_m": ("alpha_m_deg", 1 / _DEG, 1e-5, 5 * _DEG),
    "rate_1": ("pitch_rate_1_deg_s", 1 / _DEG, 1e-6, 0.2 * _DEG),
    "rate_2": ("pitch_rate_2_deg_s", 1 / _DEG, 1e-6, 0.2 * _DEG),
    "coast": ("coast_s", 1.0, 1e-2, 100.0),
    "anomaly": ("insertion_true_anomaly_deg", 1 / _DEG, 1e-5, 5 * _DEG),
}
#: residual -> factor SI -> reported unit (the names of TOLERANCES)
_RESIDUALS = {"inclination_deg": 1 / _DEG, "stage1_flight_path_angle_deg": 1 / _DEG,
              "flight_path_angle_deg": 1 / _DEG, "radius_m": 1.0, "speed_m_s": 1.0,
              "argument_of_perigee_deg": 1 / _DEG}


def forward_difference_jacobian(func, x, f0, steps) -> np.ndarray:
    """Eqs (14), (18), (23): ``J[:, j] = (func(x + steps[j] e_j) - f0) / steps[j]`` (numpy arrays).

    (Eq. 23 perturbs the unknowns cumulatively; one at a time is the same to first order.)
    """
    x, f0 = np.asarray(x, dtype=float), np.asarray(f0, dtype=float)
    jac = np.empty((f0.size, x.size))
    for j, h in enumerate(steps):
        xj = x.copy()
        xj[j] += h
        jac[:, j] = (np.asarray(func(xj), dtype=float) - f0) / h
    return jac


def targets_perigee_direction(problem) -> bool:
    """Whether the design also targets the argument of perigee (see the module docstring)."""
    target = problem.target
    return (TARGET_KINDS[target.kind].orients_orbit and target.argument_of_perigee is not None
            and target.eccentricity >= ARGP_MIN_ECCENTRICITY and target.insertion_radius is None
            and target.flight_path_angle is None)


def default_stage1_cutoff_fpa(problem) -> float:
    """Default theta_1k* (deg): a lofted first stage for a short burn, a flatter one for a long burn.

    ``theta_1k* = 4 + 1350 / t_1k`` deg (t_1k the stage-1 cut-off time in s), within [5, 35] deg:
    60 s (thesis vehicles) gives 26.5 deg, 261 s (Delta III) 9.2 deg, near the optimal ascents'
    values (26.2, 30.9 and 8.1 deg) and near the best final mass this program reaches on these
    missions (an empirical fit to these two vehicle classes: set it for other vehicles).
    """
    cutoff = ProgramLayout.for_problem(problem).stage1_cutoff
    return min(max(4.0 + 1350.0 / cutoff, 5.0), 35.0)


@dataclass
class NewtonResult:
    """Outcome of :func:`design_newton`. ``parameters``: every number of the program (units in the
    names); ``history``: one entry per iteration (0 = the start) with unknowns and residuals;
    ``flight``/``insertion``: the final (or, not converged, the last) iterate's flight."""

    converged: bool
    message: str
    iterations: int
    simulations: int
    parameters: dict
    history: list[dict]
    payload_kg: float
    flight: object | None
    insertion: object | None
    residuals: dict = field(default_factory=dict)
    targets: dict = field(default_factory=dict)
    tolerances: dict = field(default_factory=dict)
    loads: dict = field(default_factory=dict)
    unknowns: tuple = ()
    problem_name: str = ""
    run_seconds: float = 0.0
    #: kg of propellant the last burn still holds at cut-off beyond its reserve (None: no flight)
    propellant_margin_kg: float | None = None
    #: the designs of :func:`design_newton_max_payload`: [{"payload_kg", "converged",
    #: "propellant_margin_kg"}, ...] (empty for a single design)
    payload_search: list = field(default_factory=list)
    #: the theta_1k* tried by :func:`design_newton`: [{"stage1_cutoff_fpa_deg", "converged"}, ...]
    stage1_fpa_scan: list = field(default_factory=list)

    @property
    def unknown_values(self) -> dict:
        """The iterated unknowns of the design, by reported name (as ``initial`` takes them)."""
        return {name: self.parameters[name] for name in (_UNKNOWNS[k][0] for k in self.unknowns)
                if name in self.parameters}

    def to_dict(self) -> dict:
        insertion = self.insertion.to_dict() if self.insertion is not None else None
        return {
            "method": "newton iterative design (Chen Kejun, seed 001)",
            "problem": self.problem_name, "converged": self.converged, "message": self.message,
            "iterations": self.iterations, "simulations": self.simulations,
            "setup_simulations": self.history[0]["simulations"] if self.history else self.simulations,
            "run_seconds": self.run_seconds, "payload_kg": self.payload_kg,
            "propellant_margin_kg": self.propellant_margin_kg, "payload_search": self.payload_search,
            "stage1_fpa_scan": self.stage1_fpa_scan,
            "unknowns": [_UNKNOWNS[k][0] for k in self.unknowns],
            "parameters": self.parameters, "targets": self.targets, "tolerances": self.tolerances,
            "residuals": self.residuals,
            "insertion": insertion if self.converged else None,
            "last_iterate": None if self.converged else {"insertion": insertion},
            "loads": self.loads,
            "events": [{"event": name, "time_s": t} for name, t in (self.flight.events if self.flight else [])],
            "history": self.history,
        }


def propellant_margin(problem, flight) -> float:
    """kg of propellant ``flight`` still holds at insertion beyond the last burn's
    flight-performance reserve; negative when the flight burned into the reserve."""
    return problem.propellant_left(flight.insertion.mass, flight.payload_mass) - problem.propellant_reserve


def write_newton_report(result: NewtonResult, out_dir) -> list[Path]:
    """Write ``out_dir/newton.json`` and, with a flight, ``out_dir/newton.png`` (altitude, speed,
    flight-path angle and pitch against time); return the paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "newton.json"
    path.write_text(json.dumps(result.to_dict(), indent=2))
    paths = [path]
    if result.flight is not None and result.flight.phases:
        from ..plotting import save_figure, trajectory_figure
        panels = (("altitude", 1e-3, "altitude [km]"), ("inertial_speed", 1.0, "inertial speed [m/s]"),
                  ("flight_path_angle", 1.0, "flight-path angle [deg]"), ("pitch", 1.0, "pitch (launch frame) [deg]"))
        state = f"converged in {result.iterations} iterations" if result.converged else "NOT converged"
        fig = trajectory_figure(result.flight.phases, f"{result.problem_name}: Newton design, {state}", panels)
        paths.append(save_figure(fig, out / "newton.png", dpi=90))
    return paths


def design_newton(problem, *, payload_mass: float | None = None,
                  stage1_cutoff_fpa_deg: float | None = None,
                  t1_s: float | None = None, t2_s: float | None = None, t3_s: float | None = None,
                  a_per_s: float | None = None, final_pitch_rate_deg_s: float | None = None,
                  rate_split_s: float | None = None, initial: dict | None = None,
                  azimuth_start: str = "rotating", max_iterations: int = 8,
                  tolerances: dict | None = None, verbose: bool = False) -> NewtonResult:
    """Newton iterative design of ``problem``'s ascent (see the module docstring).

    ``payload_mass`` (kg) defaults to the mission's. ``stage1_cutoff_fpa_deg``: theta_1k* (default
    :func:`default_stage1_cutoff_fpa`). Program settings [defaults]: ``t1_s`` end of the vertical
    rise [the mission's vertical_rise_time, at least 5 s]; ``t2_s`` end of the program turn [when
    a vertical flight of stage 1 reaches Mach 0.8]; ``t3_s`` end of the zero-alpha gravity turn,
    the pitch is then held to stage-1 cut-off [when the dynamic pressure, past its peak, falls
    below 5 kPa in a stage-1 flight with the starting alpha_m; the cut-off if it does not];
    ``a_per_s`` eq. (8) [5 / (t2 - t1)]; ``final_pitch_rate_deg_s`` the pitch rate of the burn
    after a free coast [v*/r*, the target's orbital rate]; ``rate_split_s`` time after ignition of
    a single upper burn at which rate_1 gives way to rate_2 [half its maximum duration].

    ``initial``: starting values by reported name (``azimuth_deg``, ``alpha_m_deg``,
    ``pitch_rate_1_deg_s``, ``pitch_rate_2_deg_s``, ``coast_s``, ``insertion_true_anomaly_deg``).
    Defaults: alpha_m from stage-1 flights at 0.25, 0.5, 1, 2, ... deg until theta_1k drops below
    theta_1k* (interpolated); rates v*/r*, or, before a free coast, the one that halves the
    stage-1 cut-off pitch over the burns before it; the coast length that ignites at the apogee of
    the coasting arc; the insertion at perigee (true anomaly 0).
    ``tolerances`` overrides entries of :data:`TOLERANCES`. Never raises for mission reasons: an
    unreachable target gives ``converged=False`` and a message.

    Without ``stage1_cutoff_fpa_deg``, a design that does not converge with the default theta_1k*
    is tried again with theta_1k* 5, 10, 15 and 20 deg steeper, then 3 deg flatter (the paper's
    theta_1k* is a designer's choice; the default fits low insertions): the first that converges
    is returned, with every try in ``stage1_fpa_scan``. Delta III flown to a 633 km circular
    orbit does not converge at the default 9.2 deg (the cut-off radius stays 6.4 km low) and does
    at 14.2 deg.
    """
    options = dict(payload_mass=payload_mass, t1_s=t1_s, t2_s=t2_s, t3_s=t3_s, a_per_s=a_per_s,
                   final_pitch_rate_deg_s=final_pitch_rate_deg_s, rate_split_s=rate_split_s,
                   initial=initial, azimuth_start=azimuth_start, max_iterations=max_iterations,
                   tolerances=tolerances, verbose=verbose)
    if stage1_cutoff_fpa_deg is not None:
        return _design_once(problem, stage1_cutoff_fpa_deg=stage1_cutoff_fpa_deg, **options)
    started = time.perf_counter()
    try:
        default = default_stage1_cutoff_fpa(problem)
    except ValueError:          # a layout the program does not fit: the one design says why
        return _design_once(problem, stage1_cutoff_fpa_deg=None, **options)
    first = result = _design_once(problem, stage1_cutoff_fpa_deg=default, **options)
    scan = [{"stage1_cutoff_fpa_deg": default, "converged": first.converged}]
    for offset in STAGE1_FPA_OFFSETS:
        if result.converged:
            break
        fpa = default + offset
        if not STAGE1_FPA_RANGE[0] <= fpa <= STAGE1_FPA_RANGE[1]:
            continue
        result = _design_once(problem, stage1_cutoff_fpa_deg=fpa, **options)
        scan.append({"stage1_cutoff_fpa_deg": fpa, "converged": result.converged})
    if not result.converged:
        result = first                    # the default's failure explains itself best
    elif len(scan) > 1:
        result.message += (f" with theta_1k* {result.targets['stage1_flight_path_angle_deg']:.1f} deg "
                           f"(the default {default:.1f} deg did not converge)")
    result.stage1_fpa_scan = scan
    result.run_seconds = time.perf_counter() - started
    return result


#: theta_1k* tried, relative to the default (deg), when the default design does not converge
STAGE1_FPA_OFFSETS = (5.0, 10.0, 15.0, 20.0, -3.0)
#: ... within these bounds (deg)
STAGE1_FPA_RANGE = (5.0, 45.0)


def _design_once(problem, *, payload_mass, stage1_cutoff_fpa_deg, t1_s, t2_s, t3_s, a_per_s,
                 final_pitch_rate_deg_s, rate_split_s, initial, azimuth_start, max_iterations,
                 tolerances, verbose) -> NewtonResult:
    """One Newton design with a given theta_1k* (see :func:`design_newton`)."""
    started = time.perf_counter()
    payload = problem.vehicle.payload_mass if payload_mass is None else float(payload_mass)
    design = _Design(problem, payload, dict(TOLERANCES, **(tolerances or {})))
    try:
        design.setup(stage1_cutoff_fpa_deg, (t1_s, t2_s, t3_s, a_per_s), final_pitch_rate_deg_s,
                     rate_split_s, initial or {}, azimuth_start)
    except TrajectoryAborted as exc:
        return design.result(False, f"the starting trajectory falls back to the ground ({exc}): the target "
                                    f"is probably out of reach of this vehicle with {payload:g} kg of payload; "
                                    "otherwise give other starting values (initial=...)", started)
    except ValueError as exc:     # ModelError / ProblemError are ValueErrors
        return design.result(False, f"no Newton design possible: {exc}", started)
    return design.iterate(max_iterations, verbose, started)


class _Design:
    """One design run: set-up (defaults and starting values), evaluation, iteration, reporting."""

    def __init__(self, problem, payload: float, tol: dict):
        self.problem, self.payload, self.tol = problem, payload, tol
        self.history: list[dict] = []
        self.simulations = 0
        self.keys: tuple = ()
        self.settings = None
        self.layout = None
        self.targets: dict = {}

    # -- set-up ----------------------------------------------------------------------------
    def setup(self, fpa1_deg, times, final_rate_deg, split, initial: dict, azimuth_start: str) -> None:
        problem = self.problem
        self.layout = layout = ProgramLayout.for_problem(problem)
        earth, target, site = problem.earth, problem.target, problem.launch_site
        r_star, v_star, fpa_star = injection_target(problem)
        fpa1 = default_stage1_cutoff_fpa(problem) if fpa1_deg is None else float(fpa1_deg)
        self.targets = {"radius_m": r_star, "speed_m_s": v_star, "flight_path_angle_deg": fpa_star / _DEG,
                        "stage1_flight_path_angle_deg": fpa1}
        keys = []
        azimuth = site.azimuth
        if target.inclination is not None:
            self.targets["inclination_deg"] = target.inclination / _DEG
            azimuth = launch_azimuth(target.inclination, site.latitude)               # eq. (15)
            if abs(math.cos(target.inclination) / math.cos(site.latitude)) < 1 - 1e-9:
                keys.append("azimuth")
                if azimuth_start != "eq15":
                    azimuth = launch_azimuth_rotating(target.inclination, site.latitude, v_star,
                                                      earth.rotation_rate, earth.radius)
        keys += ["alpha_m", *layout.rate_unknowns()]
        if targets_perigee_direction(problem):
            keys.append("anomaly")
            self.targets["argument_of_perigee_deg"] = target.argument_of_perigee / _DEG
        self.keys = tuple(keys)

        t1, t2, t3, a = times
        cutoff = layout.stage1_cutoff
        t1 = max(site.vertical_rise_time, 5.0) if t1 is None else float(t1)
        t2 = self._mach_time(t1) if t2 is None else float(t2)
        a = TURN_DECAY / (t2 - t1) if a is None else float(a)
        t3_default = t3 is None
        t3 = cutoff if t3_default else float(t3)
        if not 0.0 <= t1 < t2 <= t3 <= cutoff or a <= 0:
            raise ValueError(f"program times must satisfy 0 <= t1 < t2 <= t3 <= t_1k = {cutoff:g} s "
                             f"and a > 0 (got t1 {t1:g}, t2 {t2:g}, t3 {t3:g}, a {a:g})")
        if layout.split_phase is not None:
            split = 0.5 * problem.phases[layout.split_phase].max_duration if split is None else float(split)
        self.settings = ProgramSettings(
            t1, t2, t3, a, v_star, azimuth, v_star / r_star if final_rate_deg is None else final_rate_deg * _DEG,
            split if layout.split_phase is not None else None,
            coast_durations={k: problem.phases[k].min_duration for k in layout.upper
                             if problem.phases[k].is_coast and not problem.phases[k].fixed})
        self._build()

        start = {k: initial[_UNKNOWNS[k][0]] / _UNKNOWNS[k][1] for k in self.keys if _UNKNOWNS[k][0] in initial}
        given = set(start)
        start.setdefault("azimuth", azimuth)
        start.setdefault("anomaly", 0.0)             # perigee injection
        if t3_default:         # from a gravity turn to cut-off with its own scanned alpha_m
            scanned = self._alpha_scan()
            dense_end = self._dense_atmosphere_end(scanned)
            if dense_end < cutoff - 1e-6:
                self.settings.t3 = max(dense_end, t2)
                self._build()
            elif "alpha_m" not in given:
                start["alpha_m"] = scanned
        if "alpha_m" not in start:
            start["alpha_m"] = self._alpha_scan()
        n1 = self._stage1_count()
        if layout.case == "split":
            start.setdefault("rate_1", v_star / r_star)
            start.setdefault("rate_2", v_star / r_star)
        else:
            if "rate_1" not in given:
                law = self._partial_flight(start, n1)
                burning = sum(p.duration for k, p in enumerate(problem.phases)
                              if layout.rate_keys.get(k) == "rate_1" and p.fixed)
                start["rate_1"] = 0.5 * law.elevation(n1 - 1, law.last_time, law.last_state) / max(burning, 1.0)
            if "coast" not in given:
                law = self._partial_flight(start, n1 + layout.upper.index(layout.ignition_coast))
                coast = problem.phases[layout.ignition_coast]
                start["coast"] = min(max(time_to_apogee(law.last_state, earth.mu), coast.min_duration + 1.0),
                                     coast.max_duration - 1.0)
        self.x = np.array([start[k] for k in self.keys])

    def _build(self) -> None:
        """The split mission and its compiled model for the current settings."""
        self.sim_problem, self.segments = self.layout.split_problem(self.problem, self.settings)
        self.model = FlightModel(self.sim_problem)

    def _stage1_count(self) -> int:
        return len(self.segments) - len(self.layout.upper)

    def _partial_flight(self, values: dict, phases: int, record: bool = False):
        """The law after a flight of the first ``phases`` phases of the split mission (the flight is
        ``law.flight``, its final state ``law.last_state``)."""
        partial = replace(self.sim_problem, phases=self.sim_problem.phases[:phases])
        law = NewtonSteering(partial, self.layout, self.settings, self.segments[:phases],
                             self.model.launch_frame, self.values_of(values))
        self.simulations += 1
        law.flight = simulate(partial, law, payload_mass=self.payload, model=self.model, record=record)
        return law

    def _mach_time(self, t1: float) -> float:
        """When a vertical flight of stage 1 reaches Mach 0.8, within [t1 + 5 s, t_1k]."""
        stage1 = replace(self.problem, phases=self.problem.phases[:len(self.layout.stage1)])
        flight = simulate(stage1, VerticalLaw(), payload_mass=self.payload, record=True)
        self.simulations += 1
        t = np.concatenate([p.series["time"] for p in flight.phases])
        mach = np.concatenate([p.series["mach"] for p in flight.phases])
        hits = np.nonzero(mach >= TURN_END_MACH)[0]
        if not hits.size or hits[0] == 0:
            return self.layout.stage1_cutoff
        j = hits[0]
        crossing = float(np.interp(TURN_END_MACH, mach[j - 1:j + 1], t[j - 1:j + 1]))
        return min(max(crossing, t1 + 5.0), self.layout.stage1_cutoff)

    def _alpha_scan(self) -> float:
        """Starting alpha_m (the paper's "empirical value"): stage-1 flights at alpha_m = 0.25, 0.5,
        1, 2, ... deg until theta_1k falls below theta_1k*, then linear interpolation."""
        goal = self.targets["stage1_flight_path_angle_deg"] * _DEG
        previous = (0.0, math.pi / 2)          # alpha_m = 0: a vertical climb
        alpha = 0.25 * _DEG
        while alpha < 64 * _DEG:
            try:
                fpa = flight_path_angle(self._partial_flight({"alpha_m": alpha}, self._stage1_count()).last_state)
            except TrajectoryAborted:
                fpa = -math.pi / 2
            if fpa <= goal:
                (a0, f0), (a1, f1) = previous, (alpha, fpa)
                return a0 + (a1 - a0) * (f0 - goal) / (f0 - f1)
            previous = (alpha, fpa)
            alpha *= 2.0
        return previous[0]

    def _dense_atmosphere_end(self, alpha_m: float) -> float:
        """Default t3: when, past its peak, the dynamic pressure of the stage-1 flight with
        ``alpha_m`` (gravity turn to cut-off) falls below DENSE_ATMOSPHERE_Q (t_1k if never)."""
        try:
            flight = self._partial_flight({"alpha_m": alpha_m}, self._stage1_count(), record=True).flight
        except TrajectoryAborted:
            return self.layout.stage1_cutoff
        t = np.concatenate([p.series["time"] for p in flight.phases])
        q = np.concatenate([p.series["dynamic_pressure"] for p in flight.phases])
        peak = int(np.argmax(q))
        below = np.nonzero(q[peak:] < DENSE_ATMOSPHERE_Q)[0]
        if not below.size:
            return self.layout.stage1_cutoff
        j = peak + int(below[0])
        return float(np.interp(DENSE_ATMOSPHERE_Q, [q[j], q[j - 1]], [t[j], t[j - 1]]))

    # -- evaluation --------------------------------------------------------------------------
    def values_of(self, given: dict) -> dict:
        values = {"azimuth": self.settings.azimuth, **given}
        if "anomaly" in given:     # the point of the target ellipse, and its speed as the cut-off
            values["injection_target"] = injection_target(self.problem, given["anomaly"])
            values["cutoff_speed"] = values["injection_target"][1]
        return values

    def injection_targets(self, values: dict) -> tuple[float, float, float]:
        """(r*, v*, theta*) for ``values`` (of :meth:`values_of`): fixed, or moved along the
        target ellipse."""
        if "injection_target" in values:
            return values["injection_target"]
        t = self.targets
        return t["radius_m"], t["speed_m_s"], t["flight_path_angle_deg"] * _DEG

    def evaluate(self, x, record: bool = False):
        """Residuals (SI) and flight of the unknowns ``x``; None if the flight was aborted."""
        values = self.values_of(dict(zip(self.keys, map(float, x))))
        law = NewtonSteering(self.sim_problem, self.layout, self.settings, self.segments,
                             self.model.launch_frame, values)
        self.simulations += 1
        try:
            flight = simulate(self.sim_problem, law, payload_mass=self.payload, model=self.model, record=record)
        except (TrajectoryAborted, ArithmeticError):
            return None
        ins = flight.insertion
        stage1_end = law.starts[self._stage1_count()][1]
        r_star, v_star, fpa_star = self.injection_targets(values)
        res = {"stage1_flight_path_angle_deg": flight_path_angle(stage1_end)
               - self.targets["stage1_flight_path_angle_deg"] * _DEG,
               "flight_path_angle_deg": ins.flight_path_angle - fpa_star,
               "radius_m": float(np.linalg.norm(law.last_state[0:3])) - r_star,
               "speed_m_s": ins.speed - v_star}
        if "inclination_deg" in self.targets:
            res["inclination_deg"] = ins.inclination - self.targets["inclination_deg"] * _DEG
        if "anomaly" in values:
            miss = ins.argument_of_perigee - self.targets["argument_of_perigee_deg"] * _DEG
            res["argument_of_perigee_deg"] = math.remainder(miss, 2 * math.pi)
        return {"residuals": res, "flight": flight, "insertion": ins}

    def _equation_names(self) -> list[str]:
        return (["inclination_deg"] if "azimuth" in self.keys else []) + \
            ["stage1_flight_path_angle_deg", "flight_path_angle_deg", "radius_m"] + \
            (["argument_of_perigee_deg"] if "anomaly" in self.keys else [])

    def equations(self, out, names) -> np.ndarray:
        return np.array([out["residuals"][n] for n in names])

    def merit(self, out) -> float:
        """Largest controlled residual in units of its tolerance (inf for an aborted flight)."""
        if out is None:
            return math.inf
        return max(abs(out["residuals"][k]) * _RESIDUALS[k] / self.tol[k] for k in self._equation_names())

    def accuracy(self, out) -> float:
        """Largest residual over its tolerance, the cut-off speed (and an inclination checked but
        not iterated) included: the design has converged when this is <= 1."""
        return max(abs(v) * _RESIDUALS[k] / self.tol[k] for k, v in out["residuals"].items())

    # -- Newton ------------------------------------------------------------------------------
    def iterate(self, max_iterations: int, verbose: bool, started: float) -> NewtonResult:
        steps = np.array([_UNKNOWNS[k][2] for k in self.keys])
        caps = np.array([_UNKNOWNS[k][3] for k in self.keys])
        low, high = self._bounds()
        x = np.clip(self.x, low, high)
        out = self.evaluate(x)
        if out is None:
            return self.result(False, "the starting trajectory falls back to the ground; give other "
                                      "starting values (initial=...) or another theta_1k*", started)
        merit = self.merit(out)
        self._record(0, x, out, None, [])
        iteration = 0
        while merit > 1.0 and iteration < max_iterations:   # merit <= 1 < accuracy: out of reach
            active, names = self._active(out)
            f0 = self.equations(out, names)
            jac = self._jacobian(x, f0, names, active, steps, high)
            if jac is None:
                return self.result(False, "a finite-difference trajectory falls back to the ground",
                                   started, x, out, iteration)
            scale = np.array([self.tol[n] / _RESIDUALS[n] for n in names])
            step = np.zeros_like(x)
            step[active] = caps[active] * np.linalg.lstsq(jac * caps[active][None, :] / scale[:, None],
                                                          -f0 / scale, rcond=1e-12)[0]
            step /= max(1.0, float(np.max(np.abs(step) / caps)))
            best, fraction = None, 1.0          # best = (merit, fraction, x, out)
            for _ in range(HALVINGS + 1):
                trial = np.clip(x + fraction * step, low, high)
                trial_out = self.evaluate(trial)
                if trial_out is not None and (best is None or self.merit(trial_out) < best[0]):
                    best = (self.merit(trial_out), fraction, trial, trial_out)
                if best is not None and best[0] < merit:
                    break
                fraction *= 0.5
            if best is None:
                return self.result(False, "every Newton step makes the trajectory fall back to the ground",
                                   started, x, out, iteration)
            iteration += 1
            merit, fraction, x, out = best
            self._record(iteration, x, out, fraction, [k for k, on in zip(self.keys, active) if on])
            if verbose:
                print(f"newton iteration {iteration}: {self.history[-1]}")
        final = self.evaluate(x, record=True)
        if final is None:      # a flight that was flown before: cannot happen
            return self.result(False, "the final trajectory could not be flown again", started, x, out, iteration)
        converged = self.accuracy(final) <= 1.0
        if "anomaly" in self.keys:         # report the point of the ellipse the design settled on
            r_star, v_star, fpa_star = self.injection_targets(self.values_of(dict(zip(self.keys, x))))
            self.targets.update({"radius_m": r_star, "speed_m_s": v_star, "flight_path_angle_deg": fpa_star / _DEG})
        message = (f"converged in {iteration} Newton iterations ({self.simulations} simulations): every "
                   "Table-1 accuracy met" if converged else self._failure_message(final, iteration))
        return self.result(converged, message, started, x, final, iteration)

    def _active(self, out):
        """Unknowns updated this iteration and the equations they solve. alpha_m moves only the
        stage-1 flight, which no other unknown but psi_0 affects: once theta_1k is within a tenth of
        its tolerance, alpha_m is frozen with its equation (moving it further would only feed the
        stage-1 integration noise, ~1e-7 rad or ~0.5 m at cut-off, into the upper-stage targets)."""
        name = "stage1_flight_path_angle_deg"
        settled = abs(out["residuals"][name]) * _RESIDUALS[name] <= 0.1 * self.tol[name]
        active = np.array([not (settled and k == "alpha_m") for k in self.keys])
        return active, [n for n in self._equation_names() if not (settled and n == name)]

    def _jacobian(self, x, f0, names, active, steps, high):
        """Eqs (14), (18), (23): forward differences, one column per active unknown (a backward
        difference at an upper bound or when the forward flight is aborted)."""
        columns = []
        for j in np.nonzero(active)[0]:
            sign = -1.0 if x[j] + steps[j] > high[j] else 1.0
            for h in (sign * steps[j], -sign * steps[j]):
                xj = x.copy()
                xj[j] += h
                out = self.evaluate(xj)
                if out is not None:
                    columns.append((self.equations(out, names) - f0) / h)
                    break
            else:
                return None
        return np.array(columns).T

    def _bounds(self):
        bounds = {"azimuth": (-2 * math.pi, 4 * math.pi), "alpha_m": (0.0, 45 * _DEG),
                  "rate_1": (-2 * _DEG, 2 * _DEG), "rate_2": (-2 * _DEG, 2 * _DEG),
                  "anomaly": (-45 * _DEG, 90 * _DEG)}
        if self.layout.ignition_coast is not None:
            coast = self.problem.phases[self.layout.ignition_coast]
            bounds["coast"] = (coast.min_duration + 0.05, coast.max_duration - 0.05)
        return tuple(np.array([bounds[k][i] for k in self.keys]) for i in (0, 1))

    def _failure_message(self, out, iteration: int) -> str:
        res = out["residuals"]
        if res["speed_m_s"] < -self.tol["speed_m_s"]:
            return (f"not converged after {iteration} Newton iterations: the final burn ends "
                    f"{-res['speed_m_s']:.2f} m/s short of the cut-off speed {self.targets['speed_m_s']:.2f} m/s "
                    f"(burn-out or the burn's maximum duration): the target is out of reach of this "
                    f"vehicle with {self.payload:g} kg of payload and this program")
        worst = max(res, key=lambda k: abs(res[k]) * _RESIDUALS[k] / self.tol[k])
        return (f"not converged after {iteration} Newton iterations: the {worst} residual "
                f"{res[worst] * _RESIDUALS[worst]:.4g} exceeds its tolerance {self.tol[worst]:g}")

    # -- reporting ---------------------------------------------------------------------------
    def _reported(self, x) -> dict:
        return {_UNKNOWNS[k][0]: float(v) * _UNKNOWNS[k][1] for k, v in zip(self.keys, x)}

    def _residuals(self, out) -> dict:
        return {k: float(v) * _RESIDUALS[k] for k, v in out["residuals"].items()}

    def _record(self, iteration, x, out, fraction, updated) -> None:
        self.history.append({"iteration": iteration, "simulations": self.simulations,
                             "unknowns": self._reported(x), "residuals": self._residuals(out),
                             "max_residual_over_tolerance": self.accuracy(out), "step_fraction": fraction,
                             "updated": [_UNKNOWNS[k][0] for k in updated]})

    def parameters(self, x) -> dict:
        if self.settings is None:
            return {}
        s = self.settings
        params = {"azimuth_deg": s.azimuth / _DEG, "t1_s": s.t1, "t2_s": s.t2, "t3_s": s.t3, "a_per_s": s.a,
                  "stage1_cutoff_s": self.layout.stage1_cutoff,
                  "stage1_cutoff_fpa_target_deg": self.targets["stage1_flight_path_angle_deg"],
                  "cutoff_speed_m_s": s.cutoff_speed}
        if x is not None and "anomaly" in self.keys:
            params["cutoff_speed_m_s"] = self.values_of(dict(zip(self.keys, x)))["cutoff_speed"]
        names = {"rate_1": "pitch_rate_1_deg_s", "rate_2": "pitch_rate_2_deg_s", None: "zero angle of attack"}
        if self.layout.case == "coast":
            params["final_pitch_rate_deg_s"] = s.final_rate / _DEG
            names["final_rate"] = "final_pitch_rate_deg_s (from the prograde direction at ignition)"
        if s.split_offset is not None:
            params["rate_split_after_ignition_s"] = s.split_offset
            names["rate_1"] = "pitch_rate_1_deg_s, then pitch_rate_2_deg_s after rate_split_after_ignition_s"
        if x is not None:
            params.update(self._reported(x))
        params["upper_stage_program"] = {self.problem.phases[k].name: names[key]
                                         for k, key in self.layout.rate_keys.items()}
        return params

    def loads(self, flight) -> dict:
        """Peak loads of the flight next to the mission's path limits (informative: the Newton
        method does not enforce them)."""
        if flight is None or not flight.phases:
            return {}
        def peak(name, where=None):
            return float(max(np.max(np.abs(p.series[name][where(p) if where else slice(None)]), initial=0.0)
                             for p in flight.phases))
        path = self.problem.path
        limits = {"max_dynamic_pressure_kPa": path.max_dynamic_pressure and path.max_dynamic_pressure / 1e3,
                  "max_q_alpha_kPa_deg": path.max_q_alpha and path.max_q_alpha / 1e3 / _DEG,
                  "max_axial_acceleration_g": path.max_axial_acceleration and path.max_axial_acceleration / 9.80665,
                  "max_pitch_rate_deg_s": path.max_pitch_rate and path.max_pitch_rate / _DEG}
        values = {"max_dynamic_pressure_kPa": peak("dynamic_pressure") / 1e3,
                  "max_q_alpha_kPa_deg": peak("q_alpha") / 1e3,
                  "max_axial_acceleration_g": peak("axial_acceleration"),
                  "max_pitch_rate_deg_s": peak("pitch_rate")}
        return {k: {"value": v, "mission_limit": limits[k]} for k, v in values.items()}

    def result(self, converged, message, started, x=None, out=None, iterations=0) -> NewtonResult:
        flight = merge_flight(out["flight"], self.problem, self.segments) if out and out["flight"].phases else None
        margin = propellant_margin(self.problem, flight) if flight is not None else None
        return NewtonResult(
            converged=converged, message=message, iterations=iterations, simulations=self.simulations,
            parameters=self.parameters(x), history=self.history, payload_kg=self.payload, flight=flight,
            insertion=out["insertion"] if out else None, residuals=self._residuals(out) if out else {},
            targets=self.targets, tolerances=self.tol, loads=self.loads(flight), unknowns=self.keys,
            problem_name=self.problem.name, run_seconds=time.perf_counter() - started,
            propellant_margin_kg=margin)
