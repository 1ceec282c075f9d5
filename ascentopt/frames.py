"""Reference frames of the thesis (section 2.1, Table 2.1) and the rotations between them.

Frames (all right-handed):

- **ECI** ``(x, y, z)``: origin at the Earth's centre, x toward the prime meridian at t = 0 in the
  equatorial plane, z toward the north pole.
- **Earth-fixed** ``(lambda, tau, R)``: turns about z at the rotation rate w; eq. (2.1)
  ``x = R cos(lambda + w t) cos(tau)``, ``y = R sin(lambda + w t) cos(tau)``, ``z = R sin(tau)``.
  At t = 0 it coincides with ECI (the matrix ECI -> Earth-fixed is ``rotation_z(w t)``).
- **Launch** ``(X_L, Y_L, Z_L)``: origin at the launch point, X_L up, Z_L horizontal toward the launch
  azimuth (downrange; azimuth measured from north toward east), ``Y_L = Z_L x X_L``.
- **Local ENU** ``(E, N, U)`` at the vehicle, on the sphere centred at the Earth's centre.
- **Body** ``(X_b, Y_b, Z_b)``: X_b along the vehicle axis (forward), Z_b "down", Y_b right.
- **Velocity** ``(X_V, Y_Gamma, Z_Psi)``: X_V along the velocity, Y_Gamma in the plane of X_V and U
  toward +U, ``Z_Psi = X_V x Y_Gamma`` (lies in the E-N plane, to the right of the velocity).

Every matrix here is a *frame transformation* (passive) matrix: its rows are the new frame's unit
axes expressed in the old frame, so ``v_new = M @ v_old`` and ``v_old = M.T @ v_new``. Flight-path
angle gamma from the local horizontal (positive up); heading psi from **east toward north** (thesis
Fig. 2.3, eq. 2.2); mission files use azimuth from north toward east: ``azimuth = pi/2 - psi``.
CasADi operations throughout: numbers give numbers (scalars as float, vectors and matrices as DM),
SX / MX give expressions. The quaternion functions of :mod:`ascentopt.quaternions` are re-exported.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from .symbolic import Numeric, as_matrix3, as_scalar
from .symbolic import as_column as as_column_vector

__all__ = [
    "as_column_vector",
    "rotation_x", "rotation_y", "rotation_z",
    "enu_matrix", "enu_basis_from_position", "launch_frame_matrix",
    "body_from_launch_matrix", "euler_from_matrix",
    "body_rates_from_euler_rates", "euler_rates_from_body_rates",
    "body_axis_from_pitch_yaw", "pitch_yaw_from_body_axis", "pitch_yaw_from_body_axes",
    "velocity_frame_angles", "velocity_frame_matrix",
    "heading_azimuth_from_north", "heading_from_azimuth",
    "angle_of_attack_and_sideslip",
    # re-exported from ascentopt.quaternions
    "quaternion_from_euler", "euler_from_quaternion", "quaternion_rate", "quaternion_multiply",
    "quaternion_conjugate", "quaternion_normalize", "matrix_from_quaternion", "quaternion_from_matrix",
]

_SYMBOLIC = (ca.SX, ca.MX)


def _rows(*rows: tuple[Numeric, ...]) -> Numeric:
    """A matrix from rows of scalars (floats or symbols)."""
    return ca.vertcat(*[ca.horzcat(*row) for row in rows])


# -- elementary rotations (thesis eq. 2.14) ----------------------------------------------

def rotation_x(angle: Numeric) -> Numeric:
    """Frame rotation about x by ``angle``: thesis T1 of eq. (2.14), ``[[1,0,0],[0,c,s],[0,-s,c]]``."""
    c, s = ca.cos(angle), ca.sin(angle)
    return _rows((1, 0, 0), (0, c, s), (0, -s, c))


def rotation_y(angle: Numeric) -> Numeric:
    """Frame rotation about y by ``angle``: the thesis's T3 (pitch), ``[[c,0,-s],[0,1,0],[s,0,c]]``."""
    c, s = ca.cos(angle), ca.sin(angle)
    return _rows((c, 0, -s), (0, 1, 0), (s, 0, c))


