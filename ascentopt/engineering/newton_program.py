"""The parametric program a Newton design iterates: its unknowns, targets, and their flight.

A :class:`NewtonProgram` holds what one design fixes (the :class:`~.newton_law.ProgramLayout` of
the mission, the :class:`~.newton_law.ProgramSettings`, the targets) and flies a set of values
of the unknowns forward (:mod:`ascentopt.simulate.forward`), returning the residuals of the
equations they solve. :func:`~.newton_start.set_up` fills it in; :mod:`.newton` iterates on it.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np

from ..mission.targets import TARGET_KINDS
from ..simulate.forward import FlightModel, simulate
from .newton_law import (
    NewtonSteering,
    ProgramLayout,
    ProgramSettings,
    TrajectoryAborted,
    flight_path_angle,
    injection_target,
    merge_flight,
)

if TYPE_CHECKING:
    from ..mission.problem import MissionProblem
    from ..simulate.forward import Flight

__all__ = ["ARGP_MIN_ECCENTRICITY", "RESIDUALS", "UNKNOWNS", "NewtonProgram",
           "default_stage1_cutoff_fpa", "reported_residuals", "reported_unknowns",
           "targets_perigee_direction"]

#: smallest target eccentricity whose argument of perigee the design targets (below it the
#: perigee direction is ill-defined)
ARGP_MIN_ECCENTRICITY = 0.01
DEG = math.pi / 180.0
#: unknown -> (reported name, factor SI -> reported, finite-difference step SI, largest step SI)
UNKNOWNS = {
    "azimuth": ("azimuth_deg", 1 / DEG, 1e-5, 5 * DEG),
    "alpha_m": ("alpha_m_deg", 1 / DEG, 1e-5, 5 * DEG),
    "rate_1": ("pitch_rate_1_deg_s", 1 / DEG, 1e-6, 0.2 * DEG),
    "rate_2": ("pitch_rate_2_deg_s", 1 / DEG, 1e-6, 0.2 * DEG),
    "coast": ("coast_s", 1.0, 1e-2, 100.0),
    "anomaly": ("insertion_true_anomaly_deg", 1 / DEG, 1e-5, 5 * DEG),
}
#: residual -> factor SI -> reported unit (the names of :data:`~.newton.TOLERANCES`)
RESIDUALS = {"inclination_deg": 1 / DEG, "stage1_flight_path_angle_deg": 1 / DEG,
             "flight_path_angle_deg": 1 / DEG, "radius_m": 1.0, "speed_m_s": 1.0,
             "argument_of_perigee_deg": 1 / DEG}


def targets_perigee_direction(problem: MissionProblem) -> bool:
    """Whether the design also targets the argument of perigee: a target kind that orients the
    orbit and fixes it, with e >= :data:`ARGP_MIN_ECCENTRICITY` and no insertion altitude or
    flight-path angle."""
    target = problem.target
    return (TARGET_KINDS[target.kind].orients_orbit and target.argument_of_perigee is not None
            and target.eccentricity >= ARGP_MIN_ECCENTRICITY and target.insertion_radius is None
            and target.flight_path_angle is None)


def default_stage1_cutoff_fpa(problem: MissionProblem) -> float:
    """Default theta_1k* (deg): a lofted first stage for a short burn, a flatter one for a long burn.

    ``theta_1k* = 4 + 1350 / t_1k`` deg (t_1k the stage-1 cut-off time in s), within [5, 35] deg:
    an empirical fit near the optimal ascents' values for the thesis vehicles and Delta III; set
    it for other vehicles (docs/design-notes.md#newton-design).
    """
    cutoff = ProgramLayout.for_problem(problem).stage1_cutoff
    return min(max(4.0 + 1350.0 / cutoff, 5.0), 35.0)


def reported_unknowns(keys: tuple[str, ...], x: Any) -> dict[str, float]:
    """The unknowns ``x`` (SI, in the order of ``keys``) by reported name and unit."""
    return {UNKNOWNS[k][0]: float(v) * UNKNOWNS[k][1] for k, v in zip(keys, x)}


def reported_residuals(residuals: dict[str, float]) -> dict[str, float]:
    """Residuals (SI) in the units their names give."""
    return {k: float(v) * RESIDUALS[k] for k, v in residuals.items()}


class NewtonProgram:
    """One design's program: the unknowns (``keys``), targets, settings and the split mission
    they are flown on; counts the simulations it runs."""

    def __init__(self, problem: MissionProblem, payload: float) -> None:
        self.problem, self.payload = problem, payload
        self.simulations = 0
        self.keys: tuple[str, ...] = ()
        self.settings: ProgramSettings | None = None
        self.layout: ProgramLayout | None = None
        self.targets: dict = {}

    def build(self) -> None:
        """The split mission and its compiled model for the current settings."""
        self.sim_problem, self.segments = self.layout.split_problem(self.problem, self.settings)
        self.model = FlightModel(self.sim_problem)

    def stage1_count(self) -> int:
        """Number of stage-1 phases of the split mission."""
        return len(self.segments) - len(self.layout.upper)

    def partial_flight(self, values: dict, phases: int, record: bool = False) -> NewtonSteering:
        """The law after a flight of the first ``phases`` phases of the split mission (the flight is
        ``law.flight``, its final state ``law.last_state``)."""
        partial = replace(self.sim_problem, phases=self.sim_problem.phases[:phases])
        law = NewtonSteering(partial, self.layout, self.settings, self.segments[:phases],
                             self.model.launch_frame, self.values_of(values))
        self.simulations += 1
        law.flight = simulate(partial, law, payload_mass=self.payload, model=self.model, record=record)
        return law

    # -- evaluation --------------------------------------------------------------------------
    def values_of(self, given: dict) -> dict:
        """The steering law's values for the unknowns ``given`` (SI by key)."""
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
        return t["radius_m"], t["speed_m_s"], t["flight_path_angle_deg"] * DEG

    def evaluate(self, x: Any, record: bool = False) -> dict | None:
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
        stage1_end = law.starts[self.stage1_count()][1]
        r_star, v_star, fpa_star = self.injection_targets(values)
        res = {"stage1_flight_path_angle_deg": flight_path_angle(stage1_end)
               - self.targets["stage1_flight_path_angle_deg"] * DEG,
               "flight_path_angle_deg": ins.flight_path_angle - fpa_star,
               "radius_m": float(np.linalg.norm(law.last_state[0:3])) - r_star,
               "speed_m_s": ins.speed - v_star}
        if "inclination_deg" in self.targets:
            res["inclination_deg"] = ins.inclination - self.targets["inclination_deg"] * DEG
        if "anomaly" in values:
            miss = ins.argument_of_perigee - self.targets["argument_of_perigee_deg"] * DEG
            res["argument_of_perigee_deg"] = math.remainder(miss, 2 * math.pi)
        return {"residuals": res, "flight": flight, "insertion": ins}

    def equation_names(self) -> list[str]:
        """The residuals the unknowns solve (the cut-off speed ends the burn and is not one)."""
        return (["inclination_deg"] if "azimuth" in self.keys else []) + \
            ["stage1_flight_path_angle_deg", "flight_path_angle_deg", "radius_m"] + \
            (["argument_of_perigee_deg"] if "anomaly" in self.keys else [])

    @staticmethod
    def equations(out: dict, names: list[str]) -> np.ndarray:
        """The residuals ``names`` of an evaluation ``out`` as a vector."""
        return np.array([out["residuals"][n] for n in names])

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of the unknowns (SI, in the order of ``keys``)."""
        bounds = {"azimuth": (-2 * math.pi, 4 * math.pi), "alpha_m": (0.0, 45 * DEG),
                  "rate_1": (-2 * DEG, 2 * DEG), "rate_2": (-2 * DEG, 2 * DEG),
                  "anomaly": (-45 * DEG, 90 * DEG)}
        if self.layout.ignition_coast is not None:
            coast = self.problem.phases[self.layout.ignition_coast]
            bounds["coast"] = (coast.min_duration + 0.05, coast.max_duration - 0.05)
        return tuple(np.array([bounds[k][i] for k in self.keys]) for i in (0, 1))

    # -- description -------------------------------------------------------------------------
    def parameters(self, x: Any) -> dict:
        """Every number of the program with the unknowns ``x`` (units in the names); {} before
        the settings are known."""
        if self.settings is None:
            return {}
        s = self.settings
        params = {"azimuth_deg": s.azimuth / DEG, "t1_s": s.t1, "t2_s": s.t2, "t3_s": s.t3, "a_per_s": s.a,
                  "stage1_cutoff_s": self.layout.stage1_cutoff,
                  "stage1_cutoff_fpa_target_deg": self.targets["stage1_flight_path_angle_deg"],
                  "cutoff_speed_m_s": s.cutoff_speed}
        if x is not None and "anomaly" in self.keys:
            params["cutoff_speed_m_s"] = self.values_of(dict(zip(self.keys, x)))["cutoff_speed"]
        names = {"rate_1": "pitch_rate_1_deg_s", "rate_2": "pitch_rate_2_deg_s", None: "zero angle of attack"}
        if self.layout.case == "coast":
            params["final_pitch_rate_deg_s"] = s.final_rate / DEG
            names["final_rate"] = "final_pitch_rate_deg_s (from the prograde direction at ignition)"
        if s.split_offset is not None:
            params["rate_split_after_ignition_s"] = s.split_offset
            names["rate_1"] = "pitch_rate_1_deg_s, then pitch_rate_2_deg_s after rate_split_after_ignition_s"
        if x is not None:
            params.update(reported_unknowns(self.keys, x))
        params["upper_stage_program"] = {self.problem.phases[k].name: names[key]
                                         for k, key in self.layout.rate_keys.items()}
        return params

    def merged_flight(self, flight: Flight) -> Flight:
        """``flight`` of the split mission as a flight of the mission's own phases."""
        return merge_flight(flight, self.problem, self.segments)
