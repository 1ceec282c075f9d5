"""The thesis's closed-loop ascent law (Hsiao 2010, chapters 3-4) as a steering law for
:func:`ascentopt.simulate.forward.simulate`. The turn-time prediction (3.2) is in
:mod:`ascentopt.engineering.closed_loop_timing`.

Angles. The thesis's Euler pitch theta (:func:`ascentopt.frames.body_from_launch_matrix`) is 0
vertical and negative toward downrange in the launch frame (X_L up, Z_L downrange); the simulator's
pitch, the NLP's (:func:`ascentopt.frames.body_axis_from_pitch_yaw`), runs from Z_L toward X_L. The
body axis is ``cos(pitch) Z_L + sin(pitch) X_L = -sin(theta) Z_L + cos(theta) X_L``, so
``pitch = pi/2 + theta``. Sketch (launch plane, vehicle at range angle phi from the pad)::

        X_L (up at the pad)            local up at the vehicle: cos(phi) X_L + sin(phi) Z_L
         |   theta = 0, pitch = 90     local horizontal:       -sin(phi) X_L + cos(phi) Z_L
         |                              = body axis of pitch = -phi, i.e. theta = -pi/2 - phi (4.2)
         +------- Z_L  theta = -90 deg, pitch = 0

V and gamma are **inertial** in (3.2), (3.3), (4.5) and (4.7); the gravity turn (4.1) points the
body along the **air-relative** velocity (zero angle of attack, its purpose). The law, phase by
phase (the mission ends with the burn of the pitch-over, a free coast and a free last burn):

1. vertical rise until ``kick_start_s`` (default: the mission's ``vertical_rise_time_s``);
2. kick: the pitch ramps down by ``kick_angle_deg`` over ``kick_duration_s``, held there until the
   air-relative velocity has tilted as far;
3. gravity turn (4.1): body along the air-relative velocity through stage 1, the first coast and
   stage 2, until t1 (+ ``turn_time_error_s``);
4. pitch-over (4.2): theta_c = -pi/2 - (R_a/R_c) 2 pi, the launch plane's local horizontal, from t1
   on (through the coast too);
5. ignition (3.3): h + 30 V sin(gamma) reaches the target altitude, or peaks below it ("ignite
   early", section 3.2), or a given ``ignition_time`` (+ ``ignition_time_error_s``);
6. last burn (4.6): theta_c = (4.2) + theta_f, theta_f = K (h_dot_desired - h_dot) / V (4.5),
   h_dot_desired from Table 4.1 (interpolated, held beyond +-20 km), |theta_f| limited to
   ``feedback_limit_deg``; ``altitude_feedback=False`` flies (4.2) alone;
7. cut-off (separation) when V = sqrt(GM/R) (4.7).

Why these frames and the defaults of what the thesis leaves open: docs/design-notes.md#closed-loop-law.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ProblemError
from ..mission.launch import launch_geometry

if TYPE_CHECKING:
    from ..mission.problem import MissionProblem

#: an event of the steering-law protocol: g(t, x), the phase ends where it crosses zero
Event = Callable[[float, np.ndarray], float]
#: rows (altitude minus target altitude, km; desired climb rate, m/s) of a Table 4.1
ClimbRateTable = Sequence[tuple[float, float]]

__all__ = [
    "THESIS_TABLE_4_1", "THESIS_GAMMA_RATE_BURN", "THESIS_GAMMA_RATE_COAST",
    "THESIS_PREDICTED_IGNITION_TIME", "THESIS_LOOKAHEAD", "DEFAULT_KICK_DEG", "DEFAULT_GAIN",
    "THESIS_MAX_IGNITION_GAMMA_DEG", "PhaseRoles", "phase_roles", "desired_climb_rate",
    "ThesisClosedLoopLaw",
]

#: Table 4.1: (altitude minus target altitude, km; desired climb rate h_dot, m/s)
THESIS_TABLE_4_1 = (
    (-20.0, 400.0), (-10.0, 390.0), (-5.0, 260.0), (-3.0, 240.0), (-2.0, 220.0), (-1.7, 200.0),
    (-1.4, 180.0), (-1.1, 150.0), (-0.9, 130.0), (-0.7, 100.0), (-0.3, 60.0), (-0.1, 20.0),
    (0.0, 0.0),
    (0.1, -20.0), (0.3, -60.0), (0.7, -100.0), (0.9, -130.0), (1.1, -150.0), (1.4, -180.0),
    (1.7, -200.0), (2.0, -220.0), (3.0, -240.0), (5.0, -260.0), (10.0, -390.0), (20.0, -400.0),
)
#: section 3.2: flight-path-angle rates of the thesis's vehicle, rad/s (burn after the turn; coast)
THESIS_GAMMA_RATE_BURN = -0.0130
THESIS_GAMMA_RATE_COAST = -0.0019
#: section 3.2: the stage-3 ignition time assumed in (3.2), s
THESIS_PREDICTED_IGNITION_TIME = 300.0
#: section 3.2: "gamma should not be off by more than 5 deg" at ignition, deg
THESIS_MAX_IGNITION_GAMMA_DEG = 5.0
#: (3.3): seconds of the last burn allowed to reach the altitude (30 % of the 100 s burn)
THESIS_LOOKAHEAD = 30.0
DEFAULT_KICK_DEG = 15.0
DEFAULT_KICK_DURATION = 5.0
DEFAULT_GAIN = 15.0
DEFAULT_FEEDBACK_LIMIT_DEG = 60.0
#: an event that must fire at once fires this long after the phase starts, s
_IMMEDIATE = 1e-3


@dataclass(frozen=True)
class PhaseRoles:
    """Indices of the mission phases the law treats specially."""

    turn_burn: int        # the burn of the pitch-over (thesis stage 2), last burn before the coast
    ignition_coast: int   # the free coast ended by (3.3)
    final_burn: int       # the last burn (stage 3), ended by (4.7)


def phase_roles(problem: MissionProblem) -> PhaseRoles:
    """The thesis's layout: ..., burn, coast, burn (last). Raises ValueError otherwise."""
    phases = problem.phases
    n = len(phases)
    if n < 3 or phases[-1].is_coast or not phases[-2].is_coast or phases[-3].is_coast:
        raise ProblemError("phases", f"mission {problem.name}: the thesis's law needs the phases to end with a "
                         "burn, a coast and a last burn (stage 2, coast, stage 3)")
    return PhaseRoles(n - 3, n - 2, n - 1)


