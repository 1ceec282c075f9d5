"""Classical orbital elements <-> state vectors, terminal-orbit residuals and the launch azimuth.

Legend (inside equation bodies): r, v position / velocity (m, m/s, any inertial frame with z toward
the north pole); mu gravitational parameter (m^3/s^2); h = r x v; e_vec eccentricity vector;
xi = v^2/2 - mu/|r| specific energy; a, e, i, raan (Omega), argp (omega), nu true anomaly;
p = a (1 - e^2) semi-latus rectum; P, Q, W perifocal unit vectors (to perigee, 90 deg ahead in the
orbit plane, along h).

- :func:`elements_from_state`, :func:`state_from_elements`: numpy, numbers only, robust for
  circular and equatorial orbits (see the conventions in :func:`elements_from_state`).
- :func:`angular_momentum`, :func:`eccentricity_vector`, :func:`specific_energy`,
  :func:`orbit_target_residuals`, :func:`circular_orbit_residuals`, :func:`apsides_residuals`:
  CasADi operations, for NLP terminal constraints; they use no arccos and never divide by e or
  sin(i), so they stay smooth on circular and equatorial orbits.
- :func:`launch_azimuth`, :func:`launch_azimuth_rotating`: seed 001 eq. (15) and the rotating-Earth
  correction (numbers only; they raise :class:`ModelError` for unreachable inclinations).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from .constants import WGS84_EQUATORIAL_RADIUS, WGS84_ROTATION_RATE
from .errors import ModelError
from .frames import as_column_vector
from .symbolic import Numeric

__all__ = [
    "OrbitalElements", "elements_from_state", "state_from_elements",
    "angular_momentum", "eccentricity_vector", "specific_energy", "perifocal_basis",
    "target_angular_momentum", "target_eccentricity_vector",
    "orbit_target_residual_terms", "orbit_target_residuals",
    "circular_orbit_residuals", "apsides_residuals",
    "launch_azimuth", "launch_azimuth_rotating",
]

TWO_PI = 2.0 * np.pi
#: Below this eccentricity an orbit is treated as circular, and below this inclination (or above
#: pi minus it) as equatorial, by :func:`elements_from_state`.
CIRCULAR_TOLERANCE = 1e-10
EQUATORIAL_TOLERANCE = 1e-10


def _plain(value: Any) -> float | np.ndarray:
    """0-d numpy results as Python floats; arrays unchanged."""
    value = np.asarray(value, dtype=float)
    return float(value) if value.ndim == 0 else value


@dataclass(frozen=True)
class OrbitalElements:
    """Classical elements (m, rad). Fields are floats, or equal-length arrays for a batch.

    Angles are in [0, 2 pi) (inclination in [0, pi]). A hyperbolic orbit has a < 0 and e > 1.
    """

    semi_major_axis: float
    eccentricity: float
    inclination: float
    raan: float
    argument_of_perigee: float
    true_anomaly: float

    @property
    def semi_latus_rectum(self) -> float | np.ndarray:
        """p = a (1 - e^2), m."""
        return _plain(np.multiply(self.semi_major_axis, 1 - np.square(self.eccentricity)))

    @property
    def perigee_radius(self) -> float | np.ndarray:
        """r_p = a (1 - e), m."""
        return _plain(np.multiply(self.semi_major_axis, 1 - np.asarray(self.eccentricity)))

    @property
    def apogee_radius(self) -> float | np.ndarray:
        """r_a = a (1 + e), m; infinite for open (e >= 1) orbits."""
        e = np.asarray(self.eccentricity, dtype=float)
        return _plain(np.where(e < 1, np.multiply(self.semi_major_axis, 1 + e), np.inf))

    @property
    def argument_of_latitude(self) -> float | np.ndarray:
        """u = omega + nu in [0, 2 pi), rad (the well-conditioned angle of a near-circular orbit)."""
        return _plain(_wrap(np.add(self.argument_of_perigee, self.true_anomaly)))

    def period(self, mu: float) -> float | np.ndarray:
        """Orbital period 2 pi sqrt(a^3 / mu), s; infinite for open orbits."""
        a = np.asarray(self.semi_major_axis, dtype=float)
        closed = (a > 0) & (np.asarray(self.eccentricity) < 1)
        return _plain(np.where(closed, TWO_PI * np.sqrt(np.abs(a) ** 3 / mu), np.inf))


def _wrap(angle: Any) -> np.ndarray:
    """Angle(s) in [0, 2 pi); np.mod of a tiny negative number rounds to 2 pi, mapped to 0."""
    wrapped = np.mod(angle, TWO_PI)
    return np.where(wrapped >= TWO_PI, 0.0, wrapped)


def _signed_angle(from_dir: np.ndarray, to_dir: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """Angle from ``from_dir`` to ``to_dir`` about ``axis`` (rows of (N, 3) arrays), atan2 form."""
    sine = np.einsum("ij,ij->i", np.cross(from_dir, to_dir), axis)
    cosine = np.einsum("ij,ij->i", from_dir, to_dir)
    return np.arctan2(sine, cosine)


def elements_from_state(position: np.ndarray, velocity: np.ndarray, mu: float) -> OrbitalElements:
    """Classical elements of the state ``(position, velocity)`` (numpy; (3,) or (N, 3) rows).

    Robust conventions (no NaN): equatorial (i < 1e-10 or i > pi - 1e-10): raan = 0 and the
    argument of perigee is measured from +x (it is then the longitude of perigee, taken about h, so
    for a retrograde orbit it is measured the way the satellite moves); circular (e < 1e-10):
    argument of perigee = 0 and the true anomaly is measured from the node (argument of latitude),
    or from +x if also equatorial (true longitude). Every angle comes from atan2, never arccos.

    Near (not below) the tolerances the combinations stay accurate even where the individual angles
    cannot: omega + nu for e ~ 1e-9, raan + omega (raan - omega retrograde) for i ~ 1e-9.
    Raises :class:`ModelError` for a rectilinear state (h = 0).
    """
    r, v = np.asarray(position, dtype=float), np.asarray(velocity, dtype=float)
    if r.shape == (3, 1):            # a CasADi / column vector
        r, v = r.ravel(), v.reshape(-1)
    single = r.ndim == 1
    r, v = np.atleast_2d(r), np.atleast_2d(v)
    h = np.cross(r, v)
    r_norm = np.linalg.norm(r, axis=1)
    h_norm = np.linalg.norm(h, axis=1)
    if np.any(h_norm <= 1e-14 * r_norm * np.linalg.norm(v, axis=1)) or np.any(r_norm == 0):
        raise ModelError("elements_from_state: rectilinear or zero state (angular momentum r x v = 0)")
    h_hat = h / h_norm[:, None]
    r_dot_v = np.einsum("ij,ij->i", r, v)
    v2 = np.einsum("ij,ij->i", v, v)
    e_vec = ((v2 - mu / r_norm)[:, None] * r - r_dot_v[:, None] * v) / mu
    ecc = np.linalg.norm(e_vec, axis=1)
    energy = v2 / 2 - mu / r_norm
    with np.errstate(divide="ignore"):
        sma = np.where(energy != 0, -mu / (2 * np.where(energy != 0, energy, 1.0)), np.inf)

    node = np.stack([-h[:, 1], h[:, 0], np.zeros_like(h_norm)], axis=1)   # z x h
    node_norm = np.linalg.norm(node, axis=1)
    inclination = np.arctan2(node_norm, h[:, 2])
    equatorial = (inclination < EQUATORIAL_TOLERANCE) | (inclination > np.pi - EQUATORIAL_TOLERANCE)
    circular = ecc < CIRCULAR_TOLERANCE

    x_axis = np.broadcast_to([1.0, 0.0, 0.0], r.shape)
    reference = np.where(equatorial[:, None], x_axis, node / np.where(equatorial, 1.0, node_norm)[:, None])
    raan = np.where(equatorial, 0.0, np.arctan2(h[:, 0], -h[:, 1]))
    perigee_dir = np.where(circular[:, None], reference, e_vec / np.where(circular, 1.0, ecc)[:, None])
    argp = np.where(circular, 0.0, _signed_angle(reference, perigee_dir, h_hat))
    nu = _signed_angle(perigee_dir, r, h_hat)

    fields: tuple[Any, ...] = (sma, ecc, inclination, _wrap(raan), _wrap(argp), _wrap(nu))   # arrays: a batch
    if single:
        return OrbitalElements(*(float(f[0]) for f in fields))
    return OrbitalElements(*fields)


def perifocal_basis(inclination: Numeric, raan: Numeric,
                    argument_of_perigee: Numeric) -> tuple[Numeric, Numeric, Numeric]:
    """Perifocal unit vectors ``(P, Q, W)`` (3x1 each, CasADi) in the inertial frame.

    ``P = R3(-Omega) R1(-i) R3(-omega) x``; ``W = (sin i sin Omega, -sin i cos Omega, cos i)``.
    """
    ci, si = ca.cos(inclination), ca.sin(inclination)
    co, so = ca.cos(raan), ca.sin(raan)
    cw, sw = ca.cos(argument_of_perigee), ca.sin(argument_of_perigee)
    p_hat = ca.vertcat(co * cw - so * sw * ci, so * cw + co * sw * ci, sw * si)
    q_hat = ca.vertcat(-co * sw - so * cw * ci, -so * sw + co * cw * ci, cw * si)
    w_hat = ca.vertcat(so * si, -co * si, ci)
    return p_hat, q_hat, w_hat


def state_from_elements(elements: OrbitalElements, mu: float) -> tuple[np.ndarray, np.ndarray]:
    """``(position, velocity)`` numpy arrays ((3,) each, or (N, 3) for array-valued elements)."""
    fields = np.broadcast_arrays(*(np.asarray(getattr(elements, name), dtype=float) for name in (
        "semi_major_axis", "eccentricity", "inclination", "raan", "argument_of_perigee", "true_anomaly")))
    single = fields[0].ndim == 0
    rows = [np.ravel(f) for f in fields]
    positions, velocities = [], []
    for a, e, i, raan, argp, nu in zip(*rows):
        p = a * (1 - e * e)
        if not p > 0 or e < 0:
            raise ModelError(f"state_from_elements: a = {a} m with e = {e} gives no orbit (need a (1 - e^2) > 0)")
        radius = p / (1 + e * math.cos(nu))
        if not radius > 0:
            raise ModelError(f"state_from_elements: true anomaly {nu} rad is beyond the asymptote of e = {e}")
        p_hat, q_hat, _ = (np.asarray(vec).ravel() for vec in perifocal_basis(i, raan, argp))
        positions.append(radius * (math.cos(nu) * p_hat + math.sin(nu) * q_hat))
        velocities.append(math.sqrt(mu / p) * (-math.sin(nu) * p_hat + (e + math.cos(nu)) * q_hat))
    if single:
        return positions[0], velocities[0]
    return np.array(positions), np.array(velocities)


# -- CasADi terminal-condition helpers -------------------------------------------------------

def sin_flight_path_angle(position: Numeric, velocity: Numeric) -> Numeric:
    """sin of the flight-path angle of ``velocity`` above the local horizontal at ``position``
    (r.v / |r||v|). CasADi values give an expression (smooth where the angle itself is not, at
    +-90 deg); numbers a float, or an array for 3 x n columns of states."""
    if isinstance(position, (ca.SX, ca.MX)) or isinstance(velocity, (ca.SX, ca.MX)):
        return ca.dot(position, velocity) / (ca.norm_2(position) * ca.norm_2(velocity))
    r, v = np.asarray(position, float), np.asarray(velocity, float)
    speed = np.linalg.norm(v, axis=0)
    ratio = np.sum(r * v, axis=0) / (np.linalg.norm(r, axis=0) * np.maximum(speed, 1e-9))
    return np.clip(ratio, -1.0, 1.0) if ratio.ndim else float(min(1.0, max(-1.0, ratio)))


def flight_path_angle(position: Numeric, velocity: Numeric) -> Numeric:
    """The one home of the flight-path angle (rad) of ``velocity`` above the local horizontal at
    ``position``: inertial for an inertial velocity, Earth-relative for an Earth-relative one. A
    float for one state, an array for 3 x n columns; 0 at zero speed."""
    sine = sin_flight_path_angle(position, velocity)
    return ca.asin(sine) if isinstance(sine, (ca.SX, ca.MX)) else (
        np.arcsin(sine) if np.ndim(sine) else math.asin(sine))


def angular_momentum(position: Numeric, velocity: Numeric) -> Numeric:
    """h = r x v (3x1), m^2/s."""
    return ca.cross(as_column_vector(position), as_column_vector(velocity))


def eccentricity_vector(position: Numeric, velocity: Numeric, mu: Numeric) -> Numeric:
    """e_vec = v x h / mu - r / |r| (3x1): points to perigee, |e_vec| = e; smooth through e = 0."""
    r = as_column_vector(position)
    v = as_column_vector(velocity)
    return ca.cross(v, ca.cross(r, v)) / mu - r / ca.norm_2(r)


def specific_energy(position: Numeric, velocity: Numeric, mu: Numeric) -> Numeric:
    """xi = v.v / 2 - mu / |r|, J/kg (= -mu / (2 a))."""
    r = as_column_vector(position)
    v = as_column_vector(velocity)
    return ca.dot(v, v) / 2 - mu / ca.norm_2(r)


def target_angular_momentum(mu: Numeric, semi_major_axis: Numeric, eccentricity: Numeric, inclination: Numeric,
                            raan: Numeric) -> Numeric:
    """Target h vector (3x1): sqrt(mu a (1 - e^2)) (sin i sin Omega, -sin i cos Omega, cos i)."""
    _, _, w_hat = perifocal_basis(inclination, raan, 0.0)
    return ca.sqrt(mu * semi_major_axis * (1 - eccentricity**2)) * w_hat


def target_eccentricity_vector(eccentricity: Numeric, inclination: Numeric, raan: Numeric,
                               argument_of_perigee: Numeric) -> Numeric:
    """Target e_vec (3x1): e P(Omega, i, omega)."""
    p_hat, _, _ = perifocal_basis(inclination, raan, argument_of_perigee)
    return eccentricity * p_hat


def orbit_target_residual_terms(position: Numeric, velocity: Numeric, mu: Numeric, semi_major_axis: Numeric,
                                eccentricity: Numeric, inclination: Numeric, raan: Numeric,
                                argument_of_perigee: Numeric) -> dict[str, Numeric]:
    """All vector-form residuals of a five-element target, for choosing a custom subset.

    Keys (each a CasADi column, dimensionless):

    - ``"angular_momentum"`` (3): (h - h_target) / |h_target| -- fixes the plane (i, Omega) and p;
    - ``"eccentricity"`` (3): e_vec - e_target;
    - ``"eccentricity_in_plane"`` (2): (e_vec - e_target) . P and . Q -- fix e and omega;
    - ``"eccentricity_normal"`` (1): (e_vec - e_target) . W -- redundant: e_vec is perpendicular
      to h, so it vanishes once the angular-momentum residual does;
    - ``"energy"`` (1): (xi - xi_target) / |xi_target|, xi_target = -mu / (2 a) -- redundant given
      h and e (xi = -mu (1 - e^2) / (2 p)).

    Independent sets of 5: angular_momentum (3) + eccentricity_in_plane (2) (what
    :func:`orbit_target_residuals` returns), or e.g. h_z, energy and eccentricity (3) for a target
    away from the equator. The full 7 (h, e) have rank 5 at a solution; do not impose all of them as
    equalities (the NLP would fail LICQ).
    """
    h = angular_momentum(position, velocity)
    e_vec = eccentricity_vector(position, velocity, mu)
    h_target = target_angular_momentum(mu, semi_major_axis, eccentricity, inclination, raan)
    p_hat, q_hat, w_hat = perifocal_basis(inclination, raan, argument_of_perigee)
    e_error = e_vec - eccentricity * p_hat
    energy_target = -mu / (2 * semi_major_axis)
    return {
        "angular_momentum": (h - h_target) / ca.norm_2(h_target),
        "eccentricity": e_error,
        "eccentricity_in_plane": ca.vertcat(ca.dot(e_error, p_hat), ca.dot(e_error, q_hat)),
        "eccentricity_normal": ca.dot(e_error, w_hat),
        "energy": (specific_energy(position, velocity, mu) - energy_target) / ca.fabs(energy_target),
    }


def orbit_target_residuals(position: Numeric, velocity: Numeric, mu: Numeric, semi_major_axis: Numeric,
                           eccentricity: Numeric, inclination: Numeric, raan: Numeric,
                           argument_of_perigee: Numeric) -> Numeric:
    """Five independent, dimensionless residuals (5x1) that vanish iff the state lies on the target orbit.

    ``[(h - h_target) / |h_target| (3); (e_vec - e_target) . P; (e_vec - e_target) . Q]`` with P, Q the
    target perifocal axes. The Jacobian w.r.t. (r, v) has full rank 5 on the target orbit, including
    e = 0 (any argp defines a valid in-plane basis) and i = 0 or pi.
    """
    terms = orbit_target_residual_terms(position, velocity, mu, semi_major_axis, eccentricity,
                                        inclination, raan, argument_of_perigee)
    return ca.vertcat(terms["angular_momentum"], terms["eccentricity_in_plane"])


def _inclination_residual(position: Numeric, velocity: Numeric, inclination: Numeric) -> Numeric:
    # h_z / |h| - cos i. Its gradient vanishes at i = 0 or pi (cos i is extremal there, and "equatorial"
    # is two conditions, h_x = h_y = 0): use orbit_target_residuals for (near-)equatorial targets.
    h = angular_momentum(position, velocity)
    return h[2] / ca.norm_2(h) - ca.cos(inclination)


def _check_positive(name: str, value: Numeric) -> None:
    if isinstance(value, (int, float)) and not value > 0:
        raise ModelError(f"{name} must be positive, got {value}")


def circular_orbit_residuals(position: Numeric, velocity: Numeric, mu: Numeric, radius: Numeric,
                             inclination: Numeric | None = None) -> Numeric:
    """Residuals of a circular target orbit (3x1, or 4x1 with ``inclination``), dimensionless:

    ``[|r| / R - 1, |v| / v_c - 1, r.v / (R v_c)]`` with v_c = sqrt(mu / R) (radius, speed, zero
    radial velocity), plus ``h_z / |h| - cos(i)`` when ``inclination`` is given (well-posed for
    inclinations away from 0 and pi only -- see :func:`_inclination_residual`).
    """
    _check_positive("circular_orbit_residuals: radius", radius)
    r = as_column_vector(position)
    v = as_column_vector(velocity)
    circular_speed = ca.sqrt(mu / radius)
    residuals = [ca.norm_2(r) / radius - 1, ca.norm_2(v) / circular_speed - 1,
                 ca.dot(r, v) / (radius * circular_speed)]
    if inclination is not None:
        residuals.append(_inclination_residual(r, v, inclination))
    return ca.vertcat(*residuals)


def apsides_residuals(position: Numeric, velocity: Numeric, mu: Numeric, perigee_radius: Numeric,
                      apogee_radius: Numeric, inclination: Numeric | None = None) -> Numeric:
    """Residuals of a target (r_p, r_a) orbit via energy and |h|^2 (2x1, or 3x1 with ``inclination``).

    a = (r_p + r_a) / 2 and p = 2 r_p r_a / (r_p + r_a) give xi_target = -mu / (r_p + r_a) and
    h_target^2 = mu p: residuals ``[(xi - xi_target) / |xi_target|, h.h / h_target^2 - 1]`` -- no
    arccos, no division by e. For r_p = r_a these two equations are degenerate (h^2 is maximal over a
    circle's energy shell, so their gradients become parallel); use :func:`circular_orbit_residuals`.
    """
    _check_positive("apsides_residuals: perigee_radius", perigee_radius)
    if isinstance(perigee_radius, (int, float)) and isinstance(apogee_radius, (int, float)) \
            and apogee_radius < perigee_radius:
        raise ModelError(f"apsides_residuals: apogee_radius {apogee_radius} m is below "
                         f"perigee_radius {perigee_radius} m")
    r = as_column_vector(position)
    v = as_column_vector(velocity)
    radius_sum = perigee_radius + apogee_radius
    energy_scale = mu / radius_sum                       # = |xi_target|
    h2_target = 2 * mu * perigee_radius * apogee_radius / radius_sum
    h = angular_momentum(r, v)
    residuals = [(specific_energy(r, v, mu) + energy_scale) / energy_scale, ca.dot(h, h) / h2_target - 1]
    if inclination is not None:
        residuals.append(_inclination_residual(r, v, inclination))
    return ca.vertcat(*residuals)


# -- launch azimuth ----------------------------------------------------------------------------

def launch_azimuth(inclination: float, latitude: float, descending: bool = False) -> float:
    """Inertial launch azimuth (rad from north toward east, in [0, 2 pi)) into an orbit of ``inclination``.

    Seed 001 eq. (15): ``psi_0 = arcsin(cos i / cos phi_0)`` with phi_0 the (geocentric) launch
    latitude -- the ascending-node (northerly) solution; ``descending=True`` gives pi - psi_0.
    Raises :class:`ModelError` when |cos i| > cos phi_0: an orbit inclined less than the launch
    latitude (or, retrograde, more than 180 deg minus it) cannot be reached by a direct launch.
    """
    ratio = math.cos(inclination) / math.cos(latitude)
    if abs(ratio) > 1 + 1e-12:
        raise ModelError(
            f"launch_azimuth: inclination {math.degrees(inclination):.6g} deg is not reachable from latitude "
            f"{math.degrees(latitude):.6g} deg by a direct launch (need |cos i| <= cos latitude, i.e. "
            f"|latitude| <= i <= 180 deg - |latitude|)")
    azimuth = math.asin(max(-1.0, min(1.0, ratio)))
    if descending:
        azimuth = math.pi - azimuth
    return float(_wrap(azimuth))


def launch_azimuth_rotating(inclination: float, latitude: float, orbit_speed: float,
                            earth_rotation_rate: float = WGS84_ROTATION_RATE,
                            radius: float = WGS84_EQUATORIAL_RADIUS, descending: bool = False) -> float:
    """Earth-relative launch azimuth (rad from north, in [0, 2 pi)) corrected for the Earth's rotation.

    With the inertial azimuth beta_i (:func:`launch_azimuth`) and the equatorial surface speed
    v_eq = w R, ``tan(beta_rot) = (v_orb sin beta_i - v_eq cos phi) / (v_orb cos beta_i)`` (atan2, so the
    quadrant is right): the Earth-relative velocity that, added to the site's eastward velocity
    v_eq cos phi, gives the inertial orbit velocity v_orb along beta_i.
    """
    _check_positive("launch_azimuth_rotating: orbit_speed", orbit_speed)
    inertial = launch_azimuth(inclination, latitude, descending)
    surface_speed = earth_rotation_rate * radius * math.cos(latitude)
    east = orbit_speed * math.sin(inertial) - surface_speed
    north = orbit_speed * math.cos(inertial)
    return float(_wrap(math.atan2(east, north)))
