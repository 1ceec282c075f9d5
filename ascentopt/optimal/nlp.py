"""The ascent NLP: one collocated phase per burn or coast, linked, with boundary and path constraints.

Everything is built in canonical units (:mod:`ascentopt.optimal.scaling`). The NLP graph is CasADi MX
by default: the per-point dynamics (an SX function) is *mapped* over the points of a phase, so CasADi
differentiates it once, not once per point (``symbolic="SX"`` inlines everything instead; see
``benchmarks/solve_times.py`` for the comparison). The dynamics come from :class:`ascentopt.dynamics.point_mass.PointMassDynamics` (the same functions the simulators use).
Each constraint block carries a label in mission terms so a failed solve can say which target or
limit could not be met.

Design sensitivities (opt-in, ``build_nlp(..., sensitivities=True)``): per propulsive element, scale
factors on its dry mass, vacuum Isp and vacuum thrust become NLP variables fixed to 1 by labelled
equality constraints (``"sensitivity parameter: ... of 'stage 1'"``), so each equality's multiplier is
d(objective)/d(scale). Isp is scaled at fixed thrust and propellant load (the mass flow falls, the
element burns longer); thrust at fixed Isp and propellant load (the mass flow rises with the thrust,
the element burns for less time). The burns of an element are time-dilated accordingly: every phase
it burns in (fixed durations, duration bounds, and the vertical rise when it lifts off) lasts
Isp-scale / thrust-scale times its nominal duration; coasts keep theirs. Isp and thrust factors are
offered for elements that burn alone in each of their phases; dry mass for every element. Without
the flag the NLP is built exactly as before.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..dynamics.point_mass import N_CONTROLS, N_STATES, PointMassDynamics, Propulsion
from ..mission.launch import phase_propulsion
from ..mission.objectives import OBJECTIVES, AscentQuantities
from ..mission.targets import TARGET_KINDS
from ..transcription import Mesh, Transcription
from .derivatives import PointCall
from .point import point_function, point_settings
from .scaling import CanonicalUnits

#: default attitude-rate box when the mission sets no limit (rad/s): far above what an ascent
#: optimum uses (Delta III, attitude free: 0.5 deg/s) and what launch vehicles can do. At 45 deg/s
#: a Radau start on Delta III found a spurious optimum that somersaulted through -277 deg in the
#: first phase with the rates on the box (7146 kg, re-integration 28 km off)
DEFAULT_RATE_BOUND = math.radians(10.0)
#: weight of the attitude-rate regularisation in coasts, where the attitude does not affect the
#: flight and its rates would otherwise be undetermined (canonical units; tiny on purpose)
COAST_RATE_WEIGHT = 1e-6
#: width (m) of the smooth step that switches the |alpha| limit off above its altitude
_ALPHA_GATE_WIDTH = 5e3
#: air speed (m/s) below which the |alpha| limit fades out
_ALPHA_GATE_SPEED = 20.0
#: weight of the same regularisation in burns, far below what moves the optimum: on Delta III
#: it changes the final mass by less than 1e-4 kg (see tests/regression/test_delta_iii.py)
BURN_RATE_WEIGHT = 1e-8
#: position / velocity box in canonical units (generous: catches runaway iterates only)
_POSITION_BOX = 20.0
_VELOCITY_BOX = 20.0


class _Variables:
    """Decision variables stacked into one symbolic vector with bounds."""

    def __init__(self, kind=ca.MX):
        self.kind = kind
        self.blocks: list[tuple[str, object, np.ndarray, np.ndarray]] = []

    def add(self, name: str, shape: tuple[int, int], lower, upper):
        sym = self.kind.sym(name, shape[0] * shape[1])
        lb = np.broadcast_to(np.asarray(lower, dtype=float), shape).reshape(-1, order="F").copy()
        ub = np.broadcast_to(np.asarray(upper, dtype=float), shape).reshape(-1, order="F").copy()
        self.blocks.append((name, sym, lb, ub))
        return ca.reshape(sym, shape[0], shape[1])

    @property
    def vector(self):
        return ca.vertcat(*[b[1] for b in self.blocks])

    @property
    def lower(self) -> np.ndarray:
        return np.concatenate([b[2] for b in self.blocks])

    @property
    def upper(self) -> np.ndarray:
        return np.concatenate([b[3] for b in self.blocks])

    def offsets(self) -> dict[str, tuple[int, int]]:
        out, start = {}, 0
        for name, sym, _, _ in self.blocks:
            out[name] = (start, start + sym.numel())
            start += sym.numel()
        return out


class _Constraints:
    """Constraint expressions with bounds and a mission-terms label per block."""

    def __init__(self, kind=ca.MX):
        self.kind = kind
        self.exprs: list = []
        self.lower: list[np.ndarray] = []
        self.upper: list[np.ndarray] = []
        self.labels: list[tuple[str, int]] = []

    def add(self, label: str, expr, lower=0.0, upper=0.0):
        expr = ca.vec(expr if isinstance(expr, (ca.SX, ca.MX)) else self.kind(expr))
        n = expr.numel()
        if n == 0:
            return
        self.exprs.append(expr)
        self.lower.append(np.broadcast_to(np.asarray(lower, dtype=float), (n,)).copy())
        self.upper.append(np.broadcast_to(np.asarray(upper, dtype=float), (n,)).copy())
        self.labels.append((label, n))

    def label_of_rows(self) -> list[str]:
        return [label for label, n in self.labels for _ in range(n)]


@dataclass
class PhaseBlock:
    """NLP symbols of one phase (canonical units)."""

    name: str
    mesh: Mesh
    tau: np.ndarray
    states: object           # N_STATES x n, symbolic
    controls: object         # N_CONTROLS x n, symbolic
    duration: object         # symbol or float (canonical)
    start_time: object       # symbol or float (canonical)
    propulsion: Propulsion
    free_duration: bool
    state_scale: np.ndarray            # SI = NLP value * scale (mass scaled per phase)
    dropped_mass_after: object = 0.0   # jettisoned at the phase end, in lift-off masses


@dataclass
class AscentNLP:
    """A built NLP, ready for ``casadi.nlpsol``."""

    problem: object
    transcription: Transcription
    units: CanonicalUnits
    dynamics: PointMassDynamics
    phases: list[PhaseBlock]
    variables: _Variables
    constraints: _Constraints
    objective: object
    payload: object                      # symbol or float (canonical)
    offsets: dict = field(default_factory=dict)
    #: sensitivity parameters (``sensitivities=True``): constraint label -> SensitivityParameter
    parameters: dict = field(default_factory=dict)
    #: per phase, the mapped point-function call (:class:`ascentopt.optimal.derivatives.PointCall`);
    #: None when a call's inputs are not plain states and controls (sensitivity parameters)
    point_calls: list | None = None

    @property
    def n_variables(self) -> int:
        return int(self.variables.vector.numel())


#: kinds of sensitivity parameter: (key, words used in the constraint label)
SENSITIVITY_KINDS = (("dry_mass", "dry mass"), ("isp", "vacuum Isp"), ("thrust", "vacuum thrust"))


@dataclass(frozen=True)
class SensitivityParameter:
    """One scale factor of a design quantity, fixed to 1 by an equality constraint labelled ``label``."""

    label: str
    kind: str            # "dry_mass" | "isp" | "thrust"
    element: str         # stage or booster-group name
    nominal: float       # the scaled quantity, SI: kg (all units), s, N (all units, vacuum)


def sensitivity_label(kind: str, element: str) -> str:
    words = dict(SENSITIVITY_KINDS)[kind]
    return f"sensitivity parameter: {words} of '{element}'"


def sensitivity_elements(problem) -> dict[str, tuple[str, ...]]:
    """Element name -> the kinds of sensitivity parameter the NLP offers for it."""
    out = {}
    for element in problem.vehicle.elements:
        alone = all(len(ph.burning) == 1 for ph in problem.phases if element.name in ph.burning)
        burns = any(element.name in ph.burning for ph in problem.phases)
        out[element.name] = ("dry_mass", "isp", "thrust") if alone and burns else ("dry_mass",)
    return out


def build_nlp(problem, dynamics: PointMassDynamics, transcription: Transcription,
              meshes: list[Mesh], units: CanonicalUnits, launch_state: tuple,
              symbolic: str = "MX", sensitivities: bool = False) -> AscentNLP:
    """Transcribe ``problem`` on ``meshes`` (one per phase). ``sensitivities``: add the design
    scale factors of the module docstring as NLP variables fixed by labelled equalities."""
    kind = {"MX": ca.MX, "SX": ca.SX}[symbolic]
    V, G = _Variables(kind), _Constraints(kind)
    M, T, L = units.mass, units.time, units.length
    site = problem.launch_site
    limits = problem.path
    fixed_payload = problem.vehicle.payload_mass
    goal = OBJECTIVES[problem.objective]
    payload_free = goal.payload_free
    # a payload heavier than the whole lift-off mass is no design: the bound only keeps iterates sane
    payload_limit = problem.vehicle.liftoff_mass
    if payload_free:
        payload = V.add("payload", (1, 1), 0.0, payload_limit / M)[0]
    else:
        payload = fixed_payload / M
    liftoff_mass = (problem.vehicle.liftoff_mass - fixed_payload) / M + payload
    scale: dict[tuple[str, str], object] = {}
    parameters: dict[str, SensitivityParameter] = {}
    if sensitivities:
        for name, kinds in sensitivity_elements(problem).items():
            element = problem.vehicle.element(name)
            nominal = {"dry_mass": element.total_dry_mass, "isp": element.engine.vacuum_isp,
                       "thrust": element.vacuum_thrust}
            for what in kinds:
                label = sensitivity_label(what, name)
                scale[(what, name)] = V.add(f"sensitivity[{what}:{name}]", (1, 1), 0.5, 2.0)[0]
                parameters[label] = SensitivityParameter(label, what, name, nominal[what])
            liftoff_mass = liftoff_mass + (scale[("dry_mass", name)] - 1) * element.total_dry_mass / M

    full_masses = problem.phase_masses()
    pitch_rate_bound = (limits.max_pitch_rate or DEFAULT_RATE_BOUND) * T
    yaw_rate_bound = (limits.max_yaw_rate or DEFAULT_RATE_BOUND) * T
    planar = site.azimuth is not None

    blocks: list[PhaseBlock] = []
    calls: list | None = []
    start_time = 0.0
    elapsed = 0.0            # real time: start_time unless sensitivity factors dilate a burn
    burned_by_element: dict[str, object] = {}
    objective = 0
    for p, phase in enumerate(problem.phases):
        mesh = meshes[p]
        tau = transcription.points(mesh)
        n = tau.size
        propulsion = phase_propulsion(problem, phase)
        # each phase's mass is scaled by its own start mass: a 600 kg upper stage would otherwise
        # be 0.02 lift-off masses, and T/m sensitivities 2500 times too large
        mass_scale = full_masses[p][0]
        ms = mass_scale / M
        state_scale = units.state_scale.copy()
        state_scale[6] = mass_scale
        # mass box: the phase cannot end lighter than a full-throttle burn of its longest duration
        start_mass_max = full_masses[p][0] / M
        end_mass_min = full_masses[p][1] / M
        if payload_free:      # the file's payload is only the first guess
            start_mass_max += (payload_limit - fixed_payload) / M
            end_mass_min -= fixed_payload / M
        end_mass_min = max(end_mass_min, 1e-6)
        x_lower = np.array([-_POSITION_BOX] * 3 + [-_VELOCITY_BOX] * 3 + [end_mass_min * 0.999 / ms,
                                                                          -2 * math.pi, -1.2])
        x_upper = np.array([_POSITION_BOX] * 3 + [_VELOCITY_BOX] * 3 + [start_mass_max * 1.001 / ms,
                                                                        2 * math.pi, 1.2])
        X = V.add(f"states[{p}]", (N_STATES, n), x_lower[:, None], x_upper[:, None])
        throttle_low = throttle_high = 1.0
        if phase.throttle and propulsion.burning:
            engines = [problem.vehicle.element(e).engine for e in phase.burning]
            throttle_low = max(e.throttle_min for e in engines)
            throttle_high = min(e.throttle_max for e in engines)
        u_lower = np.tile(np.array([[-pitch_rate_bound], [-yaw_rate_bound], [throttle_low]]), (1, n))
        u_upper = np.tile(np.array([[pitch_rate_bound], [yaw_rate_bound], [throttle_high]]), (1, n))
        if planar:
            u_lower[1, :] = u_upper[1, :] = 0.0
        if p == 0 and site.vertical_rise_time > 0:
            rising = tau * phase.duration <= site.vertical_rise_time * (1 + 1e-12)
            u_lower[0:2, rising] = u_upper[0:2, rising] = 0.0
        U = V.add(f"controls[{p}]", (N_CONTROLS, n), u_lower, u_upper)
        if phase.fixed:
            duration = phase.duration / T
        else:
            duration = V.add(f"duration[{p}]", (1, 1), phase.min_duration / T, phase.max_duration / T)[0]

        point = point_function(dynamics, propulsion.burning)
        phase_settings = point_settings(dynamics, propulsion, units, state_scale)
        settings = ca.repmat(ca.DM(phase_settings), 1, n)
        solo = phase.burning[0] if len(phase.burning) == 1 else None
        if (("thrust", solo) in scale):
            # thrust x k_T, mass flow x k_T / k_I: the point function's throttle carries k_T (thrust
            # and flow), the mass rate is divided by k_I, and the phase is dilated by k_I / k_T
            # (nominal time in the NLP: the same propellant burns in k_I / k_T times as long)
            k_thrust, k_isp = scale[("thrust", solo)], scale[("isp", solo)]
            values = point.map(n)(X, ca.vertcat(U[0:2, :], U[2, :] * k_thrust), settings)
            F = values[0]
            F = ca.vertcat(F[0:6, :], F[6, :] / k_isp, F[7:, :]) * (k_isp / k_thrust)
            real_duration = duration * k_isp / k_thrust
            calls = None
        else:
            values = point.map(n)(X, U, settings)
            F = values[0]
            real_duration = duration
            if calls is not None:
                calls.append((p, phase_settings, values, n))
        outputs = dict(zip(point.name_out()[1:], values[1:]))
        G.add(f"equations of motion in phase '{phase.name}'", ca.vertcat(*transcription.defects(X, U, F, mesh, duration)))
        for i, j in transcription.free_point_ties(mesh):
            G.add(f"control continuity in phase '{phase.name}'", U[:, i] - U[:, j])

        _add_path_constraints(G, problem, propulsion, units, phase, outputs, p)

        # attitude-rate regularisation: the collocation leaves rate wiggles between points that the
        # objective cannot see (a null space); a tiny integral of rate^2 picks the smoothest history
        weight = COAST_RATE_WEIGHT if phase.is_coast else BURN_RATE_WEIGHT
        w = transcription.quadrature_weights(mesh)
        rates2 = ca.sum1(U[0:2, :] ** 2)
        objective = objective + weight * duration * ca.dot(ca.DM(w), rates2.T)

        # propellant bookkeeping for jettison of partly burned elements
        if propulsion.burning:
            used = (X[6, 0] - X[6, -1]) * ms
            for name in phase.burning:
                share = problem.vehicle.element(name).mass_flow / propulsion.mass_flow
                burned_by_element[name] = burned_by_element.get(name, 0) + share * used
        dropped = 0
        for name in phase.jettison:
            if ("dry_mass", name) in scale:
                dropped = dropped + scale[("dry_mass", name)] * problem.vehicle.dropped_mass(name) / M
            else:
                dropped = dropped + problem.vehicle.dropped_mass(name) / M
            if any(e.name == name for e in problem.vehicle.elements):
                element = problem.vehicle.element(name)
                dropped = dropped + element.total_propellant_mass / M - burned_by_element.get(name, 0)

        blocks.append(PhaseBlock(phase.name, mesh, tau, X, U, duration, start_time, propulsion,
                                 not phase.fixed, state_scale, dropped))
        start_time = start_time + duration
        elapsed = elapsed + real_duration

    # -- initial state: at rest on the pad ------------------------------------------------------
    r0, v0 = launch_state
    first = blocks[0].states
    G.add("lift-off position", first[0:3, 0] - ca.DM(np.asarray(r0) / L))
    G.add("lift-off velocity", first[3:6, 0] - ca.DM(np.asarray(v0) / units.speed))
    G.add("lift-off mass", first[6, 0] * blocks[0].state_scale[6] / M - liftoff_mass)
    if site.liftoff_attitude == "vertical":
        G.add("lift-off attitude (vertical)", first[7:9, 0] - ca.DM([math.pi / 2, 0.0]))
    if planar:
        G.add("launch plane (fixed azimuth)", first[8, 0])

    # -- linkage: time, position, velocity, attitude continuous; mass drops by the jettison -------
    for a, b in zip(blocks[:-1], blocks[1:]):
        # in b's scaling: x_b(0) = x_a(end) * scale_a / scale_b, the mass less the jettison
        ratio = ca.DM(a.state_scale / b.state_scale)
        jump = ca.vertcat(ca.DM.zeros(6, 1), -a.dropped_mass_after * M / b.state_scale[6], ca.DM.zeros(2, 1))
        G.add(f"linkage '{a.name}' -> '{b.name}'", b.states[:, 0] - a.states[:, -1] * ratio - jump)

    # -- insertion -----------------------------------------------------------------------------
    last = blocks[-1].states
    target = problem.target
    for label, expr in TARGET_KINDS[target.kind].residuals(target, last[0:3, -1], last[3:6, -1], L):
        G.add(label, expr)
    # flight-performance reserve (mission key propellant_reserve_kg): the plan burns at most the
    # load less the reserve; none by default, and then no row is added
    for element in problem.vehicle.elements:
        if element.propellant_reserve > 0:
            usable = element.total_propellant_mass - element.total_propellant_reserve
            G.add(f"propellant reserve of '{element.name}'",
                  burned_by_element.get(element.name, 0) * M / usable, -np.inf, 1.0)

    # -- objective -----------------------------------------------------------------------------
    quantities = AscentQuantities(
        final_mass=last[6, -1] * blocks[-1].state_scale[6] / M, payload=payload,
        propellant=sum((blk.states[6, 0] - blk.states[6, -1]) * blk.state_scale[6] / M
                       for blk in blocks if blk.propulsion.burning),
        flight_time=elapsed if scale else start_time)
    objective = goal.nlp_term(quantities, objective)

    # -- sensitivity parameters, last: the other constraints keep their rows ------------------------
    for label, parameter in parameters.items():
        G.add(label, scale[(parameter.kind, parameter.element)] - 1.0)
    objective = objective if isinstance(objective, (ca.SX, ca.MX)) else kind(objective)
    nlp = AscentNLP(problem, transcription, units, dynamics, blocks, V, G, objective, payload)
    nlp.offsets = V.offsets()
    nlp.parameters = parameters
    if calls is not None:
        nlp.point_calls = [
            PointCall(dynamics, blocks[p].propulsion.burning, phase_settings, values,
                      nlp.offsets[f"states[{p}]"][0], nlp.offsets[f"controls[{p}]"][0], n)
            for p, phase_settings, values, n in calls]
    return nlp


def _add_path_constraints(G: _Constraints, problem, propulsion, units, phase, named, p):
    limits = problem.path
    has_air = problem.atmosphere_kind != "none"
    where = f" in phase '{phase.name}'"
    start = 1 if p == 0 else 0          # lift-off point sits on the pad by construction
    altitude = named["altitude"][start:]
    G.add("altitude above ground" + where, altitude / units.length,
          limits.min_altitude / units.length, np.inf)
    if has_air and limits.max_dynamic_pressure:
        G.add("max dynamic pressure" + where, named["dynamic_pressure"] / limits.max_dynamic_pressure,
              -np.inf, 1.0)
    # alpha is |angle| between body axis and airflow: a cone-shaped function with a kink at zero,
    # exactly where a gravity turn flies. Its square is smooth, so the limits are imposed squared.
    if has_air and limits.max_q_alpha:
        G.add("max q-alpha" + where, (named["q_alpha"] / limits.max_q_alpha) ** 2, -np.inf, 1.0)
    if limits.max_axial_acceleration and propulsion.burning:
        G.add("max axial acceleration" + where,
              named["axial_acceleration"] / limits.max_axial_acceleration, -np.inf, 1.0)
    if has_air and limits.max_alpha:
        # switched off smoothly above the limit altitude, and at walking speed, where the flow
        # direction (and so alpha) is meaningless
        # (the step is centred 3 widths above the limit altitude: the full limit holds up to it,
        # 0.25 % weaker at it, and fades out over the next 30 km)
        gate = 0.5 * (1 - ca.tanh((named["altitude"] - limits.alpha_limit_altitude) / _ALPHA_GATE_WIDTH - 3.0))
        speed2 = named["air_speed"] ** 2
        gate = gate * speed2 / (speed2 + _ALPHA_GATE_SPEED ** 2)
        G.add("max angle of attack in the atmosphere" + where,
              ((named["alpha"] * gate)[start:] / limits.max_alpha) ** 2, -np.inf, 1.0)
