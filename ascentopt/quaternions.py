"""Attitude quaternions of the thesis (section 2.3.3, eqs. 2.19-2.21), scalar first ``(e0, e1, e2, e3)``.

Convention (fixed by eq. 2.20): Hamilton product, ``q_dot = 0.5 q (x) (0, omega_body)``, i.e. ``q``
rotates the reference (launch) axes onto the body axes: ``v_ref = q (x) v_body (x) q*`` and the
frame-transformation matrix is ``C_body_ref = matrix_from_quaternion(q)`` (``v_body = C @ v_ref``).
For the thesis sequence (2.14) ``q = q_x(roll) (x) q_z(yaw) (x) q_y(pitch)``, which is eq. (2.19).

Legend inside equation bodies: e0..e3 quaternion components; phi roll, psi yaw (the thesis's psi_E),
theta pitch; p, q, r body rates (rad/s).

Thesis errata (checked numerically in ``tests/unit/test_frames.py``): in eq. (2.21) the yaw formula
lacks a factor 2 (``psi = asin(2 (e0 e3 - e1 e2))``) and the roll denominator must be
``e0^2 - e1^2 + e2^2 - e3^2`` (the thesis prints ``e0^2 - e1^2 - e2^2 + e3^2``, which is C_33, not
C_22). Eqs. (2.19) and (2.20) are consistent with (2.14) and (2.17) as printed.

All functions use CasADi operations (numbers in -> DM / float out; SX / MX in -> expressions),
except :func:`quaternion_from_matrix` (Shepperd's branch selection is numeric only).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from .symbolic import Numeric, as_column, as_scalar

__all__ = [
    "quaternion_from_euler", "euler_from_quaternion", "quaternion_rate", "quaternion_multiply",
    "quaternion_conjugate", "quaternion_normalize", "matrix_from_quaternion", "quaternion_from_matrix",
]


def quaternion_from_euler(roll: Numeric, yaw: Numeric, pitch: Numeric) -> Numeric:
    """Thesis eq. (2.19), exactly as printed: quaternion (4x1) of ``body_from_launch_matrix(roll, yaw, pitch)``."""
    cf, sf = ca.cos(roll / 2), ca.sin(roll / 2)
    cy, sy = ca.cos(yaw / 2), ca.sin(yaw / 2)
    ct, st = ca.cos(pitch / 2), ca.sin(pitch / 2)
    return ca.vertcat(
        cy * ct * cf + sy * st * sf,
        cy * ct * sf - sy * st * cf,
        cy * st * cf - sy * ct * sf,
        sy * ct * cf + cy * st * sf,
    )


def euler_from_quaternion(quaternion: Numeric) -> tuple[Numeric, Numeric, Numeric]:
    """Corrected thesis eq. (2.21): ``(roll, yaw, pitch)`` of a (not necessarily unit) quaternion.

    ``phi = atan2(2 (e2 e3 + e0 e1), e0^2 - e1^2 + e2^2 - e3^2)``,
    ``psi = asin(2 (e0 e3 - e1 e2) / |q|^2)``, ``theta = atan2(2 (e1 e3 + e0 e2), e0^2 + e1^2 - e2^2 - e3^2)``.
    atan2 (not the thesis's tan^-1 of a ratio) keeps the quadrant. yaw in [-pi/2, pi/2].
    """
    e = as_column(quaternion, 4)
    e0, e1, e2, e3 = e[0], e[1], e[2], e[3]
    norm2 = ca.dot(e, e)
    roll = ca.atan2(2 * (e2 * e3 + e0 * e1), e0**2 - e1**2 + e2**2 - e3**2)
    sin_yaw = 2 * (e0 * e3 - e1 * e2) / norm2
    yaw = ca.asin(ca.fmin(ca.fmax(sin_yaw, -1), 1))
    pitch = ca.atan2(2 * (e1 * e3 + e0 * e2), e0**2 + e1**2 - e2**2 - e3**2)
    return as_scalar(roll), as_scalar(yaw), as_scalar(pitch)


def quaternion_rate(quaternion: Numeric, body_rates: Numeric) -> Numeric:
    """Thesis eq. (2.20): ``q_dot`` (4x1) from body rates ``(p, q, r)`` (rad/s); = 0.5 q (x) (0, omega)."""
    e = as_column(quaternion, 4)
    w = as_column(body_rates, 3)
    e0, e1, e2, e3 = e[0], e[1], e[2], e[3]
    omega_matrix = ca.vertcat(
        ca.horzcat(-e1, -e2, -e3),
        ca.horzcat(e0, -e3, e2),
        ca.horzcat(e3, e0, -e1),
        ca.horzcat(-e2, e1, e0),
    )
    return 0.5 * ca.mtimes(omega_matrix, w)


def quaternion_multiply(left: Numeric, right: Numeric) -> Numeric:
    """Hamilton product ``left (x) right`` (4x1). Frame matrices compose in reverse:
    ``matrix_from_quaternion(a (x) b) = matrix_from_quaternion(b) @ matrix_from_quaternion(a)``."""
    a = as_column(left, 4)
    b = as_column(right, 4)
    a0, av = a[0], a[1:4]
    b0, bv = b[0], b[1:4]
    return ca.vertcat(a0 * b0 - ca.dot(av, bv), a0 * bv + b0 * av + ca.cross(av, bv))


def quaternion_conjugate(quaternion: Numeric) -> Numeric:
    """``(e0, -e1, -e2, -e3)`` (4x1): the inverse rotation of a unit quaternion."""
    e = as_column(quaternion, 4)
    return ca.vertcat(e[0], -e[1:4])


def quaternion_normalize(quaternion: Numeric) -> Numeric:
    """``q / |q|`` (4x1)."""
    e = as_column(quaternion, 4)
    return e / ca.sqrt(ca.dot(e, e))


def matrix_from_quaternion(quaternion: Numeric) -> Numeric:
    """Frame-transformation matrix ``C_body_ref`` (3x3) of ``q``; equals ``body_from_launch_matrix``
    of the same Euler angles. Divided by ``|q|^2`` so a drifting (non-unit) ``q`` still gives a rotation.

    ``C = R(q)^T`` where ``R`` is the usual active matrix, e.g. ``C[0,1] = 2 (e1 e2 + e0 e3)``.
    """
    e = as_column(quaternion, 4)
    e0, e1, e2, e3 = e[0], e[1], e[2], e[3]
    norm2 = ca.dot(e, e)
    c = ca.vertcat(
        ca.horzcat(e0**2 + e1**2 - e2**2 - e3**2, 2 * (e1 * e2 + e0 * e3), 2 * (e1 * e3 - e0 * e2)),
        ca.horzcat(2 * (e1 * e2 - e0 * e3), e0**2 - e1**2 + e2**2 - e3**2, 2 * (e2 * e3 + e0 * e1)),
        ca.horzcat(2 * (e1 * e3 + e0 * e2), 2 * (e2 * e3 - e0 * e1), e0**2 - e1**2 - e2**2 + e3**2),
    )
    return c / norm2


def quaternion_from_matrix(matrix: Numeric) -> np.ndarray:
    """Unit quaternion (numpy, length 4, e0 >= 0) of a frame matrix ``C_body_ref`` (Shepperd 1978).

    Shepperd's method picks the largest of 1 + trace and 1 + 2 C_kk - trace, so the square root is
    taken of a number >= 1 and the divisions are well conditioned for every rotation (incl. 180 deg).
    """
    # Work with the active matrix R = C^T (R[i, j] = C[j, i]).
    r = np.asarray(ca.DM(matrix) if isinstance(matrix, ca.DM) else matrix, dtype=float).reshape(3, 3).T
    trace = np.trace(r)
    candidates = [trace, r[0, 0], r[1, 1], r[2, 2]]
    k = int(np.argmax(candidates))
    if k == 0:
        e0 = 0.5 * np.sqrt(1 + trace)
        e = [e0, (r[2, 1] - r[1, 2]) / (4 * e0), (r[0, 2] - r[2, 0]) / (4 * e0), (r[1, 0] - r[0, 1]) / (4 * e0)]
    elif k == 1:
        e1 = 0.5 * np.sqrt(1 + 2 * r[0, 0] - trace)
        e = [(r[2, 1] - r[1, 2]) / (4 * e1), e1, (r[0, 1] + r[1, 0]) / (4 * e1), (r[0, 2] + r[2, 0]) / (4 * e1)]
    elif k == 2:
        e2 = 0.5 * np.sqrt(1 + 2 * r[1, 1] - trace)
        e = [(r[0, 2] - r[2, 0]) / (4 * e2), (r[0, 1] + r[1, 0]) / (4 * e2), e2, (r[1, 2] + r[2, 1]) / (4 * e2)]
    else:
        e3 = 0.5 * np.sqrt(1 + 2 * r[2, 2] - trace)
        e = [(r[1, 0] - r[0, 1]) / (4 * e3), (r[0, 2] + r[2, 0]) / (4 * e3), (r[1, 2] + r[2, 1]) / (4 * e3), e3]
    q = np.asarray(e)
    q /= np.linalg.norm(q)
    return -q if q[0] < 0 else q
