"""Fly a mission as a rigid body (6-DOF) tracking an attitude history with a gimballed engine.

Physics, all from the shared models (nothing re-derived here):

- translation and rotation: :func:`ascentopt.dynamics.rigid_body.rigid_body_derivative` (ECI
  position/velocity, quaternion, body rates, Euler's equations with dI/dt) over the mission's
  Earth (gravity);
- air data: the mission's atmosphere, the air-relative velocity ``Earth.air_relative_velocity``
  minus the wind, in body axes, :func:`ascentopt.models.aero.aerodynamic_angles`;
- aerodynamics: ``aero.coefficients`` (C_A, C_N, C_m), forces and moments about the centre of
  mass with the c.p./c.g. arm :func:`aerodynamic_forces_body`, :func:`aerodynamic_moments_body`
  (thesis eqs. 2.23-2.27), X_CG from ``aero.centre_of_mass_offset``;
- thrust: ``Engine.thrust`` (vacuum thrust minus exit-area back-pressure loss) turned by the
  gimbal, force and moment about the c.g. from
  :func:`ascentopt.models.propulsion.gimballed_thrust_body`; the nozzle sits at the tail of the
  lowest attached core stage;
- mass properties: :func:`ascentopt.models.vehicle.mass_properties` (tabulated against the burned
  propellant within each segment, interpolated linearly, dI/dt from the same table), jumping at
  every jettison.

Actuators: per axis (pitch about body y, yaw about body z) a first-order lag
``d' = clip((d_cmd - d)/tau, +-rate limit)`` with the command clipped to the gimbal limit.
Roll: ideal roll control (an unlimited roll RCS with a PD loop, :mod:`.autopilot`), holding the
commanded frame's roll of zero. Coasts: ideal attitude (RCS assumed): the body follows the
commanded attitude exactly, only translation is integrated; at every ignition the rigid body
starts on the commanded attitude and rates, gimbals centred. ``ideal_attitude=True`` flies the
whole ascent that way (infinite-bandwidth attitude, thrust along the commanded axis): the 3-DOF
model of the optimizer in 6-DOF clothing.

Timeline: the mission's phases with the history's durations; an upper-stage ignition may be
delayed (the preceding coast lengthens; after a burn a coast gap is inserted) and a jettison
may be delayed (the element stays attached into the next phase). Engines burn their phase
(shut down at its end with any residual) or to depletion. The last burn ends at engine cut-off
on the target orbital energy (``cutoff="energy"``) or at burn-out, whichever comes first (the
phase's duration bound is the optimizer's, not the vehicle's); ``cutoff="profile"`` ends it at
the history's end time instead.

Guidance: upper-stage burns (those burning no element lit at lift-off) add the path correction
of :mod:`.autopilot` to the attitude program (altitude and cross-track errors from the reference
trajectory, fixed bandwidth); in the last burn the attitude program and the reference are taken
at the history time where the reference had the vehicle's orbital energy (``energy_indexed``,
predicted chunk by chunk) and the correction has terminal gains, so the errors vanish at cut-off
however early or late the stage gets there.

Wind: horizontal, an altitude table (:class:`WindProfile`, east/north components of the air's
velocity, linear between points, zero above the table) plus an optional 1-cosine
:class:`Gust` in altitude.

Integration: classical fixed-step RK4 (burns ``burn_step``, at most one actuator time constant;
coasts and ideal flight ``coast_step``; segments split at every event). The step is one CasADi
function, run in chunks of steps with ``mapaccum``; with ``jit`` (default) the step and the
256-step chunk loop are compiled to machine code by the system's C compiler (the interpreter is
used when there is none). The energy cut-off instant is found by root-finding on the step length.
Gains, actuator limits and guidance numbers are parameters of the compiled model, so one build
serves every dispersed flight (:class:`SixDofSimulator`, :mod:`ascentopt.montecarlo`).
"""

from __future__ import annotations

import functools
import math
import shutil
import tempfile
from dataclasses import dataclass, field, replace
from types import SimpleNamespace
from typing import Mapping

import casadi as ca
import numpy as np
from scipy.optimize import brentq

from ..dynamics.rigid_body import rigid_body_derivative
from ..frames import (body_axis_from_pitch_yaw, enu_basis_from_position, matrix_from_quaternion,
                      pitch_yaw_from_body_axis, quaternion_from_matrix)
from ..models.aero import (GENERIC_LENGTH, GENERIC_TABLE_NAME, aerodynamic_angles,
                           aerodynamic_forces_body, aerodynamic_moments_body)
from ..models.atmosphere import air_properties
from ..models.propulsion import Engine, gimballed_thrust_body
from ..models.vehicle import mass_properties
from ..mission.launch import launch_geometry
from ..orbit import OrbitalElements, state_from_elements
from ..results import make_insertion
from .autopilot import (AttitudeHistory, AutopilotDesign, EnergyCutoff, GuidanceDesign,
                        as_history, attitude_error, command_body_rates, command_quaternion,
                        design_bandwidth, gimbal_commands, path_correction, pid_gains,
                        terminal_gains, time_to_go)

__all__ = ["SixDofSettings", "WindProfile", "Gust", "Perturbation", "SixDofFlight",
           "SixDofSimulator", "fly"]

#: steps per compiled chunk (greedy: as many of the largest as fit, then smaller; no padding)
CHUNKS = (256, 64, 16, 4, 1)
#: largest chunk of an energy-indexed burn (the energy is extrapolated over one chunk)
CLOCK_CHUNK = 256
#: altitude grid of the wind table inside the compiled model (uniform), m
WIND_GRID = np.linspace(0.0, 80e3, 81)
#: Mach grid of the gain schedule's aerodynamic-stiffness table
SLOPE_MACH = np.linspace(0.0, 15.0, 301)
#: angle of attack of the secant slopes dC/dalpha of that table, rad
SLOPE_ALPHA = math.radians(1.0)

_INPUTS = ("thrust_vac", "exit_area", "mass", "cg", "ixx", "itt", "ixx_rate", "itt_rate", "nozzle",
           "nominal_thrust_vac", "nominal_cg", "nominal_itt", "pitch", "yaw", "pitch_rate",
           "yaw_rate", "ref_x", "ref_y", "ref_z", "ref_vx", "ref_vy", "ref_vz", "guidance",
           "thrusting", "terminal", "exhaust_speed")
_PARAMETERS = ("axial_scale", "normal_scale", "gimbal_limit", "gimbal_rate_limit", "time_constant",
               "min_bandwidth", "unstable_factor", "damping", "integral_ratio", "roll_bandwidth",
               "guidance_bandwidth", "guidance_damping", "guidance_max_angle", "target_energy",
               "terminal_min_time",
               "gust_altitude", "gust_length", "gust_east", "gust_north")
