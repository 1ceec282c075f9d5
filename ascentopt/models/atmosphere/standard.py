"""The U.S. Standard Atmosphere 1976 (NOAA-S/T 76-1562, NASA-TM-X-74335), exact, in numpy.

:func:`us76` evaluates the standard from its own defining equations, -5 km to 1000 km geometric
altitude. It is piecewise (kinks at the layer boundaries) and not meant for the optimizer: it is
what :class:`~.smooth.SmoothUS76` is fitted to and what the tests compare against.

Below 86 km the air is one mixed gas of molar mass M0. Temperature is prescribed as the
*molecular-scale* temperature T_M, linear in *geopotential* altitude H over seven layers
(Table 4 of the standard); pressure follows from hydrostatic balance in each layer, density from
the ideal-gas law with T_M and M0. The kinetic temperature is T = T_M * (M/M0), where the ratio
M/M0 departs from 1 only between 80 and 86 km (Table 8).

Above 86 km the standard prescribes the kinetic temperature as a function of *geometric*
altitude Z in four segments (isothermal, elliptical, linear, exponential approach to
T_inf = 1000 K) and the number densities of N2, O, O2, Ar, He and H from the diffusion
equations. Pressure is then n k T and density sum(n_i M_i) / N_A. Those equations are
integrated once on a 10 m grid (cached on first use) and log pressure and log density are
interpolated linearly on it, which adds less than 1e-6 relative error.

Equation and table numbers are those of NOAA-S/T 76-1562, quoted only where the numbering is
certain.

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
from typing import Any, NamedTuple

import numpy as np

from ...constants import G0, US76_GAMMA, US76_GAS_CONSTANT, US76_SEA_LEVEL_MOLAR_MASS
from ...errors import ModelError

__all__ = [
    "AtmosphereState",
    "SEA_LEVEL_SPEED_OF_SOUND",
    "US76_EARTH_RADIUS",
    "US76_MAX_ALTITUDE",
    "US76_MIN_ALTITUDE",
    "US76_SEA_LEVEL_PRESSURE",
    "US76_SEA_LEVEL_TEMPERATURE",
    "geometric_to_geopotential",
    "kink_altitudes",
    "upper_number_densities",
    "us76",
    "validated_altitudes",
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


def geometric_to_geopotential(altitude_m: Any) -> Any:
    """Geopotential altitude H = r0 Z / (r0 + Z) of geometric altitude Z (eq. 18, r0 = 6356766 m).

    Works on floats, numpy arrays and CasADi expressions.
    """
    return US76_EARTH_RADIUS * altitude_m / (US76_EARTH_RADIUS + altitude_m)


def validated_altitudes(altitude_m: Any) -> np.ndarray:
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
    dict of species number densities (1/m^3). Computed once and cached.
    """
    count = round((_Z12 - _Z7) / _HIGH_ALTITUDE_STEP_KM) + 1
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


def upper_number_densities(altitude_m: Any) -> dict[str, Any]:
    """Number densities (1/m^3) of N2, O, O2, Ar, He, H at 86-1000 km, as a dict of arrays.

    Log-linear interpolation of the cached diffusion-equation solution; H is zero below 150 km.
    """
    altitudes = validated_altitudes(altitude_m)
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


def us76(altitude_m: Any) -> AtmosphereState:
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
    altitudes = validated_altitudes(altitude_m)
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


def kink_altitudes() -> np.ndarray:
    """Geometric altitudes (m) where :func:`us76` has a kink, sorted, with both ends of its range:
    the layer boundaries below 86 km, 80 km where M/M0 starts, the temperature segments above
    86 km and 100 km where the eddy term's molar mass changes."""
    layer_tops = np.append(_LAYER_BASE_GEOPOTENTIAL, _TOP_OF_MIXED_REGION_GEOPOTENTIAL)
    geometric_layer_bounds = US76_EARTH_RADIUS * layer_tops / (US76_EARTH_RADIUS - layer_tops)
    geometric_layer_bounds[-1] = 86_000.0     # the standard's rounding of H = 84 852 m
    upper_bounds = np.array([_Z8, _MOLAR_MASS_SWITCH_KM, _Z9, _Z10, _Z12]) * 1000.0
    return np.unique(np.concatenate(([US76_MIN_ALTITUDE], geometric_layer_bounds,
                                     [80_000.0], upper_bounds)))
