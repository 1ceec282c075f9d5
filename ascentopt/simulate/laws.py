"""Simple steering laws for the forward simulator."""

from __future__ import annotations

import numpy as np


class AttitudeProfile:
    """Open loop: fly a recorded attitude history (pitch, yaw per phase against time), e.g. an
    optimum's, so that a forward simulation replays it. Phase durations follow the profile:
    a free phase ends at the recorded end time."""

    def __init__(self, trajectories):
        self.trajectories = trajectories

    @classmethod
    def from_result(cls, result, samples_per_step: int = 8) -> AttitudeProfile:
        """The attitude of an optimum (an :class:`ascentopt.results.AscentResult`), sampled
        ``samples_per_step`` times between its points by its transcription's own polynomials.
        Linear interpolation between the points alone left thesis_300km's replay 45 m and
        0.13 m/s off at insertion on a mesh with 2 s between the points of stage 2; with these
        samples 1.0 m and 0.003 m/s (Delta III: 1.4 m, 0.001 m/s)."""
        from ..trajectory import trajectory_guess
        guess = trajectory_guess(result.phase_solutions, result.payload_mass, result.make_transcription())
        return cls([_resampled(t, samples_per_step) for t in guess.phases])

    def attitude(self, phase_index, time, state):
        trajectory = self.trajectories[phase_index]
        t = min(max(time, trajectory.time[0]), trajectory.time[-1])
        return (float(np.interp(t, trajectory.time, trajectory.states[7])),
                float(np.interp(t, trajectory.time, trajectory.states[8])))

    def events(self, phase_index):
        end = float(self.trajectories[phase_index].time[-1])
        return [lambda t, x, end=end: t - end]


def _resampled(trajectory, samples_per_step: int):
    """``trajectory`` sampled between its points by its own interpolant (unchanged without one)."""
    if trajectory.interpolant is None or trajectory.time.size < 2:
        return trajectory
    from ..trajectory import PhaseTrajectory
    times = np.unique(trajectory.time)
    fractions = np.arange(samples_per_step) / samples_per_step
    dense = np.concatenate([(times[:-1, None] + np.diff(times)[:, None] * fractions).ravel(), times[-1:]])
    states, controls = trajectory.sample(dense)
    return PhaseTrajectory(dense, states, controls)