NU, NP = len(_INPUTS), len(_PARAMETERS) + 2 * WIND_GRID.size
N_BURN, N_IDEAL = 17, 6
_OUTPUTS = ("altitude", "alpha", "mach", "dynamic_pressure", "gimbal_pitch_command",
            "gimbal_yaw_command", "attitude_error", "thrust", "pitch", "yaw")


# =============================================================================================
# inputs of a flight
# =============================================================================================

@dataclass(frozen=True)
class WindProfile:
    """Horizontal wind against altitude: east and north components (m/s) of the air's velocity
    at each altitude (m), linear in between, zero above the last altitude (and above 80 km)."""

    altitude: tuple
    east: tuple
    north: tuple

    @classmethod
    def design(cls, peak_speed: float, azimuth: float) -> "WindProfile":
        """Synthetic design profile (not a standard): speed rising from 25 % of ``peak_speed``
        at the ground to the peak at 11 km, falling to 35 % at 20 km, 10 % at 40 km and zero at
        60 km; blowing toward ``azimuth`` (rad from north toward east)."""
        altitude = np.array([0.0, 11e3, 20e3, 40e3, 60e3])
        speed = peak_speed * np.array([0.25, 1.0, 0.35, 0.1, 0.0])
        return cls(tuple(altitude), tuple(speed * math.sin(azimuth)), tuple(speed * math.cos(azimuth)))

    def on_grid(self) -> np.ndarray:
        """(east, north) at WIND_GRID interleaved, as the compiled model takes them."""
        alt = np.asarray(self.altitude, float)
        east = np.interp(WIND_GRID, alt, np.asarray(self.east, float), right=0.0)
        north = np.interp(WIND_GRID, alt, np.asarray(self.north, float), right=0.0)
        return np.column_stack([east, north]).ravel()


@dataclass(frozen=True)
class Gust:
    """Discrete 1-cosine gust met while climbing: speed ``amplitude/2 (1 - cos(2 pi (h - h0)/L))``
    for h0 <= h <= h0 + L, blowing toward ``azimuth`` (rad from north toward east)."""

    altitude: float
    length: float
    amplitude: float
    azimuth: float = math.pi / 2


@dataclass(frozen=True)
class Perturbation:
    """Dispersions of one flight. Scale factors by element name (missing: 1); delays (s) by
    phase index: ``ignition_delay[i]`` delays the ignition starting phase i, ``separation_delay[i]``
    the jettison at the end of phase i (>= 0)."""

    thrust: Mapping[str, float] = field(default_factory=dict)
    isp: Mapping[str, float] = field(default_factory=dict)
    dry_mass: Mapping[str, float] = field(default_factory=dict)
    propellant_mass: Mapping[str, float] = field(default_factory=dict)
    axial_coefficient: float = 1.0
    normal_coefficient: float = 1.0
    centre_of_mass_offset: float = 0.0
    ignition_delay: Mapping[int, float] = field(default_factory=dict)
    separation_delay: Mapping[int, float] = field(default_factory=dict)
    wind: WindProfile | None = None
    gust: Gust | None = None


@dataclass(frozen=True)
class SixDofSettings:
    """Actuator, autopilot, guidance and integration settings (SI)."""

    gimbal_limit: float = math.radians(6.0)
    gimbal_rate_limit: float = math.radians(20.0)
    actuator_time_constant: float = 0.05
    burn_step: float = 0.05           # s, at most one actuator time constant is used
    coast_step: float = 0.5
    record_step: float = 0.2
    ideal_attitude: bool = False
    guidance: bool = True
    cutoff: str = "energy"
    nose_length: float | None = None
    autopilot: AutopilotDesign = AutopilotDesign()
    guidance_design: GuidanceDesign = GuidanceDesign()
    wind: WindProfile | None = None
    gust: Gust | None = None
    jit: bool = True                  # compile the burn step to machine code (needs a C compiler)
    energy_indexed: bool = True       # last burn: attitude program and reference by orbital energy

    @classmethod
    def from_problem(cls, problem, **overrides) -> "SixDofSettings":
        """Actuator limits and time constant from the mission's ``[verification]`` section."""
        v = problem.verification
        values = dict(gimbal_limit=v.gimbal_limit, gimbal_rate_limit=v.gimbal_rate_limit,
                      actuator_time_constant=v.actuator_time_constant)
        values.update(overrides)
        return cls(**values)


# =============================================================================================
# the compiled model
# =============================================================================================

def _named(vector, names):
    return SimpleNamespace(**{n: vector[k] for k, n in enumerate(names)})


