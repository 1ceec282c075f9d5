"""Atmosphere models: the U.S. Standard Atmosphere 1976 and two simple stand-ins.

Two layers of code live here:

``us76(altitude_m)``
    The reference: the U.S. Standard Atmosphere 1976 (NOAA-S/T 76-1562, NASA-TM-X-74335),
    evaluated with numpy from the standard's own defining equations, -5 km to 1000 km
    geometric altitude. It is piecewise (kinks at the layer boundaries) and not meant for the
    optimizer; it is what the smooth model is fitted to and what tests compare against.

Model classes (``SmoothUS76``, ``ExponentialAtmosphere``, ``NoAtmosphere``)
    One interface (:class:`Atmosphere`): ``density``, ``pressure``, ``speed_of_sound``,
    ``temperature``, each a function of geometric altitude in metres written with CasADi
    operations, so it accepts a float, a numpy scalar or array, ``casadi.DM``, ``SX`` or ``MX``.
    Floats give floats, numpy arrays give numpy arrays of the same shape, CasADi types give
    CasADi expressions.

The 1976 standard in brief
--------------------------
Below 86 km the air is one mixed gas of molar mass M0. Temperature is prescribed as the
*molecular-scale* temperature T_M, linear in *geopotential* altitude H over seven layers
(Table 4 of the standard); pressure follows from hydrostatic balance in each layer, density from
the ideal-gas law with T_M and M0. The kinetic temperature is T = T_M * (M/M0), where the ratio
M/M0 departs from 1 only between 80 and 86 km (Table 8).

Above 86 km the standard prescribes the kinetic temperature as a function of *geometric*
altitude Z in four segments (isothermal, elliptical, linear, exponential approach to
T_inf = 1000 K) and the number densities of N2, O, O2, Ar, He and H from the diffusion
equations. Pressure is then n k T and density sum(n_i M_i) / N_A.
This module integrates those equations once on a 10 m grid (about 30 ms, cached on first use)
and interpolates log pressure and log density linearly on that grid, which adds less than
1e-6 relative error.

Equation and table numbers are those of NOAA-S/T 76-1562; they are quoted only where the
numbering is certain.

Legend for the equation bodies
------------------------------
Z       geometric altitude                      H       geopotential altitude
r0      effective Earth radius (6356.766 km)    g       gravity g0 (r0 / (r0 + Z))^2
T_M     molecular-scale temperature             T       kinetic temperature
L       lapse rate dT_M/dH of a layer           p, rho  pressure, mass density
R*      universal gas constant (J/(kmol K))     M0      sea-level molar mass (kg/kmol)
n_i     number density of species i (1/m^3)    M_i     molar mass of species i
D_i     molecular diffusion coefficient         K       eddy diffusion coefficient
alpha_i thermal diffusion factor                v_i     vertical transport velocity
k       Boltzmann constant                      N_A     Avogadro constant
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any, NamedTuple, Protocol, runtime_checkable

import casadi as ca
import numpy as np

from ..constants import G0, US76_GAMMA, US76_GAS_CONSTANT, US76_SEA_LEVEL_MOLAR_MASS
from ..errors import ModelError
from .splines import call_spline

__all__ = [
    "ATMOSPHERE_KINDS",
    "Atmosphere",
    "AtmosphereState",
    "ExponentialAtmosphere",
    "NoAtmosphere",
    "SmoothUS76",
    "US76_MAX_ALTITUDE",
    "US76_MIN_ALTITUDE",
    "geometric_to_geopotential",
    "make_atmosphere",
    "smooth_us76_grid",
    "upper_number_densities",
    "us76",
]

# ---------------------------------------------------------------------------------------------
# Constants of the 1976 standard that ascentopt.constants does not carry. Page and table numbers
# refer to NOAA-S/T 76-1562 (U.S. Government Printing Office, Washington D.C., October 1976).
# ---------------------------------------------------------------------------------------------

#: Valid geometric-altitude range of the standard's tables (Table I starts at -5 km), m.
US76_MIN_ALTITUDE = -5_000.0
US76_MAX_ALTITUDE = 1_000_000.0

#: Effective Earth radius used for geopotential altitude and for gravity (eq. 18 / Table 2), m.
US76_EARTH_RADIUS = 6_356_766.0
#: Boltzmann constant, J/K (Table 2).
US76_BOLTZMANN = 1.380622e-23
#: Avogadro constant, 1/kmol (Table 2).
US76_AVOGADRO = 6.022169e26
#: Sea-level standard pressure and temperature (Table 2).
US76_SEA_LEVEL_PRESSURE = 101_325.0   # Pa
US76_SEA_LEVEL_TEMPERATURE = 288.15   # K

_R_STAR = US76_GAS_CONSTANT            # J/(kmol K)
_M0 = US76_SEA_LEVEL_MOLAR_MASS        # kg/kmol
#: g0 M0 / R*, the hydrostatic constant of the mixed region (K/m).
_HYDROSTATIC_CONSTANT = G0 * _M0 / _R_STAR

#: The seven layers below 86 km (Table 4): base geopotential altitude (m), molecular-scale
#: lapse rate (K per geopotential metre), base molecular-scale temperature (K) and the
#: standard's published base pressure (Pa). The top of the last layer, H = 84 852 m, is
#: Z = 86 km.
_LAYER_BASE_GEOPOTENTIAL = np.array([0.0, 11_000.0, 20_000.0, 32_000.0, 47_000.0, 51_000.0, 71_000.0])
_LAYER_LAPSE_RATE = np.array([-6.5e-3, 0.0, 1.0e-3, 2.8e-3, 0.0, -2.8e-3, -2.0e-3])
_LAYER_BASE_TEMPERATURE = np.array([288.15, 216.65, 216.65, 228.65, 270.65, 270.65, 214.65])
_LAYER_BASE_PRESSURE = np.array(
    [1.01325e5, 2.263206e4, 5.474889e3, 8.680187e2, 1.109063e2, 6.693887e1, 3.956420e0]
)
_TOP_OF_MIXED_REGION_GEOPOTENTIAL = 84_852.0   # m, Table 4 (Z = 86 km)

#: Molar-mass ratio M/M0 between 80 and 86 km geometric altitude, every 0.5 km (Table 8);
#: linear interpolation between the entries, as the standard prescribes. It makes the kinetic
#: temperature at 86 km equal to 186.946 K * 0.999579 = 186.87 K.
_MOLAR_MASS_RATIO_ALTITUDE = np.arange(80_000.0, 86_000.0 + 1.0, 500.0)
_MOLAR_MASS_RATIO = np.array(
    [1.000000, 0.999996, 0.999989, 0.999971, 0.999941, 0.999909, 0.999870,
     0.999829, 0.999786, 0.999741, 0.999694, 0.999641, 0.999579]
)

# --- above 86 km: kinetic-temperature segments (Part 1 sec. 1.2.5), geometric altitude in km --
_Z7, _Z8, _Z9, _Z10, _Z11, _Z12 = 86.0, 91.0, 110.0, 120.0, 500.0, 1000.0   # km
_T7 = 186.8673           # K, isothermal 86-91 km
_ELLIPSE_CENTRE_TEMPERATURE = 263.1905   # K, "T_c" of the elliptical segment
_ELLIPSE_AMPLITUDE = -76.3232            # K, "A"
_ELLIPSE_HALF_WIDTH = -19.9429           # km, "a"
_T9 = 240.0              # K at 110 km
_LAPSE_110_120 = 12.0    # K/km, linear segment 110-120 km
_T10 = 360.0             # K at 120 km
_T_INFINITY = 1000.0     # K, exospheric temperature
_LAMBDA = 0.01875        # 1/km, = 12 / (T_inf - T10), exponential segment
_R0_KM = US76_EARTH_RADIUS / 1000.0

# --- above 86 km: species constants (Part 1 sec. 1.2.6-1.2.7 of the standard) -----------------
#: Molar masses, kg/kmol (the standard's Table 3).
_MOLAR_MASS = {"N2": 28.0134, "O": 15.9994, "O2": 31.9988, "Ar": 39.948, "He": 4.0026, "H": 1.00797}
#: Number densities at 86 km, 1/m^3, as given in the text of the standard (Table VIII prints
#: them rounded: 1.130e20, 8.600e16, 3.031e19, 1.351e18, 7.582e14).
_NUMBER_DENSITY_86KM = {"N2": 1.129794e20, "O": 8.6e16, "O2": 3.030898e19, "Ar": 1.351400e18,
                        "He": 7.5817e14}
#: Hydrogen: number density at 500 km (1/m^3) and upward flux (1/(m^2 s)) of the standard.
_HYDROGEN_DENSITY_500KM = 8.0e10
_HYDROGEN_FLUX = 7.2e11
#: Molecular diffusion D_i = a_i / n_background * (T / 273.15)^b_i: a in 1/(m s).
_DIFFUSION_A = {"O": 6.986e20, "O2": 4.863e20, "Ar": 4.487e20, "He": 1.700e21, "H": 3.305e21}
_DIFFUSION_B = {"O": 0.750, "O2": 0.750, "Ar": 0.870, "He": 0.691, "H": 0.500}
#: Thermal diffusion factors alpha_i; zero for the others.
_THERMAL_DIFFUSION = {"O": 0.0, "O2": 0.0, "Ar": 0.0, "He": -0.40, "H": -0.25}
#: Eddy diffusion coefficient below 95 km, m^2/s; it decays to 0 at 115 km.
_EDDY_DIFFUSION_86KM = 1.2e2
#: Vertical-transport terms v_i / (D_i + K) = Q (Z-U)^2 exp(-W (Z-U)^3) + q (u-Z)^2 exp(-w (u-Z)^3)
#: (eq. 37); Z in km, Q, q, W, w in km^-3, U, u in km. The second term exists for
#: atomic oxygen only and only below u = 97 km.
_TRANSPORT = {
    #      Q             U         W             q              u      w
    "O":  (-5.809644e-4, 56.90311, 2.706240e-5, -3.416248e-3, 97.0, 5.008765e-4),
    "O2": (1.366212e-4, 86.0, 8.333333e-5, 0.0, 0.0, 0.0),
    "Ar": (9.434079e-5, 86.0, 8.333333e-5, 0.0, 0.0, 0.0),
    "He": (-2.457369e-4, 86.0, 6.666667e-4, 0.0, 0.0, 0.0),
}

#: Speed of sound at sea level, m/s (Table I), used as the constant of the simple models.
SEA_LEVEL_SPEED_OF_SOUND = 340.294

#: Spacing of the grid the diffusion equations are integrated on, km. 10 m keeps the
#: trapezoidal integration and the linear log-interpolation below 1e-6 relative error.
_HIGH_ALTITUDE_STEP_KM = 0.01


class AtmosphereState(NamedTuple):
    """Atmospheric state at one or more geometric altitudes (SI units).

    ``temperature`` K (kinetic), ``pressure`` Pa, ``density`` kg/m^3, ``speed_of_sound`` m/s.
    Floats for a scalar altitude, numpy arrays of the altitude's shape otherwise.
    """

    temperature: Any
    pressure: Any
    density: Any
    speed_of_sound: Any


def geometric_to_geopotential(altitude_m):
    """Geopotential altitude H = r0 Z / (r0 + Z) of geometric altitude Z (eq. 18, r0 = 6356766 m).

    Works on floats, numpy arrays and CasADi expressions.
    """
    return US76_EARTH_RADIUS * altitude_m / (US76_EARTH_RADIUS + altitude_m)


# =============================================================================================
# Reference model: numpy
# =============================================================================================

def _validated_altitudes(altitude_m) -> np.ndarray:
    """The altitudes as a float array; ModelError for NaN or values outside the standard."""
    try:
        altitudes = np.asarray(altitude_m, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ModelError(
            f"us76: altitude must be a number or an array of numbers, got {altitude_m!r}") from exc
    valid_range = f"[{US76_MIN_ALTITUDE:.10g} m, {US76_MAX_ALTITUDE:.10g} m] (geometric)"
    if np.isnan(altitudes).any():
        raise ModelError(f"us76: altitude is NaN; the valid range is {valid_range}")
    outside = (altitudes < US76_MIN_ALTITUDE) | (altitudes > US76_MAX_ALTITUDE)
    if outside.any():
        bad = altitudes[outside]
        count = f"; {bad.size} values are outside, the first is shown" if bad.size > 1 else ""
        raise ModelError(
            f"us76: altitude {bad[0]:.10g} m is outside the valid range {valid_range}{count}")
    return altitudes


def _mixed_region(altitudes: np.ndarray):
    """T, p, rho, speed of sound for -5 km <= Z <= 86 km (the seven geopotential layers)."""
    geopotential = geometric_to_geopotential(altitudes)
    # Layer index: the last base at or below H; below sea level the first layer extends down.
    layer = np.clip(np.searchsorted(_LAYER_BASE_GEOPOTENTIAL, geopotential, side="right") - 1, 0, 6)
    base_h = _LAYER_BASE_GEOPOTENTIAL[layer]
    lapse = _LAYER_LAPSE_RATE[layer]
    base_t = _LAYER_BASE_TEMPERATURE[layer]
    base_p = _LAYER_BASE_PRESSURE[layer]

    molecular_temperature = base_t + lapse * (geopotential - base_h)
    isothermal = lapse == 0.0
    # Hydrostatic balance within a layer (eqs. 33a/33b); the where() guards divide by L = 0.
    safe_lapse = np.where(isothermal, 1.0, lapse)
    with np.errstate(divide="ignore", invalid="ignore"):
        p_gradient = base_p * (base_t / molecular_temperature) ** (_HYDROSTATIC_CONSTANT / safe_lapse)
    p_isothermal = base_p * np.exp(-_HYDROSTATIC_CONSTANT * (geopotential - base_h) / base_t)
    pressure = np.where(isothermal, p_isothermal, p_gradient)

    density = pressure * _M0 / (_R_STAR * molecular_temperature)          # eq. 42
    speed_of_sound = np.sqrt(US76_GAMMA * _R_STAR * molecular_temperature / _M0)   # eq. 50
    # Kinetic temperature: T = T_M * M/M0, the ratio departing from 1 only above 80 km.
    ratio = np.interp(altitudes, _MOLAR_MASS_RATIO_ALTITUDE, _MOLAR_MASS_RATIO,
                      left=1.0, right=_MOLAR_MASS_RATIO[-1])
    temperature = molecular_temperature * ratio
    return temperature, pressure, density, speed_of_sound


def _upper_temperature(z_km):
    """Kinetic temperature T(Z) above 86 km and its slope dT/dZ (K/km); Z in km.

    86-91 km isothermal, 91-110 km elliptical, 110-120 km linear, above 120 km exponential
    approach to T_inf in the geopotential-like distance xi.
    """
    z_km = np.asarray(z_km, dtype=float)
    temperature = np.empty_like(z_km)
    slope = np.zeros_like(z_km)

    isothermal = z_km <= _Z8
    temperature[isothermal] = _T7

    elliptic = (z_km > _Z8) & (z_km <= _Z9)
    x = (z_km[elliptic] - _Z8) / _ELLIPSE_HALF_WIDTH
    root = np.sqrt(1.0 - x * x)
    temperature[elliptic] = _ELLIPSE_CENTRE_TEMPERATURE + _ELLIPSE_AMPLITUDE * root
    slope[elliptic] = -_ELLIPSE_AMPLITUDE / _ELLIPSE_HALF_WIDTH * x / root

    linear = (z_km > _Z9) & (z_km <= _Z10)
    temperature[linear] = _T9 + _LAPSE_110_120 * (z_km[linear] - _Z9)
    slope[linear] = _LAPSE_110_120

    exospheric = z_km > _Z10
    # xi: geopotential-like distance above 120 km (uses r0 so T(Z) is C1 at 120 km).
    xi = (z_km[exospheric] - _Z10) * (_R0_KM + _Z10) / (_R0_KM + z_km[exospheric])
    decay = np.exp(-_LAMBDA * xi)
    temperature[exospheric] = _T_INFINITY - (_T_INFINITY - _T10) * decay
    slope[exospheric] = (_LAMBDA * (_T_INFINITY - _T10) * decay
                         * ((_R0_KM + _Z10) / (_R0_KM + z_km[exospheric])) ** 2)
    return temperature, slope


def _cumulative_trapezoid(integrand: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Integral of ``integrand`` from x[0] to each x[j] (trapezoidal rule)."""
    out = np.zeros_like(integrand)
    out[1:] = np.cumsum(0.5 * (integrand[1:] + integrand[:-1]) * np.diff(x))
    return out


