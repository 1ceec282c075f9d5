"""Point-mass motion in Earth-relative spherical variables (thesis section 2.2, eqs. 2.2-2.13).

The thesis's second form of the translational motion that :mod:`ascentopt.dynamics.point_mass`
integrates in ECI: an independent cross-check of the production equations
(``tests/unit/test_spherical_crosscheck.py``) and the start of the thesis's guidance estimates
(eq. 2.13). Gravity is g = mu / R^2 of a spherical Earth turning at omega about its polar axis.
CasADi operations throughout: floats/DM give numbers, SX/MX give expressions.

Equations as corrected here (each misprint of the thesis is noted at its formula; the list, and
how each was checked: docs/design-notes.md#spherical-dynamics)::

    lambda' = V cos(gamma) cos(psi) / (R cos(tau))                               (2.2)
    tau'    = V cos(gamma) sin(psi) / R
    R'      = V sin(gamma)
    V'      = a_V1 + a_V2 + a_V3                                                 (2.4) = (2.13)
    gamma'  = a_gamma1 + a_gamma2 + a_gamma3 + a_gammaV
    psi'    = a_psi1 + a_psi2 + a_psi3 + a_psiV

    n   = cos(mu) Y_Gamma + sin(mu) Z_Psi       unit normal to the velocity: the lift direction
    X_b = cos(alpha) X_V + sin(alpha) n         body axis
    F   = T X_b - D X_V + L n                   applied force besides gravity, projected by (2.12)

with centrifugal (1, eq. 2.6), Coriolis (2, eq. 2.10), applied-force (3, eq. 2.12) and transport
(V, eq. 2.11: the local frame turning over the sphere) terms. State (SI, relative to the rotating
Earth) and legend::

    lambda   Earth-fixed longitude (rad): atan2(y, x) - omega t in ECI, not wrapped
    tau      geocentric latitude (rad);  R  distance from the Earth's centre (m)
    V        speed relative to the rotating Earth, |v - omega x r| (m/s)
    gamma    flight-path angle of that velocity above the local horizontal (rad, + up)
    psi      its heading from EAST toward NORTH (rad); azimuth = pi/2 - psi
    X_V      unit Earth-relative velocity = (cos g cos p, cos g sin p, sin g) in ENU (frames.enu_matrix)
    Y_Gamma  unit normal to X_V in its vertical plane, toward +U;  Z_Psi = X_V x Y_Gamma, horizontal
    alpha    total angle of attack, between X_b and X_V;  mu  angle about X_V from Y_Gamma to Z_Psi
    T, D, L  thrust along X_b, drag along -X_V, lift (signed) along n (N);  m mass (kg)

n is the lift direction ``l_hat`` of :mod:`ascentopt.dynamics.point_mass`, so L = q S C_L, D = q S C_D.
"""

from __future__ import annotations

import casadi as ca

from ..frames import enu_matrix, velocity_frame_angles
from ..symbolic import Numeric, as_casadi

__all__ = [
    "SPHERICAL_STATE_NAMES",
    "SPHERICAL_STATE_UNITS",
    "point_mass_gravity",
    "position_rates",
    "velocity_rates_from_enu_acceleration",
    "centrifugal_acceleration_enu",
    "coriolis_acceleration_enu",
    "centrifugal_terms",
    "coriolis_terms",
    "transport_terms",
    "force_terms",
    "spherical_derivatives",
    "velocity_frame_axes_enu",
    "applied_force_enu",
    "spherical_from_cartesian",
    "cartesian_from_spherical",
]

SPHERICAL_STATE_NAMES = ("longitude", "latitude", "radius", "speed", "flight_path_angle", "heading")
SPHERICAL_STATE_UNITS = ("rad", "rad", "m", "m/s", "rad", "rad")


def _unpack_state(state: Numeric) -> tuple[Numeric, ...]:
    """(lambda, tau, R, V, gamma, psi) from a 6-sequence or a 6x1 CasADi column."""
    return tuple(state[i] for i in range(6))