class _Model:
    """CasADi functions of one mission's environment and aerodynamics (built once, cached)."""

    def __init__(self, earth, atmosphere, aero, reference_area: float, frame: np.ndarray,
                 jit: bool = True):
        self.earth, self.atmosphere, self.aero, self.area = earth, atmosphere, aero, reference_area
        self.frame = ca.DM(frame)
        self.launch_quaternion = ca.DM(quaternion_from_matrix(frame.T))
        self.slope_table = self._slope_table()
        xb, xi = ca.SX.sym("x", N_BURN), ca.SX.sym("x", N_IDEAL)
        u, p = ca.SX.sym("u", NU), ca.SX.sym("p", NP)
        burn_rhs, burn_out, _ = self._burn(xb, u, p)
        ideal_rhs, ideal_out, command = self._ideal(xi, u, p)
        self.rhs = {"burn": ca.Function("rhs_burn", [xb, u, p], [burn_rhs]),
                    "ideal": ca.Function("rhs_ideal", [xi, u, p], [ideal_rhs])}
        self.outputs = {"burn": ca.Function("out_burn", [xb, u, p], [burn_out]),
                        "ideal": ca.Function("out_ideal", [xi, u, p], [ideal_out])}
        self.command = ca.Function("command", [xi, u, p], list(command))
        steps = {mode: _rk4_step(f, f.size1_in(0)) for mode, f in self.rhs.items()}
        self.step = dict(steps)
        self._maps: dict = {}
        self.compiled = False
        if jit:
            # the burn step to machine code, and the largest chunk as one compiled loop (no
            # per-step dispatch); any compiler failure leaves the interpreted functions
            step = _compiled(steps["burn"], "rk4_burn", [steps["burn"].sx_in(i) for i in range(3)])
            if step is not None:
                self.step["burn"] = step
                x, packed, p = ca.MX.sym("x", N_BURN), ca.MX.sym("U", 1 + 3 * NU, CHUNKS[0]), ca.MX.sym("p", NP)
                loop = steps["burn"].mapaccum(f"loop_burn_{CHUNKS[0]}", CHUNKS[0])
                chunk = _compiled(loop, f"chunk_burn_{CHUNKS[0]}", [x, packed, p])
                if chunk is not None:
                    self._maps[("chunk", "burn", CHUNKS[0])] = chunk
                self.compiled = True

    def chunk(self, mode: str, count: int) -> ca.Function:
        """``count`` RK4 steps of a mode in one call (``mapaccum``, cached)."""
        key = ("chunk", mode, count)
        if key not in self._maps:
            self._maps[key] = self.step[mode].mapaccum(f"chunk_{mode}_{count}", count)
        return self._maps[key]

    def mapped(self, kind: str, mode: str, count: int) -> ca.Function:
        """``outputs`` (or another function table) of a mode mapped over ``count`` columns."""
        key = (kind, mode, count)
        if key not in self._maps:
            self._maps[key] = getattr(self, kind)[mode].map(count)
        return self._maps[key]

    def _slope_table(self) -> ca.Function:
        """Secant slopes (C_N, C_m)(M, alpha_0)/alpha_0 of the nominal aerodynamics against Mach
        (power on), for the gain schedule: tabulated once so the schedule costs no second
        aerodynamic evaluation per step. Linear in Mach between SLOPE_MACH points."""
        alpha = SLOPE_ALPHA
        _, normal, moment = self.aero.coefficients(SLOPE_MACH, np.full(SLOPE_MACH.size, alpha), True)
        values = np.column_stack([np.asarray(normal, float).ravel(), np.asarray(moment, float).ravel()]) / alpha
        return ca.interpolant("slopes", "linear", [SLOPE_MACH], values.ravel().tolist())

    # -- pieces ---------------------------------------------------------------------------
    def _wind(self, r, altitude, p, P):
        """Wind velocity (ECI) at position r: table + gust, east/north of the local sphere."""
        # piecewise-linear table as a sum of hat functions on the uniform grid (CasADi's
        # parametric interpolant costs ~10 us per call for a table passed as a parameter)
        spacing = WIND_GRID[1] - WIND_GRID[0]
        z = (ca.fmin(ca.fmax(altitude, WIND_GRID[0]), WIND_GRID[-1]) - WIND_GRID[0]) / spacing
        weights = ca.fmax(0, 1 - ca.fabs(z - ca.DM(np.arange(WIND_GRID.size))))
        table = ca.reshape(p[len(_PARAMETERS):], 2, WIND_GRID.size)
        east_north = ca.mtimes(table, weights)
        inside = ca.logic_and(altitude >= P.gust_altitude, altitude <= P.gust_altitude + P.gust_length)
        shape = 0.5 * (1 - ca.cos(2 * math.pi * (altitude - P.gust_altitude) / ca.fmax(P.gust_length, 1.0)))
        gust = ca.if_else(inside, shape, 0)
        basis = enu_basis_from_position(r)
        return (basis[0, :].T * (east_north[0] + gust * P.gust_east)
                + basis[1, :].T * (east_north[1] + gust * P.gust_north))

    def _commanded(self, r, v, U, P, thrust_acceleration):
        """(commanded quaternion, commanded body rates) incl. the guidance correction."""
        axis = ca.mtimes(self.frame, body_axis_from_pitch_yaw(U.pitch, U.yaw))
        reference_r = ca.vertcat(U.ref_x, U.ref_y, U.ref_z)
        reference_v = ca.vertcat(U.ref_vx, U.ref_vy, U.ref_vz)
        acceleration = ca.fmax(thrust_acceleration, 1e-3)
        remaining = time_to_go(r, v, P.target_energy, self.earth.mu, acceleration,
                               ca.fmax(U.exhaust_speed, 1.0))
        bandwidth, damping = terminal_gains(ca.fmax(remaining, P.terminal_min_time))
        terminal = U.terminal > 0.5
        corrected = path_correction(r, v, reference_r, reference_v, axis, acceleration,
                                    ca.if_else(terminal, bandwidth, P.guidance_bandwidth),
                                    ca.if_else(terminal, damping, P.guidance_damping),
                                    P.guidance_max_angle)
        axis = ca.if_else(U.guidance > 0.5, corrected, axis)
        pitch, yaw = pitch_yaw_from_body_axis(ca.mtimes(self.frame.T, axis))
        quaternion = command_quaternion(pitch, yaw, self.launch_quaternion)
        rates = command_body_rates(U.pitch, U.yaw, U.pitch_rate, U.yaw_rate, self.launch_quaternion)
        return quaternion, rates

    def _loads(self, r, v, quaternion, U, P, p):
        """Air data, aerodynamic force and moment (body), thrust and ambient pressure."""
        body_from_eci = matrix_from_quaternion(quaternion)
        altitude = self.earth.altitude(r)
        air = self.earth.air_relative_velocity(r, v) - self._wind(r, altitude, p, P)
        air_body = ca.mtimes(body_from_eci, air)
        alpha, phi, speed = aerodynamic_angles(air_body[0], air_body[1], air_body[2])
        density, pressure, speed_of_sound = air_properties(self.atmosphere, altitude)
        mach = speed / speed_of_sound
        dynamic_pressure = 0.5 * density * speed ** 2
        axial, normal, moment = self.aero.coefficients(mach, alpha, U.thrusting)
        normal, moment = normal * P.normal_scale, moment * P.normal_scale
        force = ca.vertcat(*aerodynamic_forces_body(dynamic_pressure, axial * P.axial_scale, normal,
                                                    self.area, phi))
        torque = ca.vertcat(*aerodynamic_moments_body(dynamic_pressure, normal, moment, self.area,
                                                      self.aero.reference_length,
                                                      self._offset(U.cg), phi))
        thrust = Engine.thrust(SimpleNamespace(vacuum_thrust=U.thrust_vac, exit_area=U.exit_area),
                               pressure)
        return SimpleNamespace(altitude=altitude, alpha=alpha, mach=mach, q=dynamic_pressure,
                               force=force, torque=torque, thrust=thrust, pressure=pressure,
                               body_from_eci=body_from_eci)

    def _offset(self, centre_of_mass):
        offset = getattr(self.aero, "centre_of_mass_offset", None)
        return offset(centre_of_mass) if offset is not None else 0

    def _attitude_outputs(self, body_from_eci):
        return pitch_yaw_from_body_axis(ca.mtimes(self.frame.T, body_from_eci[0, :].T))

    @staticmethod
    def _inertia(U):
        return (ca.diag(ca.vertcat(U.ixx, U.itt, U.itt)),
                ca.diag(ca.vertcat(U.ixx_rate, U.itt_rate, U.itt_rate)))

    # -- the two right-hand sides ------------------------------------------------------------
    def _burn(self, x, u, p):
        U, P = _named(u, _INPUTS), _named(p, _PARAMETERS)
        r, v, quaternion, w = x[0:3], x[3:6], x[6:10], x[10:13]
        deflection, integral = x[13:15], x[15:17]
        loads = self._loads(r, v, quaternion, U, P, p)
        q_cmd, w_cmd = self._commanded(r, v, U, P, loads.thrust / U.mass)
        # gain schedule from the flight condition and the nominal vehicle
        nominal_thrust = Engine.thrust(SimpleNamespace(vacuum_thrust=U.nominal_thrust_vac,
                                                       exit_area=U.exit_area), loads.pressure)
        effectiveness = nominal_thrust * (U.nozzle - U.nominal_cg) / U.nominal_itt
        slopes = self.slope_table(ca.fmin(loads.mach, SLOPE_MACH[-1]))
        slope = slopes[1] + self._offset(U.nominal_cg) * slopes[0]
        stiffness = loads.q * self.area * self.aero.reference_length * slope / U.nominal_itt
        bandwidth = design_bandwidth(stiffness, P.min_bandwidth, P.unstable_factor)
        gains = pid_gains(effectiveness, stiffness, bandwidth, P.damping, P.integral_ratio)
        error = attitude_error(quaternion, q_cmd)
        rate_error = w - w_cmd
        command, raw, integral_rate = gimbal_commands(error, rate_error, integral, gains, P.gimbal_limit)
        deflection_rate = ca.fmin(ca.fmax((command - deflection) / P.time_constant,
                                          -P.gimbal_rate_limit), P.gimbal_rate_limit)
        thrust_force, thrust_torque = gimballed_thrust_body(loads.thrust, deflection[0], deflection[1],
                                                            U.nozzle - U.cg)
        roll_kp, roll_kd, _ = pid_gains(1.0, 0.0, P.roll_bandwidth, P.damping, 0.0)
        roll_torque = -U.ixx * (roll_kp * error[0] + roll_kd * rate_error[0])
        inertia, inertia_rate = self._inertia(U)
        rigid = rigid_body_derivative(x[0:13], loads.force + thrust_force,
                                      loads.torque + thrust_torque + ca.vertcat(roll_torque, 0, 0),
                                      U.mass, inertia, inertia_rate, self.earth)
        pitch, yaw = self._attitude_outputs(loads.body_from_eci)
        outputs = ca.vertcat(loads.altitude, loads.alpha, loads.mach, loads.q, raw[0], raw[1],
                             ca.norm_2(error), loads.thrust, pitch, yaw)
        return ca.vertcat(rigid, deflection_rate, integral_rate), outputs, (q_cmd, w_cmd)

    def _ideal(self, x, u, p):
        U, P = _named(u, _INPUTS), _named(p, _PARAMETERS)
        r, v = x[0:3], x[3:6]
        # the commanded attitude needs the thrust acceleration for the guidance: thrust at the
        # ambient pressure does not depend on the attitude
        thrust = Engine.thrust(SimpleNamespace(vacuum_thrust=U.thrust_vac, exit_area=U.exit_area),
                               self.atmosphere.pressure(self.earth.altitude(r)))
        q_cmd, w_cmd = self._commanded(r, v, U, P, thrust / U.mass)
        loads = self._loads(r, v, q_cmd, U, P, p)
        thrust_force, _ = gimballed_thrust_body(loads.thrust, 0, 0, U.nozzle - U.cg)
        inertia, _ = self._inertia(U)
        state = ca.vertcat(r, v, q_cmd, 0, 0, 0)
        rigid = rigid_body_derivative(state, loads.force + thrust_force, ca.DM.zeros(3), U.mass,
                                      inertia, None, self.earth)
        pitch, yaw = self._attitude_outputs(loads.body_from_eci)
        outputs = ca.vertcat(loads.altitude, loads.alpha, loads.mach, loads.q, 0, 0, 0,
                             loads.thrust, pitch, yaw)
        return rigid[0:6], outputs, (q_cmd, w_cmd)