def _eddy_diffusion(z_km: np.ndarray) -> np.ndarray:
    """Eddy diffusion coefficient K(Z), m^2/s: constant to 95 km, zero from 115 km."""
    eddy = np.zeros_like(z_km)
    eddy[z_km < 95.0] = _EDDY_DIFFUSION_86KM
    decaying = (z_km >= 95.0) & (z_km < 115.0)
    s = (z_km[decaying] - 95.0) ** 2
    eddy[decaying] = _EDDY_DIFFUSION_86KM * np.exp(1.0 - 400.0 / (400.0 - s))
    return eddy


def _transport_term(species: str, z_km: np.ndarray) -> np.ndarray:
    """v_i / (D_i + K) of eq. 37 in 1/m (the table gives it per km)."""
    q_big, u_big, w_big, q_small, u_small, w_small = _TRANSPORT[species]
    term = q_big * (z_km - u_big) ** 2 * np.exp(-w_big * (z_km - u_big) ** 3)
    if q_small != 0.0:
        below = z_km <= u_small
        d = u_small - z_km[below]
        term[below] += q_small * d ** 2 * np.exp(-w_small * d ** 3)
    # The standard applies these terms up to 150 km; above, they are below 1e-9 of the other
    # terms, so they are kept everywhere rather than cut (no artificial kink at 150 km).
    return term / 1000.0