def point_mass_gravity(mu_gravity: Numeric, radius: Numeric) -> Numeric:
    """Magnitude of the gravitational acceleration of a spherical Earth, g = mu / R^2 (m/s^2)."""
    return mu_gravity / radius ** 2


# -- kinematics (2.2) ------------------------------------------------------------------------

def position_rates(radius: Numeric, latitude: Numeric, speed: Numeric, flight_path_angle: Numeric,
                   heading: Numeric) -> tuple[Numeric, Numeric, Numeric]:
    """(lambda', tau', R') of eq. (2.2) from the Earth-relative velocity."""
    R, tau, V, gamma, psi = radius, latitude, speed, flight_path_angle, heading
    longitude_rate = V * ca.cos(gamma) * ca.cos(psi) / (R * ca.cos(tau))        # (2.2)
    # (2.2) correction: printed tau' = V cos(gamma) sin(psi) / (R cos(tau)). The northward
    # velocity V cos(gamma) sin(psi) moves the point along a meridian of radius R, so
    # tau' = V_N / R; only the parallel (radius R cos(tau)) carries the 1/cos(tau).
    latitude_rate = V * ca.cos(gamma) * ca.sin(psi) / R                          # (2.2)
    radius_rate = V * ca.sin(gamma)                                              # (2.2)
    return longitude_rate, latitude_rate, radius_rate


# -- projection of an ENU acceleration on (V, gamma, psi) (2.3) ------------------------------

def velocity_rates_from_enu_acceleration(acceleration_enu: Numeric, speed: Numeric, flight_path_angle: Numeric,
                                         heading: Numeric) -> tuple[Numeric, Numeric, Numeric]:
    """(a_V, a_gamma, a_psi) of eq. (2.3): the rates of (V, gamma, psi) caused by an acceleration
    with ENU components ``acceleration_enu`` (the turning of the ENU frame itself is eq. 2.11)."""
    a_E, a_N, a_U = acceleration_enu[0], acceleration_enu[1], acceleration_enu[2]
    V, gamma, psi = speed, flight_path_angle, heading
    cg, sg, cp, sp = ca.cos(gamma), ca.sin(gamma), ca.cos(psi), ca.sin(psi)
    # (2.3) correction: the first row is printed (cos g cos p, cos g sin p, -sin g). V' = X_V . a
    # and X_V = (cos g cos p, cos g sin p, +sin g); only +sin g turns gravity -g U into the
    # -g sin(gamma) of (2.12).
    a_V = cg * cp * a_E + cg * sp * a_N + sg * a_U                               # (2.3) row 1
    a_gamma = (-sg * cp * a_E - sg * sp * a_N + cg * a_U) / V                    # (2.3) row 2
    a_psi = (-sp * a_E + cp * a_N) / (V * cg)                                    # (2.3) row 3
    return a_V, a_gamma, a_psi


# -- centrifugal acceleration (2.5) and its effect (2.6) -------------------------------------

def centrifugal_acceleration_enu(radius: Numeric, latitude: Numeric,
                                 omega: Numeric) -> tuple[Numeric, Numeric, Numeric]:
    """(a_E1, a_N1, a_U1) of eq. (2.5): -omega x (omega x R) in ENU components."""
    R, tau = radius, latitude
    a_E1 = 0 * R                                                                 # (2.5)
    a_N1 = -R * omega ** 2 * ca.cos(tau) * ca.sin(tau)                           # (2.5)
    # (2.5) correction: printed a_U1 = -R w^2 cos^2(tau). The centrifugal acceleration, of
    # magnitude R w^2 cos(tau), points away from the polar axis, i.e. along
    # cos(tau) U - sin(tau) N: its U component is positive (it lightens the vehicle).
    a_U1 = R * omega ** 2 * ca.cos(tau) ** 2                                     # (2.5)
    return a_E1, a_N1, a_U1


