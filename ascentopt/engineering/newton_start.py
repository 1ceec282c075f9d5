"""Setting up a Newton design: its unknowns and targets, the program's settings, starting values.

The settings a designer does not give are found by flying parts of the mission: the end of the
program turn when a vertical stage-1 flight reaches Mach 0.8, the end of the gravity turn when
the dynamic pressure has fallen below 5 kPa; the starting alpha_m by a scan of stage-1 flights
(the paper's "empirical value"), the starting rates and coast from the flight before them.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..orbit import launch_azimuth, launch_azimuth_rotating
from ..simulate.forward import simulate
from .newton_law import (
    ProgramLayout,
    ProgramSettings,
    TrajectoryAborted,
    VerticalLaw,
    flight_path_angle,
    injection_target,
    time_to_apogee,
)
from .newton_program import DEG, UNKNOWNS, NewtonProgram, default_stage1_cutoff_fpa, targets_perigee_direction

__all__ = ["DENSE_ATMOSPHERE_Q", "TURN_DECAY", "TURN_END_MACH", "set_up"]

#: Mach number that ends the program turn by default ("just before transonic")
TURN_END_MACH = 0.8
#: default a (t2 - t1): alpha(t2) = 4 e^-5 (1 - e^-5) alpha_m = 0.027 alpha_m
TURN_DECAY = 5.0
#: default t3: the zero-alpha turn lasts until the dynamic pressure, past its peak, is below this, Pa
DENSE_ATMOSPHERE_Q = 5e3


def set_up(program: NewtonProgram, fpa1_deg: float | None,
           times: tuple[float | None, float | None, float | None, float | None],
           final_rate_deg: float | None, split: float | None, initial: dict[str, float],
           azimuth_start: str) -> np.ndarray:
    """Fill in ``program`` (unknowns, targets, settings, split mission) and return the starting
    values of its unknowns (SI, in the order of ``program.keys``); the arguments are those of
    :func:`~.newton.design_newton`. Raises ValueError for settings the program cannot fly and
    TrajectoryAborted when a starting flight falls back to the ground."""
    azimuth = _choose_unknowns(program, fpa1_deg, azimuth_start)
    t3_default = _settle_settings(program, times, final_rate_deg, split, azimuth)
    return _starting_values(program, initial, azimuth, t3_default)


def _choose_unknowns(program: NewtonProgram, fpa1_deg: float | None, azimuth_start: str) -> float:
    """Targets and unknowns of the design; returns the launch azimuth to start from (rad)."""
    problem = program.problem
    program.layout = layout = ProgramLayout.for_problem(problem)
    earth, target, site = problem.earth, problem.target, problem.launch_site
    r_star, v_star, fpa_star = injection_target(problem)
    fpa1 = default_stage1_cutoff_fpa(problem) if fpa1_deg is None else float(fpa1_deg)
    program.targets = {"radius_m": r_star, "speed_m_s": v_star, "flight_path_angle_deg": fpa_star / DEG,
                       "stage1_flight_path_angle_deg": fpa1}
    keys = []
    azimuth = site.azimuth
    if target.inclination is not None:
        program.targets["inclination_deg"] = target.inclination / DEG
        azimuth = launch_azimuth(target.inclination, site.latitude)               # eq. (15)
        if abs(math.cos(target.inclination) / math.cos(site.latitude)) < 1 - 1e-9:
            keys.append("azimuth")
            if azimuth_start != "eq15":
                azimuth = launch_azimuth_rotating(target.inclination, site.latitude, v_star,
                                                  earth.rotation_rate, earth.radius)
    keys += ["alpha_m", *layout.rate_unknowns()]
    if targets_perigee_direction(problem):
        keys.append("anomaly")
        program.targets["argument_of_perigee_deg"] = target.argument_of_perigee / DEG
    program.keys = tuple(keys)
    return azimuth


def _settle_settings(program: NewtonProgram, times, final_rate_deg, split, azimuth: float) -> bool:
    """The program's settings and split mission; returns whether t3 is left to its default."""
    problem, layout = program.problem, program.layout
    r_star, v_star = program.targets["radius_m"], program.targets["speed_m_s"]
    t1, t2, t3, a = times
    cutoff = layout.stage1_cutoff
    t1 = max(problem.launch_site.vertical_rise_time, 5.0) if t1 is None else float(t1)
    t2 = _mach_time(program, t1) if t2 is None else float(t2)
    a = TURN_DECAY / (t2 - t1) if a is None else float(a)
    t3_default = t3 is None
    t3 = cutoff if t3_default else float(t3)
    if not 0.0 <= t1 < t2 <= t3 <= cutoff or a <= 0:
        raise ValueError(f"program times must satisfy 0 <= t1 < t2 <= t3 <= t_1k = {cutoff:g} s "
                         f"and a > 0 (got t1 {t1:g}, t2 {t2:g}, t3 {t3:g}, a {a:g})")
    if layout.split_phase is not None:
        split = 0.5 * problem.phases[layout.split_phase].max_duration if split is None else float(split)
    program.settings = ProgramSettings(
        t1, t2, t3, a, v_star, azimuth, v_star / r_star if final_rate_deg is None else final_rate_deg * DEG,
        split if layout.split_phase is not None else None,
        coast_durations={k: problem.phases[k].min_duration for k in layout.upper
                         if problem.phases[k].is_coast and not problem.phases[k].fixed})
    program.build()
    return t3_default