def _cumulative_trapezoid_split(integrand_below, integrand_above, x, x_split):
    """Cumulative trapezoid of an integrand that jumps at the grid point ``x_split``.

    Each interval takes both end values from the side of the jump its midpoint lies on, so the
    step is integrated exactly instead of being smeared over one interval (first-order error).
    """
    midpoint = 0.5 * (x[1:] + x[:-1])
    below = midpoint < x_split
    left = np.where(below, integrand_below[:-1], integrand_above[:-1])
    right = np.where(below, integrand_below[1:], integrand_above[1:])
    out = np.zeros_like(x)
    out[1:] = np.cumsum(0.5 * (left + right) * np.diff(x))
    return out


#: Above this altitude (km) the eddy term uses the molar mass of N2 (for N2, O, O2) or of the
#: N2 + O + O2 mixture (for Ar, He) instead of M0.
_MOLAR_MASS_SWITCH_KM = 100.0


@functools.lru_cache(maxsize=1)
def _upper_region_table():
    """Number densities on a 10 m grid 86-1000 km from the standard's diffusion equations.

    Returns the grid (m), the kinetic temperature (K), log pressure and log density, and the
    dict of species number densities (1/m^3). Computed once (about 30 ms) and cached.
    """
    count = int(round((_Z12 - _Z7) / _HIGH_ALTITUDE_STEP_KM)) + 1
    z_km = np.linspace(_Z7, _Z12, count)
    z_m = z_km * 1000.0
    temperature, slope_per_km = _upper_temperature(z_km)
    slope = slope_per_km / 1000.0                                      # K/m
    gravity = G0 * (US76_EARTH_RADIUS / (US76_EARTH_RADIUS + z_m)) ** 2
    eddy = _eddy_diffusion(z_km)
    log_temperature_ratio = np.log(_T7 / temperature)
    # The mean molar mass M of the hydrostatic (eddy) term is M0 up to 100 km and M(N2) above
    # for N2, O and O2, as the standard prescribes; it jumps at 100 km, so each integral is
    # split there.
    def integrate(integrand_of_molar_mass, molar_mass_above):
        return _cumulative_trapezoid_split(integrand_of_molar_mass(_M0),
                                           integrand_of_molar_mass(molar_mass_above),
                                           z_km, _MOLAR_MASS_SWITCH_KM) * 1000.0   # km -> m

    # N2: hydrostatic with that mean molar mass.
    log_n = {"N2": math.log(_NUMBER_DENSITY_86KM["N2"]) + log_temperature_ratio
             - integrate(lambda molar_mass: molar_mass * gravity / (_R_STAR * temperature),
                         _MOLAR_MASS["N2"])}
    number_density = {"N2": np.exp(log_n["N2"])}

    for species in ("O", "O2", "Ar", "He"):
        # Background for the molecular diffusion coefficient: N2 for O and O2; N2 + O + O2 for
        # Ar and He.
        background = number_density["N2"].copy()
        molar_mass_above = _MOLAR_MASS["N2"]
        if species in ("Ar", "He"):
            background = background + number_density["O"] + number_density["O2"]
            # Above 100 km the mean molar mass of the eddy term is that of the N2 + O + O2
            # mixture already computed; reproduces Table VIII Ar and He to 0.02 %, where M(N2)
            # would leave them 0.35 % and 0.08 % low.
            molar_mass_above = (sum(number_density[s] * _MOLAR_MASS[s] for s in ("N2", "O", "O2"))
                                / background)
        diffusion = (_DIFFUSION_A[species] / background
                     * (temperature / 273.15) ** _DIFFUSION_B[species])
        transport = _transport_term(species, z_km)

        def integrand(molar_mass, species=species, diffusion=diffusion, transport=transport):
            # eq. 36: f_i = g/(R*T) * D/(D+K) * (M_i + M K/D + alpha_i R* (dT/dZ) / g)
            f_i = (gravity / (_R_STAR * temperature) * diffusion / (diffusion + eddy)
                   * (_MOLAR_MASS[species] + molar_mass * eddy / diffusion
                      + _THERMAL_DIFFUSION[species] * _R_STAR * slope / gravity))
            return f_i + transport

        log_n[species] = (math.log(_NUMBER_DENSITY_86KM[species]) + log_temperature_ratio
                          - integrate(integrand, molar_mass_above))
        number_density[species] = np.exp(log_n[species])

    # H: zero below 150 km; from 150 to 500 km, diffusion with a constant upward flux phi,
    # anchored at 500 km:
    #   n_H(Z) = [n_H(500) + int_Z^500 (phi/D_H) (T/T500)^(1+alpha) e^tau dZ] (T500/T)^(1+alpha) e^-tau
    #   tau(Z) = int_500^Z g M_H / (R* T) dZ
    # Above 500 km the standard drops the flux term (diffusive equilibrium): this reproduces
    # Table VIII hydrogen at 600-1000 km to 0.02 %, keeping the flux would leave it 0.3 % low.
    hydrogen = np.zeros_like(z_km)
    upper = z_km >= 150.0
    zu, tu, gu = z_m[upper], temperature[upper], gravity[upper]
    background = sum(number_density[s][upper] for s in ("N2", "O", "O2", "Ar", "He"))
    diffusion = _DIFFUSION_A["H"] / background * (tu / 273.15) ** _DIFFUSION_B["H"]
    anchor = int(np.argmin(np.abs(z_km[upper] - _Z11)))
    t500 = tu[anchor]
    exponent = 1.0 + _THERMAL_DIFFUSION["H"]
    tau = _cumulative_trapezoid(gu * _MOLAR_MASS["H"] / (_R_STAR * tu), zu)
    tau -= tau[anchor]
    flux_integral = _cumulative_trapezoid(
        _HYDROGEN_FLUX / diffusion * (tu / t500) ** exponent * np.exp(tau), zu)
    flux_integral -= flux_integral[anchor]          # = -int_Z^500 below 500 km
    flux_integral[anchor:] = 0.0
    hydrogen[upper] = ((_HYDROGEN_DENSITY_500KM - flux_integral)
                       * (t500 / tu) ** exponent * np.exp(-tau))
    number_density["H"] = hydrogen

    total = sum(number_density.values())
    pressure = total * US76_BOLTZMANN * temperature                       # p = n k T
    density = sum(number_density[s] * _MOLAR_MASS[s] for s in number_density) / US76_AVOGADRO
    return z_m, temperature, np.log(pressure), np.log(density), number_density