def rotation_z(angle: Numeric) -> Numeric:
    """Frame rotation about z by ``angle``: the thesis's T2 (yaw), ``[[c,s,0],[-s,c,0],[0,0,1]]``.

    ``rotation_z(w t)`` maps ECI components to Earth-fixed components (eq. 2.1).
    """
    c, s = ca.cos(angle), ca.sin(angle)
    return _rows((c, s, 0), (-s, c, 0), (0, 0, 1))


# -- local frames --------------------------------------------------------------------------

def enu_matrix(latitude: Numeric, longitude: Numeric) -> Numeric:
    """Rows E, N, U of the local frame at (latitude, longitude), in the frame of the position.

    Pass the Earth-fixed longitude for Earth-fixed vectors, or ``longitude + w t`` for ECI vectors.
    With the geocentric latitude this is the thesis's tangent frame on the sphere; with the geodetic
    latitude U is the ellipsoid normal.
    """
    cl, sl = ca.cos(longitude), ca.sin(longitude)
    ct, st = ca.cos(latitude), ca.sin(latitude)
    return _rows((-sl, cl, 0), (-st * cl, -st * sl, ct), (ct * cl, ct * sl, st))


def enu_basis_from_position(position: Numeric) -> Numeric:
    """Rows E, N, U (geocentric, on the sphere through ``position``) in the frame of ``position``.

    Equal to ``enu_matrix(geocentric_latitude, longitude)``; undefined exactly at the poles.
    """
    r = as_column_vector(position)
    x, y, z = r[0], r[1], r[2]
    rho = ca.sqrt(x**2 + y**2)       # distance from the polar axis
    radius = ca.norm_2(r)
    return _rows(
        (-y / rho, x / rho, 0),
        (-z * x / (radius * rho), -z * y / (radius * rho), rho / radius),
        (x / radius, y / radius, z / radius),
    )


def launch_frame_matrix(latitude: Numeric, longitude: Numeric, azimuth: Numeric) -> Numeric:
    """Rows X_L (up), Y_L, Z_L (downrange) of the launch frame in Earth-fixed axes (= ECI at t = 0).

    ``azimuth`` is measured from north toward east; ``Z_L = cos(A) N + sin(A) E``,
    ``Y_L = Z_L x X_L = cos(A) E - sin(A) N`` (A = 0: Y_L east; A = 90 deg: Y_L south).
    """
    ca_, sa = ca.cos(azimuth), ca.sin(azimuth)
    launch_in_enu = _rows((0, 0, 1), (ca_, -sa, 0), (sa, ca_, 0))
    return ca.mtimes(launch_in_enu, enu_matrix(latitude, longitude))


# -- Euler angles: thesis sequence (2.14) --------------------------------------------------

def body_from_launch_matrix(roll: Numeric, yaw: Numeric, pitch: Numeric) -> Numeric:
    """Thesis eq. (2.14): ``C_bL = T3(pitch) T2(yaw) T1(roll)``; ``v_body = C_bL @ v_launch``.

    Roll phi about X_L, then yaw psi_E about the new Z, then pitch theta about the new Y. At zero
    angles the body axes coincide with the launch axes (X_b up). Note the signs of the thesis's
    matrices: positive pitch tilts the nose from X_L toward -Z_L (uprange), so a pitch-over toward
    downrange is theta < 0; positive yaw tilts it toward +Y_L.
    """
    return ca.mtimes(rotation_y(pitch), ca.mtimes(rotation_z(yaw), rotation_x(roll)))


def euler_from_matrix(matrix: Numeric) -> tuple[Numeric, Numeric, Numeric]:
    """Inverse of :func:`body_from_launch_matrix`: ``(roll, yaw, pitch)``, yaw in [-pi/2, pi/2].

    From ``C[1,0] = -sin(yaw)``, ``C[1,2]/C[1,1] = tan(roll)``, ``C[2,0]/C[0,0] = tan(pitch)``.
    Singular (gimbal lock) at yaw = +-90 deg.
    """
    c = as_matrix3(matrix)
    yaw = ca.asin(ca.fmin(ca.fmax(-c[1, 0], -1), 1))
    roll = ca.atan2(c[1, 2], c[1, 1])
    pitch = ca.atan2(c[2, 0], c[0, 0])
    return as_scalar(roll), as_scalar(yaw), as_scalar(pitch)