def _starting_values(program: NewtonProgram, initial: dict[str, float], azimuth: float,
                     t3_default: bool) -> np.ndarray:
    """Starting values of the unknowns: those ``initial`` gives, the others found by flights."""
    problem, layout = program.problem, program.layout
    r_star, v_star = program.targets["radius_m"], program.targets["speed_m_s"]
    cutoff = layout.stage1_cutoff
    start = {k: initial[UNKNOWNS[k][0]] / UNKNOWNS[k][1] for k in program.keys if UNKNOWNS[k][0] in initial}
    given = set(start)
    start.setdefault("azimuth", azimuth)
    start.setdefault("anomaly", 0.0)             # perigee injection
    if t3_default:         # from a gravity turn to cut-off with its own scanned alpha_m
        scanned = _alpha_scan(program)
        dense_end = _dense_atmosphere_end(program, scanned)
        if dense_end < cutoff - 1e-6:
            program.settings.t3 = max(dense_end, program.settings.t2)
            program.build()
        elif "alpha_m" not in given:
            start["alpha_m"] = scanned
    if "alpha_m" not in start:
        start["alpha_m"] = _alpha_scan(program)
    n1 = program.stage1_count()
    if layout.case == "split":
        start.setdefault("rate_1", v_star / r_star)
        start.setdefault("rate_2", v_star / r_star)
    else:
        if "rate_1" not in given:
            law = program.partial_flight(start, n1)
            burning = sum(p.duration for k, p in enumerate(problem.phases)
                          if layout.rate_keys.get(k) == "rate_1" and p.fixed)
            start["rate_1"] = 0.5 * law.elevation(n1 - 1, law.last_time, law.last_state) / max(burning, 1.0)
        if "coast" not in given:
            law = program.partial_flight(start, n1 + layout.upper.index(layout.ignition_coast))
            coast = problem.phases[layout.ignition_coast]
            start["coast"] = min(max(time_to_apogee(law.last_state, problem.earth.mu), coast.min_duration + 1.0),
                                 coast.max_duration - 1.0)
    return np.array([start[k] for k in program.keys])


def _mach_time(program: NewtonProgram, t1: float) -> float:
    """When a vertical flight of stage 1 reaches Mach 0.8, within [t1 + 5 s, t_1k]."""
    stage1 = replace(program.problem, phases=program.problem.phases[:len(program.layout.stage1)])
    flight = simulate(stage1, VerticalLaw(), payload_mass=program.payload, record=True)
    program.simulations += 1
    t = np.concatenate([p.series["time"] for p in flight.phases])
    mach = np.concatenate([p.series["mach"] for p in flight.phases])
    hits = np.nonzero(mach >= TURN_END_MACH)[0]
    if not hits.size or hits[0] == 0:
        return program.layout.stage1_cutoff
    j = hits[0]
    crossing = float(np.interp(TURN_END_MACH, mach[j - 1:j + 1], t[j - 1:j + 1]))
    return min(max(crossing, t1 + 5.0), program.layout.stage1_cutoff)


def _alpha_scan(program: NewtonProgram) -> float:
    """Starting alpha_m (the paper's "empirical value"): stage-1 flights at alpha_m = 0.25, 0.5,
    1, 2, ... deg until theta_1k falls below theta_1k*, then linear interpolation."""
    goal = program.targets["stage1_flight_path_angle_deg"] * DEG
    previous = (0.0, math.pi / 2)          # alpha_m = 0: a vertical climb
    alpha = 0.25 * DEG
    while alpha < 64 * DEG:
        try:
            fpa = flight_path_angle(program.partial_flight({"alpha_m": alpha}, program.stage1_count()).last_state)
        except TrajectoryAborted:
            fpa = -math.pi / 2
        if fpa <= goal:
            (a0, f0), (a1, f1) = previous, (alpha, fpa)
            return a0 + (a1 - a0) * (f0 - goal) / (f0 - f1)
        previous = (alpha, fpa)
        alpha *= 2.0
    return previous[0]


def _dense_atmosphere_end(program: NewtonProgram, alpha_m: float) -> float:
    """Default t3: when, past its peak, the dynamic pressure of the stage-1 flight with
    ``alpha_m`` (gravity turn to cut-off) falls below DENSE_ATMOSPHERE_Q (t_1k if never)."""
    try:
        flight = program.partial_flight({"alpha_m": alpha_m}, program.stage1_count(), record=True).flight
    except TrajectoryAborted:
        return program.layout.stage1_cutoff
    t = np.concatenate([p.series["time"] for p in flight.phases])
    q = np.concatenate([p.series["dynamic_pressure"] for p in flight.phases])
    peak = int(np.argmax(q))
    below = np.nonzero(q[peak:] < DENSE_ATMOSPHERE_Q)[0]
    if not below.size:
        return program.layout.stage1_cutoff
    j = peak + int(below[0])
    return float(np.interp(DENSE_ATMOSPHERE_Q, [q[j], q[j - 1]], [t[j], t[j - 1]]))