def _upper_region(altitudes: np.ndarray):
    """T, p, rho, speed of sound for 86 km < Z <= 1000 km."""
    z_m, _, log_pressure, log_density, _ = _upper_region_table()
    temperature, _ = _upper_temperature(altitudes / 1000.0)
    pressure = np.exp(np.interp(altitudes, z_m, log_pressure))
    density = np.exp(np.interp(altitudes, z_m, log_density))
    # Not defined by the standard above 86 km (the continuum assumption fails): computed from
    # the kinetic temperature with gamma = 1.4 and M0, as the optimizer needs a finite Mach number.
    speed_of_sound = np.sqrt(US76_GAMMA * _R_STAR * temperature / _M0)
    return temperature, pressure, density, speed_of_sound


def upper_number_densities(altitude_m):
    """Number densities (1/m^3) of N2, O, O2, Ar, He, H at 86-1000 km, as a dict of arrays.

    Log-linear interpolation of the cached diffusion-equation solution; H is zero below 150 km.
    """
    altitudes = _validated_altitudes(altitude_m)
    if (altitudes < _Z7 * 1000.0).any():
        raise ModelError("us76: number densities are defined from 86 km to 1000 km only")
    z_m, _, _, _, number_density = _upper_region_table()
    result = {}
    for species, values in number_density.items():
        positive = values > 0.0
        log_values = np.log(np.where(positive, values, 1.0))
        interpolated = np.exp(np.interp(altitudes, z_m, log_values))
        if species == "H":
            interpolated = np.where(altitudes >= 150_000.0, interpolated, 0.0)
        result[species] = interpolated if interpolated.ndim else float(interpolated)
    return result