#: C compiler options of the JIT-compiled step (CasADi "shell" compiler: the system's cc)
_JIT_FLAGS = ["-O1"]


def _compiled(function: ca.Function, name: str, symbols) -> ca.Function | None:
    """``function`` compiled to machine code by the system's C compiler (CasADi JIT, "shell"
    compiler; about 3x faster than CasADi's virtual machine), or None when that fails."""
    # compiled in a private directory that is removed once the library is loaded (it stays
    # mapped), so that no file is left behind even by a worker that is killed later
    directory = tempfile.mkdtemp(prefix="ascentopt_jit_")
    options = {"jit": True, "compiler": "shell", "jit_cleanup": False,
               "jit_options": {"flags": _JIT_FLAGS, "directory": directory + "/", "cleanup": False,
                               "verbose": False}}
    try:
        compiled = ca.Function(f"{name}_compiled", list(symbols), function.call(list(symbols)), options)
        compiled(*[np.zeros(compiled.size_in(i)) for i in range(compiled.n_in())])   # compile now
    except Exception:   # noqa: BLE001 - any compiler problem: keep the interpreter
        return None
    finally:
        shutil.rmtree(directory, ignore_errors=True)
    return compiled


def _rk4_step(rhs: ca.Function, size: int) -> ca.Function:
    """One classical RK4 step; input column [h, u(t), u(t + h/2), u(t + h)]."""
    x = ca.SX.sym("x", size)
    packed = ca.SX.sym("U", 1 + 3 * NU)
    p = ca.SX.sym("p", NP)
    h, u0, uh, u1 = packed[0], packed[1:1 + NU], packed[1 + NU:1 + 2 * NU], packed[1 + 2 * NU:]
    k1 = rhs(x, u0, p)
    k2 = rhs(x + 0.5 * h * k1, uh, p)
    k3 = rhs(x + 0.5 * h * k2, uh, p)
    k4 = rhs(x + h * k3, u1, p)
    return ca.Function("rk4", [x, packed, p], [x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)])


@functools.lru_cache(maxsize=8)
def _model(earth, atmosphere, aero, reference_area, frame_bytes, jit) -> _Model:
    frame = np.frombuffer(frame_bytes).reshape(3, 3)
    return _Model(earth, atmosphere, aero, reference_area, frame, jit)


# =============================================================================================
# the flight
# =============================================================================================

