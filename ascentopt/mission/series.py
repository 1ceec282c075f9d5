"""Named time series of a trajectory (SI states/controls in, mission units out), shared by the
optimizer's results and the forward simulators."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..constants import G0
from ..orbit import flight_path_angle

if TYPE_CHECKING:
    from .problem import MissionProblem


def phase_series(problem: MissionProblem, dynamics, propulsion, times, states, controls,
                 outputs: dict | None = None) -> dict[str, np.ndarray]:
    """Series named as in :data:`ascentopt.results.SERIES_UNITS` for one phase; ``outputs``: the
    model's path outputs at the samples when the caller has them (an NLP solution does), else
    they are evaluated here."""
    earth = problem.earth
    named = outputs
    if named is None:
        function = dynamics.outputs_function(propulsion)
        values = function.map(states.shape[1])(states, controls)
        named = {k: np.asarray(v).ravel() for k, v in zip(function.name_out(), values)}
    r, v = states[0:3], states[3:6]
    speed = np.linalg.norm(v, axis=0)
    fpa = flight_path_angle(r, v)
    # Earth-fixed position -> geocentric latitude/longitude
    angle = earth.rotation_rate * times
    x_fixed = np.cos(angle) * r[0] + np.sin(angle) * r[1]
    y_fixed = -np.sin(angle) * r[0] + np.cos(angle) * r[1]
    latitude = np.degrees(np.arctan2(r[2], np.hypot(x_fixed, y_fixed)))
    longitude = np.degrees(np.arctan2(y_fixed, x_fixed))
    # heading of the inertial velocity, azimuth from north
    lat_r, lon_r = np.radians(latitude), np.arctan2(r[1], r[0])
    east = np.vstack([-np.sin(lon_r), np.cos(lon_r), np.zeros_like(lon_r)])
    north = np.vstack([-np.sin(lat_r) * np.cos(lon_r), -np.sin(lat_r) * np.sin(lon_r), np.cos(lat_r)])
    heading = np.degrees(np.arctan2(np.sum(v * east, axis=0), np.sum(v * north, axis=0))) % 360.0
    return {
        "time": np.asarray(times, float),
        "altitude": named["altitude"],
        "inertial_speed": speed,
        "air_speed": named["air_speed"],
        "flight_path_angle": np.degrees(fpa),
        "heading_azimuth": heading,
        "pitch": np.degrees(states[7]),
        "yaw": np.degrees(states[8]),
        "pitch_rate": np.degrees(controls[0]),
        "yaw_rate": np.degrees(controls[1]),
        "throttle": controls[2],
        "alpha": np.degrees(named["alpha"]),
        "mach": named["mach"],
        "dynamic_pressure": named["dynamic_pressure"],
        "q_alpha": named["q_alpha"] * 180.0 / math.pi,
        "axial_acceleration": named["axial_acceleration"] / G0,
        "mass": states[6],
        "thrust": np.broadcast_to(named["thrust"], times.shape).astype(float),
        "latitude": latitude,
        "longitude": longitude,
        "x": r[0], "y": r[1], "z": r[2], "vx": v[0], "vy": v[1], "vz": v[2],
    }
