"""The parametric steering program of the Newton iterative design method (seed 001, eqs 4-10).

Chen Kejun, "Newton Iterative Design Approach for Manned Spacecraft Ascent Trajectory": the body
axis is given by a pitch phi, measured from the launch point's (inertially frozen) horizontal plane
in the vertical plane of azimuth psi, and a constant azimuth psi(t) = psi_0 from north (eq. 4).
Pitch program (eqs 6-10), generalised to N stages:

- stage 1 (every phase up to the first jettison of a core stage), eq. (7):
  vertical (phi = 90 deg) on [0, t1]; program turn phi = theta_T + alpha(t) on (t1, t2] with
  eq. (8) ``alpha(t) = -4 alpha_m exp(-a (t - t1)) (1 - exp(-a (t - t1)))`` (|alpha| peaks at
  alpha_m when t - t1 = ln 2 / a); zero-alpha gravity turn phi = theta_T on (t2, t3]; phi held at
  phi(t3) until the stage-1 cut-off t_1k. theta_T is the elevation of the Earth-relative velocity
  v - omega x r above the launch-point horizontal plane (so that alpha is the angle of attack).
- upper stage(s), eq. (10): in burns phi falls linearly, phi(t) = phi(t_s) - rate (t - t_s), with
  one rate per segment, continuing from the pitch at ignition; coasts fly at zero angle of attack
  (phi = theta_T, no aerodynamic load while unpowered). A burn that follows a free coast starts
  from the elevation of the inertial velocity (the vehicle turns prograde during the coast).

The law plugs into :func:`ascentopt.simulate.forward.simulate`. The breakpoints t1, t2, t3 become
phase boundaries of a re-phased copy of the mission (:meth:`ProgramLayout.split_problem`), so that
the integrator restarts exactly at each switch (the pitch jumps by alpha(t2) at t2) and the latched
values phi(t3), phi(t_1k) come from the exact states there; :func:`merge_flight` joins the pieces
again into the mission's own phases.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import ProblemError
from ..frames import enu_matrix, pitch_yaw_from_body_axis
from ..orbit import OrbitalElements, state_from_elements
from ..results import PhaseResult

__all__ = [
    "alpha_program", "body_axis_from_elevation_azimuth", "launch_frame_attitude",
    "ProgramLayout", "ProgramSettings", "NewtonSteering", "merge_flight", "TrajectoryAborted",
    "injection_target", "flight_path_angle", "time_to_apogee", "VerticalLaw",
]

#: stage-1 program modes, in flight order
STAGE1_MODES = ("vertical", "turn", "gravity", "hold")


class TrajectoryAborted(RuntimeError):
    """Raised inside a simulation when the flight is hopeless (it falls below the surface)."""


# -- the elementary formulas ---------------------------------------------------------------

def alpha_program(time, t1: float, a: float, alpha_m: float):
    """Eq. (8): ``alpha(t) = -4 alpha_m e^{-a (t - t1)} (1 - e^{-a (t - t1)})`` for t >= t1 (0 before).

    Negative for alpha_m > 0 (the nose goes below the velocity, toward downrange); the magnitude
    peaks at alpha_m when ``t - t1 = ln 2 / a``. Works on floats and numpy arrays.
    """
    tau = np.maximum(np.asarray(time, dtype=float) - t1, 0.0)
    z = np.exp(-a * tau)
    out = -4.0 * alpha_m * z * (1.0 - z)
    return float(out) if out.ndim == 0 else out


def body_axis_from_elevation_azimuth(elevation: float, azimuth: float, frame_azimuth: float) -> np.ndarray:
    """Body axis in launch-frame components [X_L up, Y_L, Z_L downrange] from the paper's angles.

    ``elevation`` (the paper's phi): angle above the launch-point horizontal plane; ``azimuth``
    (psi): azimuth from north toward east of the axis's horizontal projection; ``frame_azimuth``:
    the azimuth of the launch frame's downrange axis Z_L. With d = azimuth - frame_azimuth the
    horizontal direction of azimuth psi is cos(d) Z_L + sin(d) Y_L (Y_L points to azimuth A + 90 deg),
    so the axis is ``(sin phi, cos phi sin d, cos phi cos d)``.
    """
    d = azimuth - frame_azimuth
    ce = math.cos(elevation)
    return np.array([math.sin(elevation), ce * math.sin(d), ce * math.cos(d)])


def launch_frame_attitude(elevation: float, azimuth: float, frame_azimuth: float) -> tuple[float, float]:
    """The NLP's launch-frame (pitch, yaw) of the axis at (elevation, azimuth): see
    :func:`body_axis_from_elevation_azimuth` and :func:`ascentopt.frames.pitch_yaw_from_body_axis`."""
    return pitch_yaw_from_body_axis(body_axis_from_elevation_azimuth(elevation, azimuth, frame_azimuth))


def _fast_attitude(elevation: float, d: float) -> tuple[float, float]:
    """:func:`launch_frame_attitude` in plain floats (the simulator calls it at every RHS evaluation)."""
    se, ce = math.sin(elevation), math.cos(elevation)
    x_up, x_y, x_down = se, ce * math.sin(d), ce * math.cos(d)
    return math.atan2(x_up, x_down), math.atan2(x_y, math.hypot(x_up, x_down))


# -- program settings and the mission's layout -------------------------------------------------

@dataclass
class ProgramSettings:
    """Fixed (non-iterated) numbers of the program, SI (s, 1/s, rad, rad/s, m/s)."""

    t1: float                      # end of the vertical rise
    t2: float                      # end of the program turn (alpha-program)
    t3: float                      # end of the zero-alpha gravity turn
    a: float                       # eq. (8) exponent
    cutoff_speed: float            # v_k*: the final burn ends when the inertial speed reaches it
    azimuth: float                 # psi_0 when it is not iterated
    final_rate: float = 0.0        # pitch rate of the burns after the ignition coast (case "coast")
    split_offset: float | None = None   # rate switch, s after ignition of the final burn (case "split")
    reorient_after_coast: bool = True   # final burn restarts from the inertial-velocity elevation
    coast_durations: dict = field(default_factory=dict)   # other free coasts: phase index -> s


@dataclass
class ProgramLayout:
    """How the Newton program maps onto a mission's phases.

    ``stage1``: indices of the stage-1 phases (all fixed); ``upper``: the rest; ``rate_keys``:
    upper phase index -> name of the unknown or setting giving its pitch rate (None: a coast, flown
    at zero angle of attack);
    ``case``: "coast" (a free coast before the final burn: unknowns rate_1 and its length) or
    "split" (no such coast: unknowns rate_1, rate_2 of the last two upper segments).
    """

    stage1: tuple[int, ...]
    upper: tuple[int, ...]
    stage1_cutoff: float
    case: str
    final: int
    ignition_coast: int | None
    rate_keys: dict
    split_phase: int | None = None

    @classmethod
    def for_problem(cls, problem) -> ProgramLayout:
        phases = problem.phases
        stage_names = {s.name for s in problem.vehicle.stages}
        last1 = next((k for k, p in enumerate(phases) if any(n in stage_names for n in p.jettison)), None)
        if last1 is None or last1 == len(phases) - 1:
            raise ProblemError("phases", "the Newton program needs a stage-1 phase group ending with a stage jettison "
                             "and at least one upper-stage burn after it")
        stage1 = tuple(range(last1 + 1))
        if not all(phases[k].fixed for k in stage1):
            raise ProblemError("phases", "the Newton program needs fixed durations for the stage-1 phases")
        upper = tuple(range(last1 + 1, len(phases)))
        final = len(phases) - 1
        if phases[final].fixed or phases[final].is_coast:
            raise ProblemError("phases", "the last phase must be a free burn (it is cut off at the target speed)")
        burns = [k for k in upper if not phases[k].is_coast]
        free_coasts = [k for k in upper if phases[k].is_coast and not phases[k].fixed]
        coast = free_coasts[-1] if free_coasts else None
        rate_keys: dict = dict.fromkeys(upper)
        if coast is not None and any(k < coast for k in burns):
            for k in burns:
                rate_keys[k] = "rate_1" if k < coast else "final_rate"
            return cls(stage1, upper, sum(phases[k].duration for k in stage1), "coast", final, coast, rate_keys)
        if len(burns) >= 2:
            for k in burns:
                rate_keys[k] = "rate_2" if k == burns[-1] else "rate_1"
            split = None
        else:
            rate_keys[final] = "rate_1"
            split = final
        return cls(stage1, upper, sum(phases[k].duration for k in stage1), "split", final, None,
                   rate_keys, split)

    def rate_unknowns(self) -> tuple[str, ...]:
        return ("rate_1", "coast") if self.case == "coast" else ("rate_1", "rate_2")

    # -- re-phasing ---------------------------------------------------------------------------
    def segments(self, problem, settings: ProgramSettings) -> list[tuple[int, str, float]]:
        """(original phase index, mode, start time or None) of every phase of the split mission."""
        out = []
        breaks = [settings.t1, settings.t2, settings.t3]
        start = 0.0
        for k in self.stage1:
            end = start + problem.phases[k].duration
            cuts = [start] + [b for b in breaks if start + 1e-9 < b < end - 1e-9]
            for c in cuts:
                out.append((k, _stage1_mode(c + 1e-9, settings), c))
            start = end
        out += [(k, "upper", None) for k in self.upper]
        return out

    def split_problem(self, problem, settings: ProgramSettings):
        """The mission with its stage-1 phases cut at t1, t2, t3 (same physics, more phases)."""
        segments = self.segments(problem, settings)
        phases = []
        for n, (k, mode, start) in enumerate(segments):
            phase = problem.phases[k]
            if mode == "upper":
                phases.append(phase)
                continue
            nxt = segments[n + 1] if n + 1 < len(segments) else None
            last_piece = nxt is None or nxt[0] != k
            t_end = _phase_start(problem, k) + phase.duration if last_piece else nxt[2]
            duration = t_end - start
            phases.append(replace(phase, name=f"{phase.name} [{mode}]", duration=duration,
                                  min_duration=duration, max_duration=duration,
                                  jettison=phase.jettison if last_piece else ()))
        return replace(problem, phases=tuple(phases)), segments


def _original_phases(split_problem, segments) -> list:
    """The phases of the mission before splitting, by original index, from the split mission."""
    out: dict = {}
    for n, (k, _, _) in enumerate(segments):
        out.setdefault(k, split_problem.phases[n])
    return [out[k] for k in sorted(out)]


def _phase_start(problem, k: int) -> float:
    return float(sum(problem.phases[j].duration for j in range(k)))


def _stage1_mode(time: float, s: ProgramSettings) -> str:
    if time < s.t1:
        return "vertical"
    if time < s.t2:
        return "turn"
    if time < s.t3:
        return "gravity"
    return "hold"


# -- the steering law --------------------------------------------------------------------------

class NewtonSteering:
    """Steering law of the program for the split mission (see :meth:`ProgramLayout.split_problem`).

    ``values``: the iterated numbers (SI): ``azimuth`` (if iterated), ``alpha_m``, ``rate_1``,
    ``rate_2`` or ``coast``. After a simulation, ``starts[k] = (time, state)`` holds the state at
    the start of each (split) phase.
    """

    def __init__(self, problem, layout: ProgramLayout, settings: ProgramSettings, segments,
                 launch_frame: np.ndarray, values: dict):
        self.problem = problem          # the split mission
        self.layout = layout
        self.settings = settings
        self.segments = segments
        self.values = dict(values)
        frame = np.asarray(launch_frame, dtype=float)
        self.up = frame[:, 0]
        site = problem.launch_site
        enu = np.asarray(enu_matrix(site.latitude, site.longitude), dtype=float)
        downrange = frame[:, 2]
        self.frame_azimuth = math.atan2(float(downrange @ enu[0]), float(downrange @ enu[1]))
        self.omega = problem.earth.rotation_rate
        self.floor = problem.earth.radius * (1.0 - problem.earth.flattening) - 2e3
        self.layout_coast = [p.is_coast for p in _original_phases(problem, segments)]
        self.starts: dict[int, tuple[float, np.ndarray]] = {}
        self._knot = (0.0, 0.0, 0.0)    # (time, elevation, rate) of the current upper segment
        self._hold = math.pi / 2

    @property
    def azimuth(self) -> float:
        return self.values.get("azimuth", self.settings.azimuth)

    # -- angles ------------------------------------------------------------------------------
    def relative_velocity_elevation(self, state) -> float:
        """theta_T: elevation of v - omega x r above the launch-point horizontal plane."""
        r, v = state[0:3], state[3:6]
        rel = np.array([v[0] + self.omega * r[1], v[1] - self.omega * r[0], v[2]])
        speed = math.sqrt(rel @ rel)
        return math.asin(max(-1.0, min(1.0, float(rel @ self.up) / speed))) if speed > 0 else math.pi / 2

    def inertial_velocity_elevation(self, state) -> float:
        v = state[3:6]
        return math.asin(max(-1.0, min(1.0, float(v @ self.up) / math.sqrt(v @ v))))

    def rate(self, phase: int, time: float) -> float:
        """Pitch rate (rad/s, positive nose-down) of original phase ``phase`` at ``time``."""
        key = self.layout.rate_keys.get(phase)
        if key is None:
            return 0.0
        if key == "final_rate":
            return self.settings.final_rate
        return self.values[key]

    def elevation(self, k: int, time: float, state) -> float:
        """Commanded elevation phi (rad) in split phase ``k``."""
        phase, mode, _ = self.segments[k]
        if mode == "vertical":
            return math.pi / 2
        if mode == "turn":
            return self.relative_velocity_elevation(state) + alpha_program(
                time, self.settings.t1, self.settings.a, self.values["alpha_m"])
        if mode == "gravity":
            return self.relative_velocity_elevation(state)
        if mode == "hold":
            return self._hold
        if self.layout_coast[phase]:
            return self.relative_velocity_elevation(state)      # unpowered: zero angle of attack
        t0, e0, r0 = self._knot
        split = self._split_time(phase)
        if split is not None and time > split:
            return e0 - r0 * (split - t0) - self.values["rate_2"] * (time - split)
        return e0 - r0 * (time - t0)

    def _split_time(self, phase: int) -> float | None:
        if phase != self.layout.split_phase or self.settings.split_offset is None:
            return None
        return self._knot[0] + self.settings.split_offset

    # -- simulator interface -------------------------------------------------------------------
    def start_phase(self, k: int, time: float, state) -> None:
        if k == 0:
            self.starts = {}
            self._hold = math.pi / 2
        self.starts[k] = (float(time), np.array(state, dtype=float))
        phase, mode, _ = self.segments[k]
        if mode == "hold":
            self._hold = self.elevation(k - 1, time, state)
        elif mode == "upper":
            elevation = self.elevation(k - 1, time, state) if k > 0 else math.pi / 2
            previous = self.segments[k - 1][0] if k > 0 else None
            if (self.settings.reorient_after_coast and previous is not None
                    and previous == self.layout.ignition_coast):
                elevation = self.inertial_velocity_elevation(state)
            self._knot = (float(time), elevation, self.rate(phase, time))

    def attitude(self, k: int, time: float, state):
        self.last_time, self.last_state = time, state     # the simulator's last call: the final state
        if state[0] * state[0] + state[1] * state[1] + state[2] * state[2] < self.floor * self.floor:
            raise TrajectoryAborted(f"the vehicle fell below the surface at t = {time:.1f} s")
        if self.segments[k][1] == "vertical":
            return math.pi / 2, 0.0
        return _fast_attitude(self.elevation(k, time, state), self.azimuth - self.frame_azimuth)

    def events(self, k: int):
        phase = self.segments[k][0]
        spec = self.problem.phases[k]
        if spec.fixed:
            return []
        if phase == self.layout.final:
            # the Newton design may move v_k* along the target ellipse (argument-of-perigee targeting)
            speed = self.values.get("cutoff_speed", self.settings.cutoff_speed)
            return [lambda t, x: math.sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5]) - speed]
        if spec.is_coast:
            t0 = self.starts[k][0]
            length = (self.values["coast"] if phase == self.layout.ignition_coast
                      else self.settings.coast_durations.get(phase, spec.min_duration))
            length = min(max(length, spec.min_duration), spec.max_duration)
            return [lambda t, x: t - (t0 + length)]
        return []


# -- joining the split flight -------------------------------------------------------------------

def merge_flight(flight, problem, segments):
    """The split ``flight`` (recorded) as a flight of the mission ``problem``'s own phases."""
    from ..simulate.forward import Flight
    from ..trajectory import PhaseTrajectory

    groups: dict[int, list[int]] = {}
    for n, (k, _, _) in enumerate(segments):
        groups.setdefault(k, []).append(n)
    phases, trajectories, events = [], [], []
    mode_names = {"vertical": "end of vertical rise", "turn": "end of program turn",
                  "gravity": "end of gravity turn"}
    for k, members in groups.items():
        pieces = [flight.phases[n] for n in members]
        trajs = [flight.trajectories[n] for n in members]
        series = {name: np.concatenate([pieces[0].series[name]] + [p.series[name][1:] for p in pieces[1:]])
                  for name in pieces[0].series}
        phases.append(PhaseResult(problem.phases[k].name, pieces[0].start_time, pieces[-1].end_time, series))
        trajectories.append(PhaseTrajectory(
            np.concatenate([trajs[0].time] + [t.time[1:] for t in trajs[1:]]),
            np.hstack([trajs[0].states] + [t.states[:, 1:] for t in trajs[1:]]),
            np.hstack([trajs[0].controls] + [t.controls[:, 1:] for t in trajs[1:]])))
        for n, piece in zip(members[:-1], pieces[:-1]):
            events.append((mode_names.get(segments[n][1], f"end of {piece.name}"), piece.end_time))
        events.append((f"end of {problem.phases[k].name}", pieces[-1].end_time))
    return Flight(problem, phases, trajectories, flight.insertion, events, flight.payload_mass)


# -- small helpers of the design ---------------------------------------------------------------

def injection_target(problem, true_anomaly: float | None = None) -> tuple[float, float, float]:
    """(r*, v*, theta*) at cut-off, SI: the target's insertion radius (default: the perigee radius,
    i.e. the orbit radius of a circular target), the vis-viva speed there and the flight-path angle
    that gives the target's angular momentum (0 at perigee; the target's own if it sets one).
    ``true_anomaly`` (rad): the point of the target ellipse at that true anomaly instead."""
    earth, target = problem.earth, problem.target
    if true_anomaly is not None:
        elements = OrbitalElements(target.semi_major_axis, target.eccentricity, 0.0, 0.0, 0.0, true_anomaly)
        position, velocity = state_from_elements(elements, earth.mu)
        return (float(np.linalg.norm(position)), float(np.linalg.norm(velocity)),
                flight_path_angle(np.concatenate([position, velocity])))
    radius = target.insertion_radius or target.perigee_radius
    speed = math.sqrt(earth.mu * (2.0 / radius - 1.0 / target.semi_major_axis))
    if target.flight_path_angle is not None:
        return radius, speed, target.flight_path_angle
    if target.insertion_radius is None:
        return radius, speed, 0.0
    momentum = math.sqrt(earth.mu * target.semi_major_axis * (1 - target.eccentricity ** 2))
    return radius, speed, math.acos(min(1.0, momentum / (radius * speed)))


def flight_path_angle(state) -> float:
    """Inertial flight-path angle (rad) of an ECI state: asin(r.v / (|r| |v|))."""
    r, v = np.asarray(state[0:3], dtype=float), np.asarray(state[3:6], dtype=float)
    return math.asin(max(-1.0, min(1.0, float(r @ v) / (np.linalg.norm(r) * np.linalg.norm(v)))))


def time_to_apogee(state, mu: float) -> float:
    """Time (s) from ``state`` (ECI, SI) to the apogee of its Keplerian arc (0 if past it, unbound
    or circular)."""
    r, v = np.asarray(state[0:3], dtype=float), np.asarray(state[3:6], dtype=float)
    rn = np.linalg.norm(r)
    energy = v @ v / 2 - mu / rn
    e_vec = ((v @ v - mu / rn) * r - (r @ v) * v) / mu
    e = np.linalg.norm(e_vec)
    if energy >= 0 or e < 1e-9 or r @ v < 0:
        return 0.0
    a = -mu / (2 * energy)
    nu = math.acos(float(np.clip(e_vec @ r / (e * rn), -1, 1)))        # in [0, pi): climbing
    ecc_anomaly = 2 * math.atan(math.sqrt((1 - e) / (1 + e)) * math.tan(nu / 2))
    mean = ecc_anomaly - e * math.sin(ecc_anomaly)
    return (math.pi - mean) / math.sqrt(mu / a ** 3)


class VerticalLaw:
    """Vertical flight (the pre-flight that finds the end of the program turn, t2)."""

    def attitude(self, phase_index, time, state):
        return math.pi / 2, 0.0