def us76(altitude_m) -> AtmosphereState:
    """U.S. Standard Atmosphere 1976 at geometric altitude(s) ``altitude_m`` (m).

    Valid from -5 km to 1000 km; NaN or values outside raise :class:`ModelError`. Scalar in,
    floats out; array in, arrays of the same shape out.

    - -5 to 86 km: the seven geopotential layers of Table 4 with the standard's base pressures;
      temperature is the kinetic temperature T_M * M/M0 (Table 8 ratio above 80 km); speed of
      sound sqrt(gamma R* T_M / M0) as in the standard.
    - 86 to 1000 km: kinetic temperature from the four segments (exact), pressure and density from the
      species number densities of the diffusion equations (cached 10 m grid, log-linear
      interpolation). The two regions meet at 86 km to 1e-5 relative in pressure and density.
    - Speed of sound above 86 km is NOT defined by the standard; the value returned is
      sqrt(gamma R* T / M0) with the kinetic temperature, gamma = 1.4 and M0 = 28.9644.
    """
    altitudes = _validated_altitudes(altitude_m)
    flat = altitudes.reshape(-1)
    outputs = [np.empty_like(flat) for _ in range(4)]
    lower = flat <= _Z7 * 1000.0
    for mask, region in ((lower, _mixed_region), (~lower, _upper_region)):
        if mask.any():
            for out, values in zip(outputs, region(flat[mask])):
                out[mask] = values
    if altitudes.ndim == 0:
        return AtmosphereState(*(float(out[0]) for out in outputs))
    return AtmosphereState(*(out.reshape(altitudes.shape) for out in outputs))