def centrifugal_terms(radius: Numeric, latitude: Numeric, speed: Numeric, flight_path_angle: Numeric, heading: Numeric,
                      omega: Numeric) -> tuple[Numeric, Numeric, Numeric]:
    """(a_V1, a_gamma1, a_psi1) of eq. (2.6): eq. (2.3) applied to eq. (2.5). Printed correctly
    (the sign errors of the printed 2.3 row 1 and 2.5 a_U1 cancel in a_V1)."""
    R, tau, V, gamma, psi = radius, latitude, speed, flight_path_angle, heading
    ct, st = ca.cos(tau), ca.sin(tau)
    cg, sg, cp, sp = ca.cos(gamma), ca.sin(gamma), ca.cos(psi), ca.sin(psi)
    a_V1 = R * omega ** 2 * ct * (ct * sg - st * cg * sp)                        # (2.6)
    a_gamma1 = R * omega ** 2 / V * ct * (ct * cg + st * sg * sp)                # (2.6)
    a_psi1 = -R * omega ** 2 / (V * cg) * ct * st * cp                           # (2.6)
    return a_V1, a_gamma1, a_psi1


# -- Coriolis acceleration (2.7-2.9) and its effect (2.10) -----------------------------------

def coriolis_acceleration_enu(speed: Numeric, flight_path_angle: Numeric, heading: Numeric, latitude: Numeric,
                              omega: Numeric) -> tuple[Numeric, Numeric, Numeric]:
    """(a_E2, a_N2, a_U2): the Coriolis acceleration -2 omega x V in ENU (eqs. 2.7-2.9)."""
    V, gamma, psi, tau = speed, flight_path_angle, heading, latitude
    ct, st = ca.cos(tau), ca.sin(tau)
    cg, sg, cp, sp = ca.cos(gamma), ca.sin(gamma), ca.cos(psi), ca.sin(psi)
    # (2.7): omega = (0, w cos(tau), w sin(tau)), V = V (cos g cos p, cos g sin p, sin g) in ENU.
    # (2.8)-(2.9) correction: printed "2 omega x V = det[e; omega; V]" with
    # a_E2 = w V (cos(tau) sin g - sin(tau) cos g sin p), a_N2 = w V sin(tau) cos g cos p,
    # a_U2 = -w V cos(tau) cos g cos p. That determinant is omega x V; the Coriolis acceleration
    # is -2 omega x V, and only that gives the (correct) eq. 2.10 through eq. 2.3.
    a_E2 = -2 * omega * V * (ct * sg - st * cg * sp)                             # (2.9)
    a_N2 = -2 * omega * V * (st * cg * cp)                                       # (2.9)
    a_U2 = 2 * omega * V * (ct * cg * cp)                                        # (2.9)
    return a_E2, a_N2, a_U2


def coriolis_terms(latitude: Numeric, flight_path_angle: Numeric, heading: Numeric,
                   omega: Numeric) -> tuple[Numeric, Numeric, Numeric]:
    """(a_V2, a_gamma2, a_psi2) of eq. (2.10): eq. (2.3) applied to -2 omega x V. Printed correctly."""
    tau, gamma, psi = latitude, flight_path_angle, heading
    a_V2 = 0 * tau                                                               # (2.10)
    a_gamma2 = 2 * omega * ca.cos(tau) * ca.cos(psi)                             # (2.10)
    a_psi2 = 2 * omega * (ca.cos(tau) * ca.tan(gamma) * ca.sin(psi) - ca.sin(tau))  # (2.10)
    return a_V2, a_gamma2, a_psi2


# -- turning of the local frame along the path (2.11) ----------------------------------------

def transport_terms(radius: Numeric, latitude: Numeric, speed: Numeric, flight_path_angle: Numeric,
                    heading: Numeric) -> tuple[Numeric, Numeric]:
    """(a_gammaV, a_psiV) of eq. (2.11): turning of (gamma, psi) because the local ENU frame
    turns as the vehicle moves over the sphere (figs. 2.8-2.10)."""
    R, tau, V, gamma, psi = radius, latitude, speed, flight_path_angle, heading
    # (2.11) is not legible in the available text; written from its description and checked
    # against the Cartesian equations: the horizontal speed V cos(gamma) over radius R turns the
    # local vertical (fig. 2.8), and the eastward part V cos(gamma) cos(psi) over the turning
    # radius R cot(tau) turns north (fig. 2.10) -- a great circle heading east in the northern
    # hemisphere turns south, so psi (from east toward north) decreases.
    a_gammaV = V * ca.cos(gamma) / R                                             # (2.11)
    a_psiV = -V * ca.cos(gamma) * ca.cos(psi) * ca.tan(tau) / R                  # (2.11)
    return a_gammaV, a_psiV