def body_rates_from_euler_rates(roll: Numeric, yaw: Numeric, pitch: Numeric, roll_rate: Numeric, yaw_rate: Numeric,
                                pitch_rate: Numeric) -> Numeric:
    """Thesis eq. (2.17): body rates ``(p, q, r)`` (3x1) from the Euler-angle rates.

    ``p = cos(psi) cos(theta) phi' - sin(theta) psi'``, ``q = -sin(psi) phi' + theta'``,
    ``r = cos(psi) sin(theta) phi' + cos(theta) psi'``. Independent of roll (the first rotation is
    about the launch-fixed X_L); the argument is kept for a uniform signature.
    """
    del roll
    cy, sy = ca.cos(yaw), ca.sin(yaw)
    cp, sp = ca.cos(pitch), ca.sin(pitch)
    return ca.vertcat(
        cy * cp * roll_rate - sp * yaw_rate,
        -sy * roll_rate + pitch_rate,
        cy * sp * roll_rate + cp * yaw_rate,
    )


def euler_rates_from_body_rates(roll: Numeric, yaw: Numeric, pitch: Numeric, p: Numeric, q: Numeric,
                                r: Numeric) -> Numeric:
    """Thesis eq. (2.18): ``(roll_rate, yaw_rate, pitch_rate)`` (3x1, this order) from body rates.

    ``phi' = sec(psi) (cos(theta) p + sin(theta) r)``, ``theta' = q + tan(psi) (cos(theta) p +
    sin(theta) r)``, ``psi' = -sin(theta) p + cos(theta) r``. Singular at yaw = +-90 deg (use
    quaternions there). Note the thesis prints the vector in the order (phi', theta', psi').
    """
    del roll
    cp, sp = ca.cos(pitch), ca.sin(pitch)
    in_plane = cp * p + sp * r
    return ca.vertcat(
        in_plane / ca.cos(yaw),
        -sp * p + cp * r,
        q + ca.tan(yaw) * in_plane,
    )


# -- two-angle attitude of the Newton paper (seed 001) -------------------------------------

def body_axis_from_pitch_yaw(pitch: Numeric, yaw: Numeric) -> Numeric:
    """Unit body x-axis in launch-frame components ``[X_L, Y_L, Z_L]`` from the Newton paper's two angles.

    Exact definitions (launch frame frozen at t = 0, i.e. the launch-point inertial frame; its
    X_L-Z_L plane, vertical and containing the launch azimuth, is the *launch plane*):

    - ``pitch`` (the paper's phi): angle, in the launch plane, from the downrange axis Z_L to the
      projection of the body axis on that plane, positive toward X_L (up); 90 deg = vertical.
      With yaw = 0 it is the angle between the body axis and the horizontal plane.
    - ``yaw`` (the paper's psi): angle between the body axis and the launch plane, positive toward
      +Y_L (for a launch frame of azimuth A, +Y_L is the horizontal direction of azimuth A + 90 deg).

    Result: ``(cos(yaw) sin(pitch), sin(yaw), cos(yaw) cos(pitch))`` -- the standard launch-inertial
    convention, regular at the vertical lift-off (singular only at yaw = +-90 deg). The paper's
    constant psi(t) = psi_0 is the frame's azimuth here, so yaw is a small out-of-plane correction
    (why: docs/design-notes.md#pitch-and-yaw).
    """
    cy = ca.cos(yaw)
    return ca.vertcat(cy * ca.sin(pitch), ca.sin(yaw), cy * ca.cos(pitch))


def pitch_yaw_from_body_axis(body_x_axis: Numeric) -> tuple[Numeric, Numeric]:
    """Inverse of :func:`body_axis_from_pitch_yaw` for an axis of any length: ``(pitch, yaw)``.

    ``pitch = atan2(x_up, x_downrange)`` in (-pi, pi], ``yaw = atan2(x_Y, sqrt(x_up^2 + x_downrange^2))``.
    """
    pitch, yaw = _pitch_yaw(as_column_vector(body_x_axis))
    return as_scalar(pitch), as_scalar(yaw)