# =============================================================================================
# Model classes: CasADi
# =============================================================================================

@runtime_checkable
class Atmosphere(Protocol):
    """What the dynamics need from an atmosphere; all take geometric altitude in metres."""

    def density(self, altitude): ...          # kg/m^3

    def pressure(self, altitude): ...         # Pa

    def speed_of_sound(self, altitude): ...   # m/s

    def temperature(self, altitude): ...      # K


_CASADI_TYPES = (ca.SX, ca.MX, ca.DM)


def air_properties(atmosphere, altitude):
    """(density, pressure, speed of sound) of ``atmosphere`` at ``altitude``: what the dynamics
    need at one point, from the model's own ``air_properties`` when it has one (SmoothUS76
    evaluates one spline for all three), else from its three methods."""
    combined = getattr(atmosphere, "air_properties", None)
    if combined is not None:
        return combined(altitude)
    return atmosphere.density(altitude), atmosphere.pressure(altitude), atmosphere.speed_of_sound(altitude)


def _apply(expression, altitude):
    """Evaluate ``expression(h)`` (CasADi ops, elementwise) on any supported altitude type.

    CasADi input passes straight through; a scalar gives a float; a numpy array is evaluated
    as a DM column and returned as a numpy array of the same shape.
    """
    if isinstance(altitude, _CASADI_TYPES):
        return expression(altitude)
    values = np.asarray(altitude, dtype=float)
    if values.ndim == 0:
        return float(expression(float(values)))
    result = expression(ca.DM(values.reshape(-1, 1)))
    return np.asarray(ca.DM(result), dtype=float).reshape(values.shape)


# --- SmoothUS76 ------------------------------------------------------------------------------

def _grid_breakpoints() -> np.ndarray:
    """Geometric altitudes (m) where the fitting grid must have a knot: the kinks of us76()
    (layer boundaries, 80 km where M/M0 starts, 100 km where the N2 equation changes molar mass)
    and the ends of the grid-spacing bands."""
    layer_tops = np.append(_LAYER_BASE_GEOPOTENTIAL, _TOP_OF_MIXED_REGION_GEOPOTENTIAL)
    geometric_layer_bounds = US76_EARTH_RADIUS * layer_tops / (US76_EARTH_RADIUS - layer_tops)
    geometric_layer_bounds[-1] = 86_000.0     # the standard's rounding of H = 84 852 m
    upper_bounds = np.array([_Z8, 100.0, _Z9, _Z10, 150.0, 300.0, _Z12]) * 1000.0
    return np.unique(np.concatenate(([US76_MIN_ALTITUDE], geometric_layer_bounds,
                                     [80_000.0], upper_bounds)))


#: Target knot spacing between breakpoints, m, by altitude band: fine where the temperature
#: profile has kinks (below 150 km), coarse in the smooth thermosphere.
_GRID_SPACING = ((150_000.0, 250.0), (300_000.0, 1_000.0), (US76_MAX_ALTITUDE, 5_000.0))


def smooth_us76_grid() -> np.ndarray:
    """The geometric altitudes (m) SmoothUS76 is fitted on: -5 km to 1000 km, with a knot on
    every layer boundary; 250 m spacing to 150 km, 1 km to 300 km, 5 km to 1000 km."""
    return _smooth_us76_model()["grid"].copy()


def _build_grid() -> np.ndarray:
    breakpoints = _grid_breakpoints()
    pieces = []
    for start, stop in zip(breakpoints[:-1], breakpoints[1:]):
        spacing = next(step for top, step in _GRID_SPACING if stop <= top)
        intervals = max(1, int(math.ceil((stop - start) / spacing - 1e-9)))
        pieces.append(np.linspace(start, stop, intervals + 1)[:-1])
    pieces.append([breakpoints[-1]])
    return np.concatenate(pieces)


#: the quantities SmoothUS76 interpolates, in the order of its one spline's outputs
_SMOOTH_US76_QUANTITIES = ("log_density", "log_pressure", "temperature", "speed_of_sound")