@dataclass
class SixDofFlight:
    """A 6-DOF ascent: recorded series (NLP units: m, m/s, deg, Pa, Pa deg, plus gimbal angles
    and commands in deg), insertion, events, why the last burn ended and what was left."""

    series: dict[str, np.ndarray]
    insertion: object
    events: list[tuple[str, float]]
    cutoff: str
    propellant_margin: float            # kg left in the last burn's elements at cut-off (the
                                        # dispersed load less what burned; any reserve included)
    max_gimbal: float                   # rad, largest deflection on either axis
    max_gimbal_command: float           # rad, largest unclipped command
    steps: int

    def peak(self, name: str, where=None) -> float:
        values = self.series[name]
        if where is not None:
            values = values[where]
        return float(np.max(values)) if values.size else 0.0


@dataclass
class _Interval:
    phase: int                 # mission phase (configuration, burning set)
    start: float
    end: float
    command_phase: int         # history phase giving the attitude
    shift: float               # actual time - history time
    burning: tuple[str, ...]
    final: bool = False
    guided: bool = False
    gap: bool = False          # a coast inserted by a delayed ignition after a burn


class SixDofSimulator:
    """A mission, the history to track and the settings, compiled once; :meth:`fly` flies it
    with optional dispersions (:class:`Perturbation`)."""

    def __init__(self, problem, history, settings: SixDofSettings | None = None,
                 payload_mass: float | None = None):
        self.problem = problem
        self.history: AttitudeHistory = as_history(history)
        if len(self.history) != len(problem.phases):
            raise ValueError(f"the attitude history has {len(self.history)} phases, the mission "
                             f"{len(problem.phases)}")
        self.settings = settings or SixDofSettings.from_problem(problem)
        if self.settings.cutoff not in ("energy", "profile"):
            raise ValueError('cutoff must be "energy" or "profile"')
        if payload_mass is None:
            payload_mass = self.history.payload_mass
        vehicle = problem.vehicle
        self.vehicle = replace(vehicle, payload_mass=vehicle.payload_mass if payload_mass is None
                               else float(payload_mass))
        frame, (self.r0, self.v0) = launch_geometry(problem)
        self.model = _model(problem.earth, problem.atmosphere, vehicle.aero,
                            float(vehicle.reference_area), np.ascontiguousarray(frame).tobytes(),
                            bool(self.settings.jit))
        self.nose_length = self._nose_length()
        self.cutoff = self._energy_cutoff()
        self._residual = self.cutoff.function()
        self._residual_maps = {n: self._residual.map(n) for n in CHUNKS}
        self.clock = (_EnergyClock(self.history.phases[-1], self._residual, self.cutoff.target_energy)
                      if self.settings.energy_indexed and self.history.has_reference
                      and self.settings.cutoff == "energy" else None)
        lit = set(problem.phases[0].burning)
        self.guided = {i for i, ph in enumerate(problem.phases)
                       if ph.burning and not lit & set(ph.burning)}

    def _nose_length(self) -> float:
        if self.settings.nose_length is not None:
            return float(self.settings.nose_length)
        stack = sum(s.length or 0.0 for s in self.vehicle.stages)
        if getattr(self.vehicle.aero, "name", "") == GENERIC_TABLE_NAME and stack < GENERIC_LENGTH:
            return GENERIC_LENGTH - stack          # the table's 18 m body
        return 0.0

    def _energy_cutoff(self) -> EnergyCutoff:
        mu = self.problem.earth.mu
        final = self.history.final_state()
        if final is not None:
            return EnergyCutoff.from_state(final[0:3], final[3:6], mu)
        target = self.problem.target
        state = state_from_elements(OrbitalElements(target.semi_major_axis, target.eccentricity,
                                                    0.0, 0.0, 0.0, 0.0), mu)
        return EnergyCutoff.from_state(state[0], state[1], mu)

    # -- parameters of one flight -------------------------------------------------------------
    def _parameters(self, perturbation: Perturbation) -> np.ndarray:
        s, a, g = self.settings, self.settings.autopilot, self.settings.guidance_design
        wind = perturbation.wind or s.wind
        gust = perturbation.gust or s.gust
        values = dict(axial_scale=perturbation.axial_coefficient,
                      normal_scale=perturbation.normal_coefficient, gimbal_limit=s.gimbal_limit,
                      gimbal_rate_limit=s.gimbal_rate_limit, time_constant=s.actuator_time_constant,
                      min_bandwidth=a.min_bandwidth, unstable_factor=a.unstable_factor,
                      damping=a.damping, integral_ratio=a.integral_ratio,
                      roll_bandwidth=a.roll_bandwidth,
                      guidance_bandwidth=g.bandwidth, guidance_damping=g.damping,
                      guidance_max_angle=g.max_angle, target_energy=self.cutoff.target_energy,
                      terminal_min_time=g.terminal_min_time,
                      gust_altitude=gust.altitude if gust else -1.0,
                      gust_length=gust.length if gust else 0.0,
                      gust_east=gust.amplitude * math.sin(gust.azimuth) if gust else 0.0,
                      gust_north=gust.amplitude * math.cos(gust.azimuth) if gust else 0.0)
        table = wind.on_grid() if wind else np.zeros(2 * WIND_GRID.size)
        return np.concatenate([[values[n] for n in _PARAMETERS], table])

    def _timeline(self, perturbation: Perturbation) -> list[_Interval]:
        phases, history = self.problem.phases, self.history
        delays = [0.0] * len(phases)
        for i in range(1, len(phases)):
            if phases[i].burning and set(phases[i].burning) - set(phases[i - 1].burning):
                delays[i] = float(perturbation.ignition_delay.get(i, 0.0))
        plan, t = [], 0.0
        for i, phase in enumerate(phases):
            duration = max(history.end_time(i) - history.start_time(i), 0.0)
            following = delays[i + 1] if i + 1 < len(phases) else 0.0
            gap = 0.0
            if phase.is_coast:
                duration = max(duration + following, 0.0)
            else:
                gap = max(following, 0.0)
            final = i == len(phases) - 1
            if final and self.settings.cutoff == "energy":
                duration = math.inf        # until the target energy or burn-out
            plan.append(_Interval(i, t, t + duration, i, t - history.start_time(i), phase.burning,
                                  final, self.settings.guidance and i in self.guided))
            t += duration
            if gap > 0:
                plan.append(_Interval(i, t, t + gap, i, plan[-1].shift, (), gap=True))
                t += gap
        return plan

    # -- flying -----------------------------------------------------------------------------
    def fly(self, perturbation: Perturbation | None = None) -> SixDofFlight:
        return _Flight(self, perturbation or Perturbation()).run()


