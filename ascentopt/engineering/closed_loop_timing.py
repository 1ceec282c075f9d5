"""The turn-time prediction (3.2) of the thesis (Hsiao 2010, section 3.2).

Flying the gravity turn, the thesis's flight computer asks at each instant of stage 2: if the
vehicle turned now (pitch-over (4.2)), where would it be at the stage-3 ignition t2? It models the
flight-path angle as falling linearly, at -0.0130 rad/s while stage 2 still burns and -0.0019 rad/s
in the coast (rates "obtained directly from simulation" of its vehicle), and integrates
h_dot = V sin(gamma). :func:`predict_turn_time` evaluates that along a gravity-turn-only flight
and returns t1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from ..errors import ProblemError
from ..mission.launch import phase_propulsion
from ..orbit import flight_path_angle
from .closed_loop_law import (
    THESIS_GAMMA_RATE_BURN,
    THESIS_GAMMA_RATE_COAST,
    THESIS_MAX_IGNITION_GAMMA_DEG,
    _phase_start_times,
    phase_roles,
)

if TYPE_CHECKING:
    from ..mission.problem import MissionProblem
    from ..simulate.forward import Flight

#: (3.2)'s assumed t2: "apogee" (where the predicted gamma reaches 0) or a time, s
IgnitionTime = str | float

__all__ = ["predicted_altitudes", "predicted_altitude", "predict_turn_time", "TurnPrediction"]


def _predicted_ignition(turn_time: ArrayLike, gamma1: ArrayLike, burn_end: float, rates: tuple[float, float],
                        ignition_time: IgnitionTime, horizon: float) -> np.ndarray:
    """t2 of the prediction (arrays over candidate turn times): a fixed time, or where the
    predicted gamma reaches 0 ("apogee"), at most ``horizon``."""
    turn_time, gamma1 = np.asarray(turn_time, float), np.asarray(gamma1, float)
    if ignition_time != "apogee":
        return np.maximum(float(ignition_time), turn_time)
    rate_burn, rate_coast = rates
    t2 = np.full_like(turn_time, horizon)
    burn_left = np.maximum(burn_end - turn_time, 0.0)
    if rate_burn < 0:
        in_burn = -gamma1 / rate_burn
        t2 = np.where(in_burn <= burn_left, turn_time + in_burn, t2)
    gamma_end = gamma1 + rate_burn * burn_left
    if rate_coast < 0:
        coast = np.minimum(np.maximum(burn_end, turn_time) - gamma_end / rate_coast, horizon)
        t2 = np.where(gamma_end > 0, np.minimum(t2, coast), t2)
    return np.where(gamma1 <= 0, turn_time, np.maximum(t2, turn_time))


def predicted_altitudes(problem: MissionProblem, turn_times: ArrayLike, states: ArrayLike, *,
                        gamma_rates: tuple[float, float] = (THESIS_GAMMA_RATE_BURN, THESIS_GAMMA_RATE_COAST),
                        ignition_time: IgnitionTime = "apogee", speed_model: str = "integrated",
                        steps: int = 200) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(3.2) for many candidate turn times at once: arrays (h(t2) in m, gamma(t2) in rad, t2 in s)
    for the vehicle in ``states`` (columns [r, v, m, ...], ECI, SI) turning at ``turn_times``.

    gamma falls linearly at ``gamma_rates[0]`` until the end of the turn burn (160 s in the
    thesis), then at ``gamma_rates[1]`` (rad/s). The thesis prints the coast term as
    ``-0.0019 (160 - t2)``, a constant of the wrong sign (gamma would rise in the coast); it is
    ``-0.0019 (t - 160)`` here.

    ``ignition_time``: a time (the thesis assumes t2 = 300 s), or "apogee": the t2 at which the
    predicted gamma reaches 0, the state the thesis aims at ("at t2 gamma small and the altitude
    near the target", section 3.2); for the thesis's vehicle the two agree
    (docs/design-notes.md#turn-time-prediction).

    ``speed_model`` "constant" keeps V = V(t1) (the thesis writes V without an argument);
    "integrated" adds dV/dt = (T/m) cos(gamma) - g sin(gamma) of (2.13) (thrust along the
    horizontal body axis, so alpha = gamma; no drag) in the burn and -g sin(gamma) in the coast
    (RK4, ``steps`` steps in each of the two segments).
    """
    if speed_model not in ("constant", "integrated"):
        raise ValueError(f"speed_model must be 'constant' or 'integrated', got {speed_model!r}")
    roles = phase_roles(problem)
    burn_end = _phase_start_times(problem)[roles.ignition_coast]
    if burn_end is None:
        raise ProblemError("phases", "the turn-time prediction needs fixed phases before the last coast")
    t1 = np.atleast_1d(np.asarray(turn_times, float))
    x = np.asarray(states, float)
    x = x[:, None] if x.ndim == 1 else x
    r, v, mass = x[0:3], x[3:6], x[6]
    radius = np.linalg.norm(r, axis=0)
    speed = np.linalg.norm(v, axis=0)
    gamma1 = flight_path_angle(r, v)
    rate_burn, rate_coast = gamma_rates
    horizon = burn_end + problem.phases[roles.ignition_coast].max_duration
    t2 = _predicted_ignition(t1, gamma1, burn_end, gamma_rates, ignition_time, horizon)
    mid = np.minimum(np.maximum(burn_end, t1), t2)          # end of the burn segment

    def gamma(t: Any) -> Any:
        return gamma1 + rate_burn * (np.minimum(t, burn_end) - t1) + rate_coast * np.maximum(t - burn_end, 0.0)

    earth_radius = problem.earth.radius
    if speed_model == "constant":
        def piece(a: Any, b: Any, g_a: Any, rate: float) -> Any:
            if abs(rate) < 1e-12:
                return np.sin(g_a) * (b - a)
            return (np.cos(g_a) - np.cos(g_a + rate * (b - a))) / rate
        climb = speed * (piece(t1, mid, gamma1, rate_burn) + piece(mid, t2, gamma(mid), rate_coast))
        return radius - earth_radius + climb, gamma(t2), t2
    propulsion = phase_propulsion(problem, problem.phases[roles.turn_burn])
    thrust, mass_flow = propulsion.vacuum_thrust, propulsion.mass_flow
    mu = problem.earth.mu

    def rates(t: Any, h: Any, vel: Any, burning: bool) -> tuple[Any, Any]:
        g = gamma(t)
        gravity = mu / (earth_radius + h) ** 2
        accel = thrust / (mass - mass_flow * (t - t1)) * np.cos(g) if burning else 0.0
        return vel * np.sin(g), accel - gravity * np.sin(g)

    h, vel = radius - earth_radius, speed.copy()
    for a, b, burning in ((t1, mid, True), (mid, t2, False)):
        dt = (b - a) / steps
        t = a.copy()
        for _ in range(steps):
            k1 = rates(t, h, vel, burning)
            k2 = rates(t + dt / 2, h + dt / 2 * k1[0], vel + dt / 2 * k1[1], burning)
            k3 = rates(t + dt / 2, h + dt / 2 * k2[0], vel + dt / 2 * k2[1], burning)
            k4 = rates(t + dt, h + dt * k3[0], vel + dt * k3[1], burning)
            h = h + dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            vel = vel + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
            t = t + dt
    return h, gamma(t2), t2