@functools.lru_cache(maxsize=1)
def _smooth_us76_model():
    """Build the CasADi functions of SmoothUS76 once (module-level cache): *one* four-output
    B-spline of all four quantities (``"spline"``, continued beyond the grid by
    :func:`_continued` with ``"ends"``), and a function per quantity. One spline call per
    collocation point instead of three (:meth:`SmoothUS76.air_properties`): CasADi
    differentiates a call direction by direction, so every call costs again in each Jacobian
    and Hessian evaluation (``benchmarks/solve_times.py``)."""
    grid = _build_grid()
    state = us76(grid)
    fitted = {
        "log_density": np.log(state.density),
        "log_pressure": np.log(state.pressure),
        "temperature": state.temperature,
        "speed_of_sound": state.speed_of_sound,
    }
    # CasADi layout: for each grid point the outputs in a row
    data = np.column_stack([fitted[name] for name in _SMOOTH_US76_QUANTITIES]).reshape(-1)
    spline = ca.interpolant("us76_bspline", "bspline", [grid], data)
    h = ca.SX.sym("altitude")
    slopes = ca.Function("slopes", [h], [ca.jacobian(spline(h), h)])
    inside = 1e-6   # m: evaluate the end slopes just inside the grid
    low, high = grid[0], grid[-1]
    high_slopes = np.asarray(slopes(high - inside), float).ravel()
    # Must keep decreasing above 1000 km whatever the end slope of the fit.
    high_slopes[0] = min(high_slopes[0], -1e-6)
    ends = {"low": low, "high": high,
            "low_values": np.asarray(spline(low), float).ravel(),
            "high_values": np.asarray(spline(high), float).ravel(),
            "low_slopes": np.asarray(slopes(low + inside), float).ravel(), "high_slopes": high_slopes}
    expressions = _continued(spline(h), h, ends)
    functions = {name: ca.Function(f"us76_{name}", [h], [expression])
                 for name, expression in zip(_SMOOTH_US76_QUANTITIES, expressions)}
    functions["spline"] = spline
    functions["ends"] = ends
    functions["grid"] = grid
    return functions


def _continued(values, h, ends) -> list:
    """The spline outputs ``values`` at altitude ``h``, continued linearly beyond the grid.
    casadi's B-spline is zero outside its grid, so continue it with the end values and slopes:
    C1 at the grid ends, finite and monotone for optimizer iterates beyond them."""
    low, high = ends["low"], ends["high"]
    return [ca.if_else(h > high, ends["high_values"][i] + ends["high_slopes"][i] * (h - high),
                       ca.if_else(h < low, ends["low_values"][i] + ends["low_slopes"][i] * (h - low),
                                  values[i]))
            for i in range(len(_SMOOTH_US76_QUANTITIES))]


def _call(function: ca.Function, altitude):
    """Call a scalar CasADi function elementwise on any altitude type (see ``_apply``)."""
    def elementwise(h):
        if h.numel() == 1:
            return function(h)
        # A function of a scalar maps over the columns of a row argument.
        row = function(ca.reshape(h, 1, h.numel()))
        return ca.reshape(row, h.shape[0], h.shape[1])
    if isinstance(altitude, _CASADI_TYPES):
        return elementwise(altitude)
    # _apply hands over a float or a DM column; both become DM.
    return _apply(lambda h: elementwise(ca.DM(h)), altitude)


def _exp(value):
    """exp() that keeps the type: CasADi, numpy array or float."""
    if isinstance(value, _CASADI_TYPES):
        return ca.exp(value)
    if isinstance(value, np.ndarray):
        return np.exp(value)
    return math.exp(value)


class SmoothUS76:
    """C2 approximation of :func:`us76` for the optimizer (cubic B-splines, ``casadi.interpolant``).

    Interpolates log density, log pressure, kinetic temperature and speed of sound of us76() on
    :func:`smooth_us76_grid` (a knot on every layer boundary). Worst relative error against
    us76() on a 100 m grid from 0 to 1000 km: density 0.062 % and temperature 0.061 % (both at
    11.1 km, where the spline rounds the tropopause kink), speed of sound 0.031 % (11.1 km),
    pressure 0.011 % (100.1 km); the tests hold it to 1 %.

    Outside the grid (-5 km .. 1000 km) each quantity continues linearly from the end value and
    slope (log density keeps decreasing above 1000 km), so iterates at -10 km or 1500 km stay
    finite and C1. The splines are built once per process (about 20 ms on top of the us76 table)
    and shared by all instances.
    """

    kind = "us76"

    def __init__(self):
        self._functions = _smooth_us76_model()

    @property
    def grid(self) -> np.ndarray:
        """Geometric altitudes (m) the splines interpolate us76() at."""
        return self._functions["grid"].copy()

    def density(self, altitude):
        """Mass density, kg/m^3."""
        return _exp(_call(self._functions["log_density"], altitude))

    def pressure(self, altitude):
        """Pressure, Pa."""
        return _exp(_call(self._functions["log_pressure"], altitude))

    def speed_of_sound(self, altitude):
        """Speed of sound, m/s (above 86 km: from kinetic temperature, gamma = 1.4, M0)."""
        return _call(self._functions["speed_of_sound"], altitude)

    def air_properties(self, altitude):
        """(density, pressure, speed of sound) from one spline evaluation (see :func:`air_properties`)."""
        if not isinstance(altitude, (ca.SX, ca.MX)) or altitude.numel() != 1:
            return self.density(altitude), self.pressure(altitude), self.speed_of_sound(altitude)
        values = call_spline(self._functions["spline"], altitude)
        log_density, log_pressure, _, speed_of_sound = _continued(values, altitude, self._functions["ends"])
        return ca.exp(log_density), ca.exp(log_pressure), speed_of_sound

    def temperature(self, altitude):
        """Kinetic temperature, K."""
        return _call(self._functions["temperature"], altitude)

    def __repr__(self) -> str:
        return f"SmoothUS76(grid of {self._functions['grid'].size} altitudes, -5 km to 1000 km)"


# --- simple models ---------------------------------------------------------------------------

def _isothermal_temperature(speed_of_sound: float) -> float:
    """Temperature of air (gamma = 1.4, M0) whose speed of sound is ``speed_of_sound``."""
    return speed_of_sound ** 2 * _M0 / (US76_GAMMA * _R_STAR)