# -- thrust, drag, lift, gravity (2.12) ------------------------------------------------------

def force_terms(speed: Numeric, flight_path_angle: Numeric, thrust: Numeric, alpha: Numeric, bank_mu: Numeric,
                drag: Numeric, lift: Numeric, mass: Numeric, gravity: Numeric) -> tuple[Numeric, Numeric, Numeric]:
    """(a_V3, a_gamma3, a_psi3) of eq. (2.12): thrust T along X_b, drag D along -X_V, lift L along
    n = cos(mu) Y_Gamma + sin(mu) Z_Psi, and gravity g along -U (see the module docstring).

    Along (X_V, Y_Gamma, Z_Psi) the applied force is ``(T cos(alpha) - D, (T sin(alpha) + L) cos(mu),
    (T sin(alpha) + L) sin(mu))``: what eq. 2.12 projects."""
    V, gamma, T, D, L, m, g = speed, flight_path_angle, thrust, drag, lift, mass, gravity
    normal_force = T * ca.sin(alpha) + L                     # along n, normal to the velocity
    a_V3 = (T * ca.cos(alpha) - D - m * g * ca.sin(gamma)) / m                   # (2.12)
    a_gamma3 = (normal_force * ca.cos(bank_mu) - m * g * ca.cos(gamma)) / (m * V)  # (2.12)
    a_psi3 = -normal_force * ca.sin(bank_mu) / (m * V * ca.cos(gamma))          # (2.12)
    return a_V3, a_gamma3, a_psi3


# -- the sum (2.4) = (2.13) ------------------------------------------------------------------

def spherical_derivatives(state: Numeric, thrust: Numeric, alpha: Numeric, bank_mu: Numeric, drag: Numeric,
                          lift: Numeric, mass: Numeric, mu_gravity: Numeric, omega: Numeric) -> Numeric:
    """d/dt of (lambda, tau, R, V, gamma, psi), eqs. (2.2) and (2.4)/(2.13), as a 6x1 CasADi column.

    ``state`` = (longitude, latitude, radius, speed, flight_path_angle, heading) (sequence or
    column); ``thrust``, ``drag``, ``lift`` magnitudes (N); ``alpha`` total angle of attack and
    ``bank_mu`` the angle mu (rad), defined in the module docstring; ``mass`` (kg);
    ``mu_gravity`` (m^3/s^2); ``omega`` Earth rotation rate (rad/s).
    """
    lam, tau, R, V, gamma, psi = _unpack_state(state)
    del lam                                              # the equations do not depend on it
    g = point_mass_gravity(mu_gravity, R)
    longitude_rate, latitude_rate, radius_rate = position_rates(R, tau, V, gamma, psi)   # (2.2)
    a_V1, a_gamma1, a_psi1 = centrifugal_terms(R, tau, V, gamma, psi, omega)             # (2.6)
    a_V2, a_gamma2, a_psi2 = coriolis_terms(tau, gamma, psi, omega)                      # (2.10)
    a_gammaV, a_psiV = transport_terms(R, tau, V, gamma, psi)                            # (2.11)
    a_V3, a_gamma3, a_psi3 = force_terms(V, gamma, thrust, alpha, bank_mu, drag, lift, mass, g)  # (2.12)
    speed_rate = a_V1 + a_V2 + a_V3                                              # (2.4), V' (printed "V =")
    flight_path_rate = a_gamma1 + a_gamma2 + a_gamma3 + a_gammaV                 # (2.4)
    heading_rate = a_psi1 + a_psi2 + a_psi3 + a_psiV                             # (2.4)
    return ca.vertcat(longitude_rate, latitude_rate, radius_rate,
                      speed_rate, flight_path_rate, heading_rate)