def desired_climb_rate(altitude_error: float, table: ClimbRateTable = THESIS_TABLE_4_1) -> float:
    """Table 4.1: desired h_dot (m/s) for ``altitude_error`` = h - h_target (m); linear
    interpolation between rows, the end rows beyond +-20 km."""
    errors = np.array([row[0] for row in table]) * 1e3
    rates = np.array([row[1] for row in table])
    return float(np.interp(altitude_error, errors, rates))


def _phase_start_times(problem: MissionProblem) -> list[float | None]:
    """Start time of each phase while the phases before it are fixed (None after a free one)."""
    out: list[float | None] = []
    t: float | None = 0.0
    for phase in problem.phases:
        out.append(t)
        if t is not None:
            t = t + phase.duration if phase.duration is not None else None     # fixed or free
    return out


class ThesisClosedLoopLaw:
    """The thesis's steering law; see the module docstring. Times in s, angles in the arguments'
    units (deg where the name says so), altitudes in m.

    ``turn_time`` is t1 (absolute mission time) before ``turn_time_error_s``; ``None`` or ``inf``
    flies the gravity turn throughout (no pitch-over). ``ignition_time`` fixes the stage-3
    ignition (before ``ignition_time_error_s``); ``None`` ignites by (3.3). A negative ignition
    error needs the nominal ignition time (:func:`ascentopt.engineering.closed_loop.fly_closed_loop`
    flies the nominal case first). What the thesis leaves open:

    - ``kick_angle_deg`` (15): the kick that starts (4.1); the turn it starts sets the whole ascent;
    - ``gain`` K (15), dimensionless: by (4.4) (h_dot_d - h_dot) / V is a flight-path-angle error,
      so theta_f = K (gamma_d - gamma); ``feedback_limit_deg`` (60) bounds |theta_f|, which a large
      error times K would otherwise turn nose-backwards;
    - ``range_reference``: "inertial" measures R_a in the launch-point inertial frame the pitch is
      defined in, so (4.2) is exactly the local horizontal; "earth-fixed" measures the ground arc
      from the rotating launch site, as the thesis words it.

    Why these values: docs/design-notes.md#closed-loop-law.
    """

    def __init__(self, problem: MissionProblem, turn_time: float | None, *, target_altitude: float | None = None,
                 gain: float = DEFAULT_GAIN, altitude_feedback: bool = True,
                 turn_time_error_s: float = 0.0, ignition_time: float | None = None,
                 ignition_time_error_s: float = 0.0, kick_angle_deg: float = DEFAULT_KICK_DEG,
                 kick_start_s: float | None = None, kick_duration_s: float = DEFAULT_KICK_DURATION,
                 lookahead_s: float = THESIS_LOOKAHEAD, climb_rate_table: ClimbRateTable = THESIS_TABLE_4_1,
                 feedback_limit_deg: float = DEFAULT_FEEDBACK_LIMIT_DEG,
                 range_reference: str = "inertial", preflight: bool = False) -> None:
        if range_reference not in ("inertial", "earth-fixed"):
            raise ValueError(f"range_reference must be 'inertial' or 'earth-fixed', got {range_reference!r}")
        if ignition_time is None and ignition_time_error_s and not preflight:
            raise ValueError("an ignition-time error needs the nominal ignition_time")
        self.problem = problem
        self.roles = phase_roles(problem)
        earth = problem.earth
        self.mu, self.radius, self.rotation_rate = earth.mu, earth.radius, earth.rotation_rate
        self.target_altitude = (problem.target.semi_major_axis - earth.radius
                                if target_altitude is None else float(target_altitude))
        frame, (r0, _) = launch_geometry(problem)
        self.up, self.downrange = frame[:, 0], frame[:, 2]
        self.pad = r0 / np.linalg.norm(r0)
        self.turn_time = math.inf if turn_time is None else float(turn_time)
        self.turn_time_error_s = float(turn_time_error_s)
        self.ignition_time = None if ignition_time is None else float(ignition_time)
        self.ignition_time_error_s = float(ignition_time_error_s)
        self.gain = float(gain)
        self.altitude_feedback = bool(altitude_feedback)
        self.kick_angle_deg = float(kick_angle_deg)
        self.kick_angle = math.radians(kick_angle_deg)
        self.kick_start = (problem.launch_site.vertical_rise_time if kick_start_s is None
                           else float(kick_start_s))
        self.kick_duration = float(kick_duration_s)
        self.lookahead = float(lookahead_s)
        self.table = tuple(climb_rate_table)
        self._table_errors = np.array([row[0] for row in self.table]) * 1e3
        self._table_rates = np.array([row[1] for row in self.table])
        self.feedback_limit_deg = float(feedback_limit_deg)
        self.feedback_limit = math.radians(feedback_limit_deg)
        self.range_reference = range_reference
        self.preflight = preflight
        self.phase_start: dict[int, float] = {}

    # -- parameters ---------------------------------------------------------------------------
    @property
    def flown_turn_time(self) -> float:
        return self.turn_time + self.turn_time_error_s

    @property
    def flown_ignition_time(self) -> float | None:
        return None if self.ignition_time is None else self.ignition_time + self.ignition_time_error_s

    def parameters(self) -> dict[str, Any]:
        """JSON-ready settings of the law (SI, angles in deg)."""
        return {
            "turn_time_s": None if math.isinf(self.turn_time) else self.turn_time,
            "turn_time_error_s": self.turn_time_error_s,
            "ignition_time_s": self.ignition_time,
            "ignition_time_error_s": self.ignition_time_error_s,
            "target_altitude_km": self.target_altitude / 1e3,
            "gain_K": self.gain,
            "altitude_feedback": self.altitude_feedback,
            "kick_angle_deg": self.kick_angle_deg,
            "kick_start_s": self.kick_start,
            "kick_duration_s": self.kick_duration,
            "lookahead_s": self.lookahead,
            "feedback_limit_deg": self.feedback_limit_deg,
            "range_reference": self.range_reference,
            "climb_rate_table_km_m_s": [list(row) for row in self.table],
        }

    # -- pieces ---------------------------------------------------------------------------------
    def range_angle(self, time: float, state: np.ndarray) -> float:
        """2 pi R_a / R_c: the range (ground arc from the launch point) as an angle, rad."""
        r = state[0:3]
        if self.range_reference == "inertial":
            return math.atan2(float(r @ self.downrange), float(r @ self.up))
        angle = self.rotation_rate * time                 # ECI -> Earth-fixed at ``time``
        c, s = math.cos(angle), math.sin(angle)
        fixed = np.array([c * r[0] + s * r[1], -s * r[0] + c * r[1], r[2]])
        cos_arc = float(fixed @ self.pad) / float(np.linalg.norm(fixed))
        return math.acos(max(-1.0, min(1.0, cos_arc)))

    def air_velocity_pitch(self, state: np.ndarray) -> float:
        """Pitch of the air-relative velocity's projection on the launch plane (vertical below
        1 m/s, where its direction means nothing), rad."""
        r, v = state[0:3], state[3:6]
        v_air = v - self.rotation_rate * np.array([-r[1], r[0], 0.0])
        up, down = float(v_air @ self.up), float(v_air @ self.downrange)
        if up * up + down * down < 1.0:
            return math.pi / 2
        return math.atan2(up, down)

    def feedback_angle(self, state: np.ndarray) -> float:
        """theta_f of (4.5), limited to +-feedback_limit, rad."""
        r, v = state[0:3], state[3:6]
        radius = float(np.linalg.norm(r))
        speed = float(np.linalg.norm(v))
        climb = float(r @ v) / radius
        desired = float(np.interp(radius - self.radius - self.target_altitude,
                                  self._table_errors, self._table_rates))
        theta_f = self.gain * (desired - climb) / speed
        return max(-self.feedback_limit, min(self.feedback_limit, theta_f))

    def thesis_pitch(self, phase_index: int, time: float, state: np.ndarray) -> float:
        """The thesis's Euler pitch theta_c (rad; 0 vertical, -pi/2 horizontal at the pad)."""
        return self.attitude(phase_index, time, state)[0] - math.pi / 2

    # -- the steering-law protocol of simulate() -------------------------------------------------
    def attitude(self, phase_index: int, time: float, state: np.ndarray) -> tuple[float, float]:
        """(pitch, yaw) commanded at ``time`` in phase ``phase_index``, rad (steps 1-4 and 6)."""
        if time < self.flown_turn_time:
            if time <= self.kick_start:
                return math.pi / 2, 0.0
            ramp = min((time - self.kick_start) / self.kick_duration, 1.0) if self.kick_duration > 0 else 1.0
            held = math.pi / 2 - self.kick_angle * ramp
            if ramp < 1.0:
                return held, 0.0
            return min(held, self.air_velocity_pitch(state)), 0.0
        pitch = -self.range_angle(time, state)                                   # (4.2)
        if phase_index == self.roles.final_burn and self.altitude_feedback:
            pitch += self.feedback_angle(state)                                  # (4.6)
        return pitch, 0.0

    def start_phase(self, phase_index: int, time: float, state: np.ndarray) -> None:
        """Record when phase ``phase_index`` started (its events are timed from it)."""
        self.phase_start[phase_index] = float(time)

    def events(self, phase_index: int) -> list[Event]:
        """The events that end phase ``phase_index``: ignition (step 5) and cut-off (step 7)."""
        start = self.phase_start.get(phase_index, 0.0)

        def soon(g: Event) -> Event:
            # fires at once when g >= 0 at the start of the phase (no sign change otherwise)
            return lambda t, x: min(g(t, x), t - start - _IMMEDIATE)

        if self.preflight:
            if phase_index in (self.roles.ignition_coast, self.roles.final_burn):
                return [lambda t, x: t - start - _IMMEDIATE]
            return []
        if phase_index == self.roles.ignition_coast:
            ignition = self.flown_ignition_time           # None when ignition_time is
            if ignition is not None:
                return [soon(lambda t, x: t - ignition)]
            return [soon(self._ignition_prediction_margin), soon(self._prediction_falling)]
        if phase_index == self.roles.final_burn:
            return [self._cutoff]
        return []

    # -- events -----------------------------------------------------------------------------------
    def _ignition_prediction_margin(self, time: float, state: np.ndarray) -> float:
        """(3.3): h(t2) + lookahead V sin(gamma) - h_target, m."""
        r, v = state[0:3], state[3:6]
        radius = float(np.linalg.norm(r))
        return radius - self.radius + self.lookahead * float(r @ v) / radius - self.target_altitude

    def _prediction_falling(self, time: float, state: np.ndarray) -> float:
        """-(d/dt) of the (3.3) prediction in free flight (point-mass gravity), m/s: positive once the
        prediction h + L h_dot has peaked, i.e. the target can no longer be reached by waiting."""
        r, v = np.asarray(state[0:3], float), np.asarray(state[3:6], float)
        radius = float(np.linalg.norm(r))
        climb = float(r @ v) / radius
        gravity = -self.mu * r / radius ** 3
        climb_rate = (float(v @ v) + float(r @ gravity)) / radius - climb ** 2 / radius
        return -(climb + self.lookahead * climb_rate)

    def _cutoff(self, time: float, state: np.ndarray) -> float:
        """(4.7): inertial speed minus the circular speed sqrt(GM/R), m/s."""
        radius = float(np.linalg.norm(state[0:3]))
        return float(np.linalg.norm(state[3:6])) - math.sqrt(self.mu / radius)