class _Flight:
    """State of one flight while it is flown (segments, propellant, records)."""

    def __init__(self, sim: SixDofSimulator, perturbation: Perturbation):
        self.sim, self.perturbation = sim, perturbation
        self.model, self.settings = sim.model, sim.settings
        self.nominal = sim.vehicle
        self.actual = _dispersed_vehicle(sim.vehicle, perturbation)
        self.p = sim._parameters(perturbation)
        self.remaining = {e.name: e.total_propellant_mass for e in self.actual.elements}
        self.remaining_nominal = {e.name: e.total_propellant_mass for e in self.nominal.elements}
        self.x = np.concatenate([sim.r0, sim.v0, np.zeros(N_BURN - 6)])
        self.mode = None
        self.records: list[tuple[np.ndarray, np.ndarray, np.ndarray, str]] = []
        self.events: list[tuple[str, float]] = []
        self.max_gimbal = 0.0
        self.steps = 0

    def run(self) -> SixDofFlight:
        sim = self.sim
        plan = sim._timeline(self.perturbation)
        jettisons = []
        for interval in plan:
            phase = sim.problem.phases[interval.phase]
            if phase.jettison and not interval.gap:
                delay = max(float(self.perturbation.separation_delay.get(interval.phase, 0.0)), 0.0)
                jettisons.append([interval.end + delay, phase.jettison])
        self.attached = set(self.actual.names)
        cutoff, t = "profile end", 0.0
        for interval in plan:
            t, reason = self._fly_interval(interval, jettisons)
            if interval.final:
                cutoff = reason
            self.events.append((f"end of {sim.problem.phases[interval.phase].name}", t))
        mass = self._inputs_for(plan[-1], t, self._configuration(plan[-1], t))(np.array([t]))[2, 0]
        insertion = make_insertion(sim.problem.earth, t, np.concatenate([self.x[0:6], [mass]]))
        margin = sum(self.remaining[n] for n in sim.problem.phases[-1].burning)
        series = self._series()
        command = np.abs(np.concatenate([series["gimbal_pitch_command"], series["gimbal_yaw_command"]]))
        return SixDofFlight(series, insertion, self.events, cutoff, margin, self.max_gimbal,
                            math.radians(float(command.max())), self.steps)

    # -- configuration ---------------------------------------------------------------------
    def _configuration(self, interval: _Interval, t: float):
        burning = tuple(n for n in interval.burning
                        if n in self.attached and self.remaining[n] > 1e-9)
        return burning

    def _fly_interval(self, interval: _Interval, jettisons) -> tuple[float, str]:
        t, end = interval.start, interval.end
        reason = "profile end" if self.settings.cutoff == "profile" else "maximum duration"
        while t < end - 1e-9:
            for item in jettisons:
                if item[0] <= t + 1e-9 and item[1]:
                    self.attached -= set(item[1])
                    self.events.append((f"jettison {', '.join(item[1])}", t))
                    item[1] = ()
            burning = self._configuration(interval, t)
            if interval.final and math.isinf(end) and not burning:
                return t, reason
            stop = end
            pending = [item[0] for item in jettisons if item[1] and item[0] > t + 1e-9]
            if pending:
                stop = min(stop, min(pending))
            depletion = self._depletion_time(interval, burning, t, stop)
            if depletion < stop:
                stop = depletion
            inputs = self._inputs_for(interval, t, burning)
            watch = interval.final and self.settings.cutoff == "energy" and bool(burning)
            t_new, fired = self._integrate(interval, burning, t, stop, inputs, watch)
            self._burn_propellant(interval, burning, t, t_new)
            if fired:
                return t_new, "target energy"
            if depletion <= t_new + 1e-9 and burning:
                self.events.append((f"burn-out {', '.join(burning)}", t_new))
                if interval.final:
                    reason = "burn-out"
            t = t_new
        return t, reason

    def _throttle(self, interval: _Interval, times):
        if not self.sim.problem.phases[interval.phase].throttle:
            return np.ones_like(times)
        history = self.sim.history.phases[interval.command_phase]
        return history.sample(times - interval.shift)["throttle"]

    def _burned_time(self, interval, t0, times):
        """Integral of the throttle from t0 (full-throttle-equivalent seconds)."""
        times = np.atleast_1d(times)
        if not self.sim.problem.phases[interval.phase].throttle:
            return times - t0
        grid = np.linspace(t0, max(times.max(), t0 + 1e-9), 401)
        throttle = self._throttle(interval, grid)
        cumulative = np.concatenate([[0.0], np.cumsum(0.5 * (throttle[1:] + throttle[:-1]) * np.diff(grid))])
        return np.interp(times, grid, cumulative)

    def _depletion_time(self, interval, burning, t0, t1) -> float:
        if not burning:
            return math.inf
        seconds = min(self.remaining[n] / self.actual.element(n).mass_flow for n in burning)
        if not self.sim.problem.phases[interval.phase].throttle:
            return t0 + seconds
        if not math.isfinite(t1):          # the slowest burn: all at the lowest throttle
            lowest = min(self.actual.element(n).engine.throttle_min for n in burning)
            t1 = t0 + seconds / lowest
        grid = np.linspace(t0, t1, 401)
        burned = self._burned_time(interval, t0, grid)
        return float(np.interp(seconds, burned, grid)) if burned[-1] >= seconds else math.inf

    def _burn_propellant(self, interval, burning, t0, t1):
        seconds = float(self._burned_time(interval, t0, np.array([t1]))[0])
        for name in burning:
            self.remaining[name] = max(self.remaining[name] - self.actual.element(name).mass_flow * seconds, 0.0)
            nominal = self.nominal.element(name).mass_flow * seconds
            self.remaining_nominal[name] = max(self.remaining_nominal[name] - nominal, 0.0)

    # -- per-step inputs --------------------------------------------------------------------
    def _inputs_for(self, interval: _Interval, t0: float, burning):
        """A function times -> inputs (NU x n) of the segment starting at t0."""
        sim = self.sim
        attached = tuple(n for n in self.actual.names if n in self.attached)
        actual = [self.actual.element(n) for n in burning]
        nominal = [self.nominal.element(n) for n in burning]
        exit_area = sum(e.count * e.engine.exit_area for e in actual)
        nozzle = sim.nose_length + sum(s.length or 2 * 0.5 * (self.actual.diameter or 1.0)
                                       for s in self.actual.stages if s.name in attached)
        span = min((self.remaining[e.name] / e.mass_flow for e in actual), default=1.0)
        tables = (_mass_table(self.actual, attached, self.remaining, actual, span, sim.nose_length),
                  _mass_table(self.nominal, attached, self.remaining_nominal, nominal, span, sim.nose_length))
        history = sim.history.phases[interval.command_phase]
        offset = self.perturbation.centre_of_mass_offset
        thrust_actual = sum(e.vacuum_thrust for e in actual)
        thrust_nominal = sum(e.vacuum_thrust for e in nominal)
        guided = 1.0 if interval.guided and burning and sim.history.has_reference else 0.0
        terminal = 1.0 if guided and interval.final and self.settings.cutoff == "energy" else 0.0
        flow_nominal = sum(e.mass_flow for e in nominal)
        exhaust = thrust_nominal / flow_nominal if flow_nominal > 0 else 1.0

        def inputs(times, command_times=None, rate_scale=1.0):
            times = np.atleast_1d(np.asarray(times, float))
            throttle = self._throttle(interval, times)
            seconds = self._burned_time(interval, t0, times)
            props, props_nominal = (_interpolate_table(table, seconds, throttle) for table in tables)
            if command_times is None:
                command_times = times - interval.shift
            command = history.sample(command_times)
            command["pitch_rate"] = command["pitch_rate"] * rate_scale
            command["yaw_rate"] = command["yaw_rate"] * rate_scale
            reference = history.reference(command_times)
            if reference is None:
                reference = (np.zeros((3, times.size)), np.zeros((3, times.size)))
            n = times.size
            rows = [throttle * thrust_actual, np.full(n, exit_area), props[0], props[1] + offset,
                    props[2], props[3], props[4], props[5], np.full(n, nozzle),
                    throttle * thrust_nominal, props_nominal[1], props_nominal[3],
                    command["pitch"], command["yaw"], command["pitch_rate"], command["yaw_rate"],
                    *reference[0], *reference[1], np.full(n, guided),
                    np.full(n, 1.0 if burning else 0.0), np.full(n, terminal), np.full(n, exhaust)]
            return np.vstack(rows)
        return inputs

    # -- integration ------------------------------------------------------------------------
    def _integrate(self, interval, burning, t0, t1, inputs, watch) -> tuple[float, bool]:
        mode = "ideal" if (self.settings.ideal_attitude or not burning) else "burn"
        size = N_BURN if mode == "burn" else N_IDEAL
        if mode == "burn" and self.mode != "burn":
            self._start_rigid_body(inputs(np.array([t0])))
        self.mode = mode
        step = (min(self.settings.burn_step, self.settings.actuator_time_constant)
                if mode == "burn" else self.settings.coast_step)
        n = max(1, int(math.ceil((t1 - t0) / step - 1e-9)))
        h = (t1 - t0) / n
        clock = self.sim.clock if (watch and interval.guided and self.sim.clock is not None) else None
        packed = None
        if clock is None:
            u = inputs(t0 + 0.5 * h * np.arange(2 * n + 1))
            packed = np.vstack([np.full((1, n), h), u[:, 0:-1:2], u[:, 1::2], u[:, 2::2]])
        else:
            energies = [(t0, float(self.sim._residual(self.x[0:6])) + self.sim.cutoff.target_energy)]
        every = max(1, int(round(self.settings.record_step / h)))
        x, first = self.x[:size].copy(), 0
        for count in _chunk_sizes(n, CLOCK_CHUNK if clock is not None else CHUNKS[0]):
            if clock is None:
                block = packed[:, first:first + count]
            else:
                block = self._energy_indexed_block(inputs, clock, energies, t0 + first * h, h, count)
            states = np.asarray(self.model.chunk(mode, count)(x, block, self.p))
            self.steps += count
            if not np.isfinite(states).all():
                raise FloatingPointError(
                    f"the {'rigid-body' if mode == 'burn' else 'translational'} state became "
                    f"non-finite between t = {t0 + first * h:.2f} s and {t0 + (first + count) * h:.2f} s")
            if watch:
                residual = np.asarray(self.sim._residual_maps[count](states[0:6])).ravel()
                if clock is not None:
                    ends = t0 + (first + 1 + np.arange(count)) * h
                    energy = residual + self.sim.cutoff.target_energy
                    if count >= 3:
                        energies[:] = [(ends[k], energy[k]) for k in (0, count // 2, count - 1)]
                crossed = np.flatnonzero(residual >= 0.0)
                if crossed.size:
                    k = int(crossed[0])
                    before = x if k == 0 else states[:, k - 1]
                    t_before = t0 + (first + k) * h
                    self._record(mode, states[:, :k], block[:, :k], first, every, t0, h)
                    t_cut, x_cut = self._cutoff_step(mode, before, t_before, h, inputs, block[:, k])
                    self._store(mode, x_cut)
                    self._record_point(mode, x_cut, inputs(np.array([t_cut]))[:, 0], t_cut)
                    return t_cut, True
            self._record(mode, states, block, first, every, t0, h)
            x = states[:, -1].copy()
            first += count
            if mode == "burn":
                x[6:10] /= np.linalg.norm(x[6:10])
                self.max_gimbal = max(self.max_gimbal, float(np.abs(states[13:15]).max()))
        self._store(mode, x)
        return t1, False

    def _energy_indexed_block(self, inputs, clock, energies, t_first, h, count):
        """Packed inputs of ``count`` steps whose attitude program and reference trajectory are
        taken at the history time where the reference had the energy the vehicle is predicted
        to have (quadratic extrapolation of the last chunk; the reference slope at the start).
        The rate feed-forward is scaled by d(history time)/dt."""
        times = t_first + 0.5 * h * np.arange(2 * count + 1)
        ts, es = np.array(energies).T
        if np.unique(ts).size < 3:
            predicted = es[-1] + clock.slope(es[-1]) * (times - ts[-1])
        else:
            predicted = np.polyval(np.polyfit(ts - ts[-1], es, 2), times - ts[-1])
        history_times = clock(predicted)
        rate = np.gradient(history_times, times) if times.size > 1 else np.ones(1)
        u = inputs(times, history_times, rate)
        return np.vstack([np.full((1, count), h), u[:, 0:-1:2], u[:, 1::2], u[:, 2::2]])

    def _start_rigid_body(self, u0):
        quaternion, rates = self.model.command(self.x[0:6], u0[:, 0], self.p)
        self.x[6:10] = np.asarray(quaternion).ravel()
        self.x[10:13] = np.asarray(rates).ravel()
        self.x[13:17] = 0.0

    def _store(self, mode, x):
        size = N_BURN if mode == "burn" else N_IDEAL
        self.x[:size] = x

    def _cutoff_step(self, mode, x, t, h, inputs, column):
        """Step length tau in (0, h] that ends on the target energy (Brent), and the state
        there. The inputs at t + tau/2 and t + tau come from the quadratic through the full
        step's three input columns."""
        step = self.model.step[mode]
        u0, uh, u1 = column[1:1 + NU], column[1 + NU:1 + 2 * NU], column[1 + 2 * NU:]

        def at(fraction):      # quadratic through the step's three input columns
            return (u0 * (1 - fraction) * (1 - 2 * fraction) + uh * 4 * fraction * (1 - fraction)
                    + u1 * fraction * (2 * fraction - 1))

        def advance(tau):
            fraction = tau / h
            packed = np.concatenate([[tau], u0, at(0.5 * fraction), at(fraction)])
            return np.asarray(step(x, packed, self.p)).ravel()

        def residual(tau):
            return float(self.sim._residual(advance(tau)[0:6]))

        tau = brentq(residual, 0.0, h, xtol=1e-9) if residual(0.0) < 0 else 0.0
        return t + tau, advance(tau)

    # -- records ----------------------------------------------------------------------------
    def _record(self, mode, states, block, first, every, t0, h):
        if states.shape[1] == 0:
            return
        index = np.arange(states.shape[1])
        keep = index[((first + index + 1) % every == 0) | (index == states.shape[1] - 1)]
        u1 = block[1 + 2 * NU:, keep]
        times = t0 + (first + keep + 1) * h
        self.records.append((times, states[:, keep], u1, mode))

    def _record_point(self, mode, x, u, t):
        self.records.append((np.array([t]), x[:, None], u[:, None], mode))

    def _series(self) -> dict[str, np.ndarray]:
        times = np.concatenate([r[0] for r in self.records])
        size = times.size
        outputs = np.zeros((len(_OUTPUTS), size))
        deflection = np.zeros((2, size))
        x = np.zeros((7, size))
        modes = np.concatenate([[r[3]] * r[0].size for r in self.records])
        for mode in ("burn", "ideal"):
            where = np.flatnonzero(modes == mode)
            if not where.size:
                continue
            states = np.hstack([r[1] for r in self.records if r[3] == mode])
            inputs = np.hstack([r[2] for r in self.records if r[3] == mode])
            outputs[:, where] = np.asarray(self.model.mapped("outputs", mode, where.size)(states, inputs, self.p))
            if mode == "burn":
                deflection[:, where] = states[13:15]
            x[:, where] = np.vstack([states[0:6], inputs[2:3]])
        series = {"time": times, "gimbal_pitch": deflection[0], "gimbal_yaw": deflection[1]}
        series.update({name: outputs[k] for k, name in enumerate(_OUTPUTS)})
        r, v = x[0:3], x[3:6]
        radius, speed = np.linalg.norm(r, axis=0), np.linalg.norm(v, axis=0)
        series["inertial_speed"] = speed
        series["flight_path_angle"] = np.degrees(np.arcsin(np.clip(np.sum(r * v, axis=0)
                                                                   / (radius * speed), -1, 1)))
        series["mass"] = x[6]
        for name in ("alpha", "gimbal_pitch_command", "gimbal_yaw_command", "attitude_error",
                     "pitch", "yaw", "gimbal_pitch", "gimbal_yaw"):
            series[name] = np.degrees(series[name])
        series["q_alpha"] = series["dynamic_pressure"] * series["alpha"]
        return series


# =============================================================================================
# helpers
# =============================================================================================

class _EnergyClock:
    """History time of the last phase at which the reference trajectory has a given specific
    orbital energy (the energy rises monotonically during the burn; clamped to the phase)."""

    def __init__(self, phase, residual: ca.Function, target_energy: float, points: int = 2001):
        self.time = np.linspace(phase.start, phase.end, points)
        reference = phase.reference(self.time)
        energy = np.asarray(residual.map(points)(np.vstack(reference))).ravel() + target_energy
        energy = np.maximum.accumulate(energy)
        self.energy = energy + 1e-9 * np.arange(points)          # strictly increasing
        self.rate = np.gradient(self.energy, self.time)

    def __call__(self, energy):
        return np.interp(energy, self.energy, self.time)

    def slope(self, energy) -> float:
        """dE/dt of the reference at the given energy (J/kg/s)."""
        return float(np.interp(energy, self.energy, self.rate))


def _chunk_sizes(steps: int, largest: int = CHUNKS[0]):
    """Chunk lengths covering ``steps`` (greedy, largest first, none above ``largest``)."""
    for size in CHUNKS:
        if size > largest:
            continue
        for _ in range(steps // size):
            yield size
        steps %= size


def _dispersed_vehicle(vehicle, perturbation: Perturbation):
    def element(e):
        engine = replace(e.engine, vacuum_thrust=e.engine.vacuum_thrust * perturbation.thrust.get(e.name, 1.0),
                         vacuum_isp=e.engine.vacuum_isp * perturbation.isp.get(e.name, 1.0))
        return replace(e, engine=engine, dry_mass=e.dry_mass * perturbation.dry_mass.get(e.name, 1.0),
                       propellant_mass=e.propellant_mass * perturbation.propellant_mass.get(e.name, 1.0))
    return replace(vehicle, stages=tuple(map(element, vehicle.stages)),
                   boosters=tuple(map(element, vehicle.boosters)))


#: points of the per-segment mass-property table
_TABLE_POINTS = 9


def _mass_table(vehicle, attached, remaining, burning, span, nose_length):
    """Mass properties at full-throttle-equivalent burn seconds 0..span of a segment:
    (seconds, rows mass, cg, I_roll, I_pitch)."""
    seconds = np.linspace(0.0, span, _TABLE_POINTS)
    rows = []
    for s in seconds:
        left = dict(remaining)
        for e in burning:
            left[e.name] = max(remaining[e.name] - e.mass_flow * s, 0.0)
        props = mass_properties(vehicle, attached, left, nose_length)
        rows.append((props.mass, props.centre_of_mass, props.roll_inertia, props.pitch_inertia))
    return seconds, np.array(rows).T


def _interpolate_table(table, seconds, throttle):
    """(mass, cg, I_roll, I_pitch, dI_roll/dt, dI_pitch/dt) at the given burn seconds."""
    grid, rows = table
    values = [np.interp(seconds, grid, row) for row in rows]
    slopes = [np.interp(seconds, 0.5 * (grid[1:] + grid[:-1]), np.diff(row) / np.diff(grid))
              * throttle for row in rows[2:4]]
    return values + slopes


def fly(problem, history, settings: SixDofSettings | None = None,
        perturbation: Perturbation | None = None, payload_mass: float | None = None) -> SixDofFlight:
    """Fly ``problem`` in 6-DOF tracking ``history`` (an AscentResult, an AttitudeHistory, ...)."""
    return SixDofSimulator(problem, history, settings, payload_mass).fly(perturbation)
