"""A free launch azimuth without yaw steering: the planar ascent that reaches the target inclination.

With ``[launch_site] yaw_steering = false`` and no ``azimuth_deg``, the vehicle stays in its launch
plane (yaw held at zero), as a constant-azimuth pitch program does, and the launch azimuth is the
one whose optimal planar ascent ends on the target inclination. It is found by a secant iteration
on the azimuth: every step solves the planar NLP with the inclination left free (a problem the
default guess solves reliably), the next step warm-started from the previous optimum turned about
the pad's vertical -- with central gravity a turned trajectory is again a trajectory, but for the
Earth's rotation, so Ipopt starts next to the new optimum -- on the previous final meshes.

Why a planar ascent when one NLP with the yaw free carries at least as much: the planar optimum is
what a constant-azimuth program (the engineering methods, a flight computer without yaw steering)
flies.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from ..mission.launch import launch_geometry, launched_at
from ..orbit import launch_azimuth, launch_azimuth_rotating
from ..trajectory import PhaseTrajectory, TrajectoryGuess, trajectory_guess
from .ipopt import is_converged

if TYPE_CHECKING:
    from ..mission.problem import MissionProblem

#: inclination error (rad) at which the azimuth iteration stops (5.7e-8 deg)
INCLINATION_TOLERANCE = 1e-9
#: azimuth steps (planar solves after the first) before the iteration gives up
MAX_AZIMUTH_STEPS = 8
#: largest azimuth change of one step (rad)
MAX_AZIMUTH_STEP = math.radians(5.0)
#: times a step that does not solve is halved and tried again
STEP_HALVINGS = 2


def steers_without_yaw(problem: MissionProblem) -> bool:
    """A free azimuth and ``yaw_steering = false``: solved by :func:`solve_planar_for_inclination`."""
    site = problem.launch_site
    return site.azimuth is None and not site.yaw_steering


def planar_problem(problem: MissionProblem, azimuth: float):
    """``problem`` launched at ``azimuth`` (rad), yaw held at zero, inclination left free."""
    return replace(launched_at(problem, azimuth), target=replace(problem.target, inclination=None))


def turned_guess(result, old_frame, new_frame) -> TrajectoryGuess:
    """The optimum ``result`` (launch frame ``old_frame``) turned about the pad's vertical into
    the launch frame ``new_frame``: positions and velocities rotate, the pitch and yaw measured
    in the launch frame stay."""
    rotation = np.asarray(new_frame, float) @ np.asarray(old_frame, float).T
    phases = []
    for phase in trajectory_guess(result.phase_solutions, result.payload_mass).phases:
        states = phase.states.copy()
        states[0:3] = rotation @ states[0:3]
        states[3:6] = rotation @ states[3:6]
        phases.append(PhaseTrajectory(phase.time.copy(), states, phase.controls.copy()))
    # same meshes, same blocks: the previous azimuth's multipliers carry over as they are
    return TrajectoryGuess(phases, result.payload_mass, converged=True, duals=result.duals)


def _inclination_slope(inclination: float, azimuth: float, latitude: float) -> float:
    """d(inclination)/d(azimuth) of a launch from ``latitude``: from cos i = cos(latitude) sin(azimuth)
    (seed 001 eq. 15), -cos(latitude) cos(azimuth) / sin(i)."""
    return -math.cos(latitude) * math.cos(azimuth) / max(math.sin(inclination), 1e-6)


def solve_planar_for_inclination(problem: MissionProblem, solve, guess=None, **options):
    """The optimal planar ascent of ``problem`` at the launch azimuth that reaches its target
    inclination (see the module docstring). ``solve`` is :func:`ascentopt.optimal.solve.solve`,
    ``options`` its keyword options. Returns its :class:`AscentResult` with ``launch_azimuth`` set,
    the iterations and seconds of every step, and a message that names the azimuth."""
    earth, target, site = problem.earth, problem.target, problem.launch_site
    wanted = target.inclination
    speed = math.sqrt(earth.mu * (2 / target.perigee_radius - 1 / target.semi_major_axis))
    azimuth = launch_azimuth_rotating(wanted, site.latitude, speed, earth.rotation_rate, earth.radius)
    result = solve(planar_problem(problem, azimuth), guess=guess, **options)
    steps = [result]
    if not result.success:
        return _finish(problem, steps, azimuth, None,
                       f"no planar ascent at the launch azimuth {math.degrees(azimuth):.3f} deg of the "
                       f"target inclination: {result.message}")
    slope = _inclination_slope(wanted, launch_azimuth(wanted, site.latitude), site.latitude)
    fixed_mesh = dict(options, refine=False)
    fixed_mesh.pop("meshes", None)
    for _ in range(MAX_AZIMUTH_STEPS):
        error = result.insertion.inclination - wanted
        if abs(error) <= INCLINATION_TOLERANCE:
            return _finish(problem, steps, azimuth, result, None)
        step = float(np.clip(-error / slope, -MAX_AZIMUTH_STEP, MAX_AZIMUTH_STEP))
        for _ in range(STEP_HALVINGS + 1):
            # near the lowest reachable inclination the inclination hardly moves with the azimuth
            # and a secant step can land where the ascent does not solve: halve it
            tried = azimuth + step
            following = _step(problem, result, azimuth, tried, solve, launch_geometry, fixed_mesh)
            steps.append(following)
            if following.success:
                break
            step *= 0.5
        if not following.success:
            return _finish(problem, steps, tried, None,
                           f"the planar ascent at azimuth {math.degrees(tried):.4f} deg did not "
                           f"solve while seeking the target inclination: {following.message}")
        change = following.insertion.inclination - result.insertion.inclination
        if abs(change) > 1e-14:
            slope = change / step
        azimuth, result = azimuth + step, following
    error = result.insertion.inclination - wanted
    if abs(error) <= INCLINATION_TOLERANCE:
        return _finish(problem, steps, azimuth, result, None)
    return _finish(problem, steps, azimuth, None,
                   f"after {MAX_AZIMUTH_STEPS} azimuth steps the planar ascent reaches inclination "
                   f"{math.degrees(result.insertion.inclination):.6f} deg, target {math.degrees(wanted):.6f} deg")


def _step(problem: MissionProblem, result, old_azimuth, new_azimuth, solve, launch_geometry, options):
    old_frame, _ = launch_geometry(planar_problem(problem, old_azimuth))
    new_frame, _ = launch_geometry(planar_problem(problem, new_azimuth))
    guess = turned_guess(result, old_frame, new_frame)
    following = solve(planar_problem(problem, new_azimuth), guess=guess, meshes=result.meshes, **options)
    if is_converged(following.status) and not following.success:
        # converged but no longer accurate on the old meshes: refine from there
        following = solve(planar_problem(problem, new_azimuth), guess=turned_guess(following, new_frame, new_frame),
                          meshes=following.meshes, **dict(options, refine=True))
    return following


def _finish(problem: MissionProblem, steps, azimuth, solved, failure):
    """One result for the whole iteration: the last solve, with every step's cost and history."""
    last = solved if solved is not None else steps[-1]
    history = []
    for k, step in enumerate(steps):
        history += [dict(entry, azimuth_step=k) for entry in step.mesh_history]
    if solved is not None:
        message = (f"planar ascent (no yaw steering) at launch azimuth {math.degrees(azimuth):.4f} deg, "
                   f"found in {len(steps)} planar solves: {solved.message}")
        success = solved.success
    else:
        message, success = failure, False
    return replace(last, success=success, message=message, problem_name=problem.name,
                   iterations=sum(s.iterations for s in steps),
                   solve_seconds=sum(s.solve_seconds for s in steps),
                   build_seconds=sum(s.build_seconds for s in steps),
                   mesh_history=history, launch_azimuth=azimuth)