# -- force directions (fig. 2.5) -------------------------------------------------------------

def velocity_frame_axes_enu(flight_path_angle: Numeric, heading: Numeric) -> tuple[Numeric, Numeric, Numeric]:
    """(X_V, Y_Gamma, Z_Psi) as ENU 3x1 columns (fig. 2.5; rows of frames.velocity_frame_matrix)."""
    cg, sg = ca.cos(flight_path_angle), ca.sin(flight_path_angle)
    cp, sp = ca.cos(heading), ca.sin(heading)
    x_v = ca.vertcat(cg * cp, cg * sp, sg)
    y_gamma = ca.vertcat(-sg * cp, -sg * sp, cg)
    z_psi = ca.vertcat(sp, -cp, 0 * sg)
    return x_v, y_gamma, z_psi


def applied_force_enu(flight_path_angle: Numeric, heading: Numeric, thrust: Numeric, alpha: Numeric, bank_mu: Numeric,
                      drag: Numeric, lift: Numeric) -> Numeric:
    """F = T X_b - D X_V + L n in ENU components (N), with n = cos(mu) Y_Gamma + sin(mu) Z_Psi and
    X_b = cos(alpha) X_V + sin(alpha) n: the force that eq. (2.12) projects."""
    x_v, y_gamma, z_psi = velocity_frame_axes_enu(flight_path_angle, heading)
    normal = ca.cos(bank_mu) * y_gamma + ca.sin(bank_mu) * z_psi
    body_axis = ca.cos(alpha) * x_v + ca.sin(alpha) * normal
    return thrust * body_axis - drag * x_v + lift * normal


# -- conversions to and from ECI Cartesian ---------------------------------------------------

def spherical_from_cartesian(r_eci: Numeric, v_eci: Numeric, t: Numeric, omega: Numeric) -> Numeric:
    """(lambda, tau, R, V, gamma, psi) as a 6x1 column from ECI position and inertial velocity.

    lambda = atan2(y, x) - omega t (Earth-fixed longitude, ECI and Earth-fixed frames coincide at
    t = 0, eq. 2.1; not wrapped), tau = atan2(z, sqrt(x^2 + y^2)), R = |r|; V, gamma, psi from
    the Earth-relative velocity v - omega x r in the local ENU frame.
    """
    r = as_casadi(r_eci, 3)
    v = as_casadi(v_eci, 3)
    x, y, z = r[0], r[1], r[2]
    inertial_longitude = ca.atan2(y, x)
    latitude = ca.atan2(z, ca.sqrt(x ** 2 + y ** 2))
    radius = ca.norm_2(r)
    relative_velocity = v - ca.cross(ca.vertcat(0, 0, omega), r)
    # ENU of an ECI vector: enu_matrix at the inertial longitude lambda + omega t
    velocity_enu = ca.mtimes(enu_matrix(latitude, inertial_longitude), relative_velocity)
    speed, flight_path_angle, heading = velocity_frame_angles(velocity_enu)
    return ca.vertcat(inertial_longitude - omega * t, latitude, radius,
                      speed, flight_path_angle, heading)


def cartesian_from_spherical(state: Numeric, t: Numeric, omega: Numeric) -> tuple[Numeric, Numeric]:
    """(r_eci, v_eci) as 3x1 columns from (lambda, tau, R, V, gamma, psi) at time ``t``.

    r = R U (eq. 2.1 with the inertial longitude lambda + omega t); v = V X_V + omega x r.
    """
    lam, tau, R, V, gamma, psi = _unpack_state(state)
    enu = enu_matrix(tau, lam + omega * t)          # rows E, N, U in ECI components
    x_v, _, _ = velocity_frame_axes_enu(gamma, psi)
    position = R * enu[2, :].T
    relative_velocity = V * ca.mtimes(enu.T, x_v)
    velocity = relative_velocity + ca.cross(ca.vertcat(0, 0, omega), position)
    return position, velocity