def pitch_yaw_from_body_axes(axes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`pitch_yaw_from_body_axis` of every column of a 3 x n array of numbers, at once."""
    pitch, yaw = _pitch_yaw(ca.DM(np.asarray(axes, dtype=float)))
    return np.asarray(pitch, dtype=float).ravel(), np.asarray(yaw, dtype=float).ravel()


def _pitch_yaw(x: Numeric) -> tuple[Numeric, Numeric]:
    """(pitch, yaw) rows of the axes in the columns of ``x``."""
    return ca.atan2(x[0, :], x[2, :]), ca.atan2(x[1, :], ca.sqrt(x[0, :] ** 2 + x[2, :] ** 2))


# -- velocity frame -------------------------------------------------------------------------

def velocity_frame_angles(velocity_enu: Numeric, smoothing_speed: float = 0.0) -> tuple[Numeric, Numeric, Numeric]:
    """``(speed, flight_path_angle, heading)`` from ENU velocity components.

    gamma = atan2(v_U, |v_EN|) from the horizontal, positive up; heading psi = atan2(v_N, v_E)
    from east toward north (thesis Fig. 2.3, eq. 2.2). ``smoothing_speed`` eps (m/s) adds eps^2
    under the square roots so speed and gamma stay differentiable at zero (horizontal) speed; the
    heading is undefined without horizontal speed (its derivative is NaN there).
    """
    v = as_column_vector(velocity_enu)
    eps2 = smoothing_speed**2
    speed = ca.sqrt(ca.dot(v, v) + eps2)
    horizontal = ca.sqrt(v[0] ** 2 + v[1] ** 2 + eps2)
    return as_scalar(speed), as_scalar(ca.atan2(v[2], horizontal)), as_scalar(ca.atan2(v[1], v[0]))


def velocity_frame_matrix(flight_path_angle: Numeric, heading: Numeric) -> Numeric:
    """Rows X_V, Y_Gamma, Z_Psi of the velocity frame in ENU components.

    ``X_V = (cg cp, cg sp, sg)``, ``Y_Gamma = (-sg cp, -sg sp, cg)``, ``Z_Psi = (sp, -cp, 0)`` with
    g = gamma, p = psi (from east). The rows of eq. (2.3) are X_V, Y_Gamma / V, -Z_Psi / (V cos g).
    """
    cg, sg = ca.cos(flight_path_angle), ca.sin(flight_path_angle)
    ch, sh = ca.cos(heading), ca.sin(heading)
    return _rows((cg * ch, cg * sh, sg), (-sg * ch, -sg * sh, cg), (sh, -ch, 0))


def heading_azimuth_from_north(heading: Numeric) -> Numeric:
    """Azimuth from north (toward east) of a heading measured from east (toward north): pi/2 - psi.

    Not wrapped (stays smooth for symbols); wrap numerically with ``% (2 * pi)`` if needed.
    """
    return np.pi / 2 - heading


def heading_from_azimuth(azimuth: Numeric) -> Numeric:
    """Heading from east (toward north) of an azimuth from north (toward east): pi/2 - azimuth."""
    return np.pi / 2 - azimuth


# -- aerodynamic angles ---------------------------------------------------------------------

def angle_of_attack_and_sideslip(body_x_axis: Numeric, body_z_axis: Numeric, velocity_relative: Numeric,
                                 smoothing_speed: float = 1e-3) -> tuple[Numeric, Numeric, Numeric]:
    """``(total_angle_of_attack, angle_of_attack, sideslip)`` of the air-relative velocity.

    Legend: ``u, v, w`` = components of ``velocity_relative`` along X_b, Y_b = Z_b x X_b, Z_b (all
    three vectors in one frame); eps = ``smoothing_speed`` (m/s).

    - total alpha_c = angle between X_b and v_rel = atan2(sqrt(v^2 + w^2 + eps^2), u);
    - alpha = atan2(w, u), evaluated as 2 atan2(w, sqrt(u^2 + w^2 + eps^2) + u) whose second argument
      is always > 0 (half-angle identity), so it has finite derivatives everywhere;
    - beta = atan2(v, sqrt(u^2 + w^2 + eps^2)) (= asin(v / V) for eps = 0), positive for wind from the right.

    The eps^2 terms make all three differentiable at v_rel -> 0 (where the angles are physically
    undefined; the returned values there are alpha_c = pi/2, alpha = beta = 0) at a bias of about
    eps / V rad. Near tail-first flow (u < 0, |w| < eps^2 / |u|) alpha passes through 0 instead of
    jumping between +-pi. Weight aerodynamic-angle constraints by dynamic pressure near lift-off.
    """
    x_b = as_column_vector(body_x_axis)
    z_b = as_column_vector(body_z_axis)
    v_rel = as_column_vector(velocity_relative)
    y_b = ca.cross(z_b, x_b)
    u, v, w = ca.dot(v_rel, x_b), ca.dot(v_rel, y_b), ca.dot(v_rel, z_b)
    eps2 = smoothing_speed**2
    total = ca.atan2(ca.sqrt(v**2 + w**2 + eps2), u)
    in_symmetry_plane = ca.sqrt(u**2 + w**2 + eps2)
    alpha = 2 * ca.atan2(w, in_symmetry_plane + u)
    beta = ca.atan2(v, in_symmetry_plane)
    return as_scalar(total), as_scalar(alpha), as_scalar(beta)


# Quaternion functions live in their own module (kept apart for length); re-exported here.
from .quaternions import (  # noqa: E402
    euler_from_quaternion,
    matrix_from_quaternion,
    quaternion_conjugate,
    quaternion_from_euler,
    quaternion_from_matrix,
    quaternion_multiply,
    quaternion_normalize,
    quaternion_rate,
)

# -- local north-east-down frame and aerospace (z-y-x) Euler angles --------------------------
# Appended for the rigid-body 6-DOF core and the NASA NESC check-cases (NASA/TM-2015-218675),
# whose attitudes are yaw, pitch, roll of the body relative to the local NED frame.

def ned_matrix(latitude: Numeric, longitude: Numeric) -> Numeric:
    """Rows N, E, D of the local north-east-down frame at (latitude, longitude).

    The rows of :func:`enu_matrix` reordered (N, E, -U): same latitude and longitude conventions
    (geodetic latitude gives D along the ellipsoid normal, downward).
    """
    enu = enu_matrix(latitude, longitude)
    return ca.vertcat(enu[1, :], enu[0, :], -enu[2, :])


def body_from_ned_matrix(yaw: Numeric, pitch: Numeric, roll: Numeric) -> Numeric:
    """Aerospace z-y-x sequence: ``C_b_ned = rotation_x(roll) rotation_y(pitch) rotation_z(yaw)``.

    Yaw psi about D (heading, from north toward east), then pitch theta about the new y (nose up
    positive), then roll phi about the new x (right wing down positive); ``v_body = C @ v_ned``.
    """
    return ca.mtimes(rotation_x(roll), ca.mtimes(rotation_y(pitch), rotation_z(yaw)))


def yaw_pitch_roll_from_matrix(matrix: Numeric) -> tuple[Numeric, Numeric, Numeric]:
    """Inverse of :func:`body_from_ned_matrix`: ``(yaw, pitch, roll)``, pitch in [-pi/2, pi/2].

    ``yaw = atan2(C[0,1], C[0,0])``, ``pitch = -asin(C[0,2])``, ``roll = atan2(C[1,2], C[2,2])``;
    yaw and roll in (-pi, pi]. Singular (gimbal lock) at pitch = +-90 deg.
    """
    c = as_matrix3(matrix)
    yaw = ca.atan2(c[0, 1], c[0, 0])
    pitch = -ca.asin(ca.fmin(ca.fmax(c[0, 2], -1), 1))
    roll = ca.atan2(c[1, 2], c[2, 2])
    return as_scalar(yaw), as_scalar(pitch), as_scalar(roll)


__all__ += ["ned_matrix", "body_from_ned_matrix", "yaw_pitch_roll_from_matrix"]