def _require(condition: bool, message: str) -> None:
    if not condition:
        raise ModelError(message)


@dataclass(frozen=True, init=False)
class ExponentialAtmosphere:
    """Isothermal exponential atmosphere: rho = rho0 exp(-h/H), p = p0 exp(-h/H).

    Constant speed of sound; the temperature returned is the one consistent with that speed of
    sound (gamma = 1.4, M0), 288.15 K for the default 340.294 m/s. No altitude limits.
    """

    sea_level_density: float
    scale_height: float
    sea_level_pressure: float = US76_SEA_LEVEL_PRESSURE
    speed_of_sound_value: float = SEA_LEVEL_SPEED_OF_SOUND

    kind = "exponential"

    def __init__(self, sea_level_density, scale_height, sea_level_pressure=US76_SEA_LEVEL_PRESSURE,
                 speed_of_sound=SEA_LEVEL_SPEED_OF_SOUND):
        values = {}
        for name, value in (("sea_level_density", sea_level_density), ("scale_height", scale_height),
                            ("sea_level_pressure", sea_level_pressure),
                            ("speed_of_sound", speed_of_sound)):
            try:
                values[name] = float(value)
            except (TypeError, ValueError) as exc:
                raise ModelError(
                    f"exponential atmosphere: {name} must be a number, got {value!r}") from exc
            _require(math.isfinite(values[name]),
                     f"exponential atmosphere: {name} must be finite, got {value!r}")
        _require(values["sea_level_density"] >= 0.0,
                 "exponential atmosphere: sea_level_density must be >= 0 kg/m^3, "
                 f"got {sea_level_density!r}")
        _require(values["scale_height"] > 0.0,
                 f"exponential atmosphere: scale_height must be > 0 m, got {scale_height!r}")
        _require(values["sea_level_pressure"] >= 0.0,
                 "exponential atmosphere: sea_level_pressure must be >= 0 Pa, "
                 f"got {sea_level_pressure!r}")
        _require(values["speed_of_sound"] > 0.0,
                 f"exponential atmosphere: speed_of_sound must be > 0 m/s, got {speed_of_sound!r}")
        object.__setattr__(self, "sea_level_density", values["sea_level_density"])
        object.__setattr__(self, "scale_height", values["scale_height"])
        object.__setattr__(self, "sea_level_pressure", values["sea_level_pressure"])
        object.__setattr__(self, "speed_of_sound_value", values["speed_of_sound"])

    def density(self, altitude):
        """rho0 exp(-h/H), kg/m^3."""
        return _apply(lambda h: self.sea_level_density * ca.exp(-h / self.scale_height), altitude)

    def pressure(self, altitude):
        """p0 exp(-h/H), Pa."""
        return _apply(lambda h: self.sea_level_pressure * ca.exp(-h / self.scale_height), altitude)

    def speed_of_sound(self, altitude):
        """Constant, m/s."""
        return _apply(lambda h: self.speed_of_sound_value + 0.0 * h, altitude)

    def temperature(self, altitude):
        """Constant, consistent with the speed of sound, K."""
        temperature = _isothermal_temperature(self.speed_of_sound_value)
        return _apply(lambda h: temperature + 0.0 * h, altitude)


@dataclass(frozen=True)
class NoAtmosphere:
    """Vacuum: zero density and pressure; speed of sound 340.294 m/s and 288.15 K so that a
    Mach number (and anything divided by the speed of sound) stays finite."""

    kind = "none"

    def density(self, altitude):
        return _apply(lambda h: 0.0 * h, altitude)

    def pressure(self, altitude):
        return _apply(lambda h: 0.0 * h, altitude)

    def speed_of_sound(self, altitude):
        return _apply(lambda h: SEA_LEVEL_SPEED_OF_SOUND + 0.0 * h, altitude)

    def temperature(self, altitude):
        temperature = _isothermal_temperature(SEA_LEVEL_SPEED_OF_SOUND)
        return _apply(lambda h: temperature + 0.0 * h, altitude)


ATMOSPHERE_KINDS = ("us76", "exponential", "none")


def make_atmosphere(kind: str, **params) -> Atmosphere:
    """An atmosphere model by name: ``"us76"`` (SmoothUS76, no parameters), ``"exponential"``
    (ExponentialAtmosphere: sea_level_density, scale_height, optional sea_level_pressure,
    speed_of_sound) or ``"none"`` (NoAtmosphere). ModelError for anything else."""
    if kind not in ATMOSPHERE_KINDS:
        raise ModelError(f"atmosphere kind {kind!r} is not one of {', '.join(ATMOSPHERE_KINDS)}")
    if kind == "exponential":
        allowed = ("sea_level_density", "scale_height", "sea_level_pressure", "speed_of_sound")
        unknown = sorted(set(params) - set(allowed))
        if unknown:
            raise ModelError(f"exponential atmosphere: unknown parameter(s) {', '.join(unknown)}; "
                             f"allowed: {', '.join(allowed)}")
        missing = [name for name in allowed[:2] if name not in params]
        if missing:
            raise ModelError(f"exponential atmosphere: missing parameter(s) {', '.join(missing)}")
        return ExponentialAtmosphere(**params)
    if params:
        raise ModelError(
            f"atmosphere kind {kind!r} takes no parameters, got {', '.join(sorted(params))}")
    return SmoothUS76() if kind == "us76" else NoAtmosphere()