def predicted_altitude(problem: MissionProblem, turn_time: float, state: ArrayLike,
                       **options: Any) -> tuple[float, float, float]:
    """(3.2) for one candidate: (h(t2) m, gamma(t2) rad, t2 s); see :func:`predicted_altitudes`."""
    h, g, t2 = predicted_altitudes(problem, [turn_time], np.asarray(state, float).reshape(-1, 1), **options)
    return float(h[0]), float(g[0]), float(t2[0])


def _first_crossing(times: np.ndarray, values: np.ndarray, level: float) -> float | None:
    """First time at which ``values`` reaches ``level`` (linear interpolation), or None."""
    above = np.nonzero(values >= level)[0]
    if not above.size:
        return None
    k = int(above[0])
    if k == 0:
        return float(times[0])
    f = (level - values[k - 1]) / (values[k] - values[k - 1])
    return float(times[k - 1] + f * (times[k] - times[k - 1]))


@dataclass
class TurnPrediction:
    """Result of :func:`predict_turn_time`: t1 (None if the prediction never reaches the target),
    and the prediction along the candidate turn times."""

    turn_time: float | None
    times: np.ndarray
    altitudes: np.ndarray           # predicted h(t2), m
    flight_path_angles: np.ndarray  # predicted gamma(t2), rad
    ignition_times: np.ndarray      # predicted t2, s
    gamma_rates: tuple[float, float]
    speed_model: str
    ignition_time: IgnitionTime     # "apogee" or the assumed t2, s


def predict_turn_time(problem: MissionProblem, preflight: Flight, target_altitude: float, *,
                      gamma_rates: tuple[float, float] = (THESIS_GAMMA_RATE_BURN, THESIS_GAMMA_RATE_COAST),
                      ignition_time: IgnitionTime = "apogee", speed_model: str = "integrated",
                      max_ignition_gamma_deg: float = THESIS_MAX_IGNITION_GAMMA_DEG) -> TurnPrediction:
    """t1 by (3.2), evaluated at each sample of the turn burn of ``preflight`` (a
    :class:`~ascentopt.simulate.forward.Flight` flown with the gravity turn only).

    Section 3.2: the vehicle may turn while the predicted h(t2) is "slightly below" the target with
    gamma(t2) still positive, and gamma(t2) should stay within 5 deg. The prediction rises with t1,
    so t1 is the latest such time: the first at which h(t2) reaches ``target_altitude`` or (for a
    fixed t2) gamma(t2) reaches ``max_ignition_gamma_deg``, whichever comes first (linear
    interpolation between samples). With ``ignition_time="apogee"`` gamma(t2) = 0 and t1 is where
    the predicted apogee reaches the target. None if neither happens during the burn.
    """
    roles = phase_roles(problem)
    trajectory = preflight.trajectories[roles.turn_burn]
    times = np.asarray(trajectory.time, float)
    heights, gammas, ignitions = predicted_altitudes(problem, times, trajectory.states, gamma_rates=gamma_rates,
                                                     ignition_time=ignition_time, speed_model=speed_model)
    crossings = [_first_crossing(times, heights, target_altitude)]
    if ignition_time != "apogee":
        crossings.append(_first_crossing(times, gammas, math.radians(max_ignition_gamma_deg)))
    found = [t for t in crossings if t is not None]
    turn = min(found) if found else None
    rate_burn, rate_coast = gamma_rates
    return TurnPrediction(turn, times, heights, gammas, ignitions,
                          (float(rate_burn), float(rate_coast)), speed_model, ignition_time)
