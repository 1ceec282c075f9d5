"""Tests of ascentopt.models.atmosphere (and of ascentopt.nesc.atmospheres, its NASA tables).

Sources of expected numbers (every literal below names one of these):

- "Table I"  : NOAA-S/T 76-1562 (U.S. Standard Atmosphere 1976), Part 4, Table I, tabulated by
               GEOMETRIC altitude; printed to 5-6 significant figures (T to 0.001 K below 86 km,
               0.01 K above; rho above 86 km to 4 figures).
- "Table 4"  : the standard's layer constants below 86 km (base geopotential altitude, lapse
               rate, base temperature, base pressure); used to hand-evaluate eq. 33a/33b where
               a Table I row is not quoted here.
- "Table VIII": the standard's number densities of N2, O, O2, Ar, He, H above 86 km.
- "eq. 50"   : speed of sound C_s = sqrt(gamma R* T_M / M0) of the standard.

Tolerances: 0.1 % relative below 86 km (the table's rounding is 1e-5 .. 1e-4); above 86 km
1 % for pressure, density and number densities (the module reproduces the tables to about
0.1 %; the 1 % leaves room for the integration scheme), 0.01 K for temperature (printed 0.01 K).
"""

from __future__ import annotations

import math
import time

import casadi as ca
import numpy as np
import pytest

from ascentopt.errors import ModelError
from ascentopt.models.atmosphere import (
    ATMOSPHERE_KINDS,
    Atmosphere,
    AtmosphereState,
    ExponentialAtmosphere,
    NoAtmosphere,
    SmoothUS76,
    make_atmosphere,
    smooth_us76_grid,
    upper_number_densities,
    us76,
)
from ascentopt.models.atmosphere import smooth as smooth_module
from ascentopt.models.atmosphere import standard as atm
from ascentopt.nesc.atmospheres import (
    US76_SEA_LEVEL_DENSITY,
    TabulatedUS76,
    us76_table_nodes,
    us76_tabulated,
)

BELOW_86_KM_RTOL = 1e-3
ABOVE_86_KM_RTOL = 1e-2

# The standard's constants used to hand-evaluate expected values (Table 2 / Table 4).
R_STAR = 8314.32        # J/(kmol K), Table 2
M0 = 28.9644            # kg/kmol, Table 2
G0 = 9.80665            # m/s^2, Table 2
R0 = 6356766.0          # m, Table 2
GAMMA = 1.40            # Table 2
BOLTZMANN = 1.380622e-23  # J/K, Table 2


def geopotential(z):
    """H = r0 Z / (r0 + Z), eq. 18 of the standard."""
    return R0 * z / (R0 + z)


def layer_state(z, base_h, lapse, base_t, base_p):
    """Hand evaluation of eq. 33a (lapse != 0) / 33b (isothermal) with Table 4 constants.

    Returns (T_M, p, rho); T_M equals the kinetic temperature below 80 km.
    """
    h = geopotential(z)
    t = base_t + lapse * (h - base_h)
    if lapse == 0.0:
        p = base_p * math.exp(-G0 * M0 * (h - base_h) / (R_STAR * base_t))
    else:
        p = base_p * (base_t / t) ** (G0 * M0 / (R_STAR * lapse))
    return t, p, p * M0 / (R_STAR * t)


# --- reference rows below 86 km ----------------------------------------------------------------
# (geometric altitude m, T K, p Pa, rho kg/m^3)
TABLE_I_BELOW_86_KM = [
    (-5_000.0, 320.676, 1.7776e5, 1.9311),    # NOAA-S/T 76-1562 Table I, geometric -5 km
    (0.0, 288.150, 1.01325e5, 1.2250),        # NOAA-S/T 76-1562 Table I, geometric 0 km
    (5_000.0, 255.676, 5.4048e4, 7.3643e-1),  # NOAA-S/T 76-1562 Table I, geometric 5 km
    (11_000.0, 216.774, 2.2700e4, 3.6480e-1),  # NOAA-S/T 76-1562 Table I, geometric 11 km
    (15_000.0, 216.650, 1.2111e4, 1.9476e-1),  # NOAA-S/T 76-1562 Table I, geometric 15 km
    (20_000.0, 216.650, 5.5293e3, 8.8910e-2),  # NOAA-S/T 76-1562 Table I, geometric 20 km
    (25_000.0, 221.552, 2.5492e3, 4.0084e-2),  # NOAA-S/T 76-1562 Table I, geometric 25 km
    (32_000.0, 228.490, 8.8906e2, 1.3555e-2),  # NOAA-S/T 76-1562 Table I, geometric 32 km
    (40_000.0, 250.350, 2.8714e2, 3.9957e-3),  # NOAA-S/T 76-1562 Table I, geometric 40 km
    (50_000.0, 270.650, 7.9779e1, 1.0269e-3),  # NOAA-S/T 76-1562 Table I, geometric 50 km
    (60_000.0, 247.021, 2.1958e1, 3.0968e-4),  # NOAA-S/T 76-1562 Table I, geometric 60 km
    (70_000.0, 219.585, 5.2209e0, 8.2829e-5),  # NOAA-S/T 76-1562 Table I, geometric 70 km
    (80_000.0, 198.639, 1.0524e0, 1.8458e-5),  # NOAA-S/T 76-1562 Table I, geometric 80 km
    (86_000.0, 186.87, 3.7338e-1, 6.958e-6),   # NOAA-S/T 76-1562 Table I, geometric 86 km
]

# Rows hand-evaluated from Table 4 (base H m, lapse K/m, base T_M K, base p Pa) at altitudes in
# the layers whose Table I row is not quoted above.
TABLE_4_ROWS = [
    (47_000.0, (32_000.0, 2.8e-3, 228.65, 868.0187)),   # Table 4 layer 32-47 km', eq. 33a
    (51_000.0, (47_000.0, 0.0, 270.65, 110.9063)),      # Table 4 layer 47-51 km', eq. 33b
    (71_000.0, (51_000.0, -2.8e-3, 270.65, 66.93887)),  # Table 4 layer 51-71 km', eq. 33a
]

# Speed of sound printed in Table I (m/s).
TABLE_I_SPEED_OF_SOUND = [
    (0.0, 340.294),        # NOAA-S/T 76-1562 Table I, geometric 0 km
    (11_000.0, 295.154),   # NOAA-S/T 76-1562 Table I, geometric 11 km
    (20_000.0, 295.069),   # NOAA-S/T 76-1562 Table I, geometric 20 km
    (50_000.0, 329.799),   # NOAA-S/T 76-1562 Table I, geometric 50 km
    (86_000.0, 274.096),   # NOAA-S/T 76-1562 Table I, geometric 86 km
]

# --- reference rows above 86 km ----------------------------------------------------------------
# Pressure at 500 km from Table VIII number densities: p = k T sum(n_i), T = 999.24 K (Table I).
_N_500KM = 2.592e11 + 1.836e13 + 4.607e9 + 3.445e6 + 3.215e12 + 8.0e10   # Table VIII, 500 km
P_500KM_FROM_TABLE_VIII = BOLTZMANN * 999.24 * _N_500KM

TABLE_I_ABOVE_86_KM = [
    (90_000.0, 186.87, 1.8359e-1, 3.416e-6),     # NOAA-S/T 76-1562 Table I, geometric 90 km
    (100_000.0, 195.08, 3.2011e-2, 5.604e-7),    # NOAA-S/T 76-1562 Table I, geometric 100 km
    (110_000.0, 240.00, 7.1042e-3, 9.708e-8),    # NOAA-S/T 76-1562 Table I, geometric 110 km
    (120_000.0, 360.00, 2.5382e-3, 2.222e-8),    # NOAA-S/T 76-1562 Table I, geometric 120 km
    (150_000.0, 634.39, 4.5422e-4, 2.076e-9),    # NOAA-S/T 76-1562 Table I, geometric 150 km
    (200_000.0, 854.56, 8.4736e-5, 2.541e-10),   # NOAA-S/T 76-1562 Table I, geometric 200 km
    (300_000.0, 976.01, 8.7704e-6, 1.916e-11),   # NOAA-S/T 76-1562 Table I, geometric 300 km
    (500_000.0, 999.24, P_500KM_FROM_TABLE_VIII, 5.215e-13),  # Table I T, rho; p from Table VIII
    (700_000.0, 999.97, 3.1908e-8, 3.070e-14),   # NOAA-S/T 76-1562 Table I, geometric 700 km
    (1_000_000.0, 1000.00, 7.5138e-9, 3.561e-15),  # NOAA-S/T 76-1562 Table I, geometric 1000 km
]

# Number densities, 1/m^3 (NOAA-S/T 76-1562 Table VIII), at geometric altitudes (km).
TABLE_VIII = {
    #       90 km      100 km     120 km     200 km     500 km     1000 km
    "N2": (5.547e19, 9.210e18, 3.726e17, 2.925e15, 2.592e11, 4.626e5),
    "O": (2.443e17, 4.298e17, 9.275e16, 4.050e15, 1.836e13, 9.562e9),
    "O2": (1.479e19, 2.151e18, 4.395e16, 1.918e14, 4.607e9, 1.251e3),
    "Ar": (6.574e17, 9.501e16, 1.366e15, 1.938e12, 3.445e6, 2.188e-2),
    "He": (3.976e14, 1.133e14, 3.888e13, 1.310e13, 3.215e12, 4.850e11),
    "H": (0.0, 0.0, 0.0, 1.630e11, 8.0e10, 4.967e10),
}
TABLE_VIII_ALTITUDES = np.array([90e3, 100e3, 120e3, 200e3, 500e3, 1000e3])


def rel_err(actual, expected):
    return abs(actual / expected - 1.0)


# =============================================================================================
# us76(): reference model
# =============================================================================================

@pytest.mark.parametrize("altitude, temperature, pressure, density", TABLE_I_BELOW_86_KM)
def test_us76_matches_table_i_below_86_km(altitude, temperature, pressure, density):
    state = us76(altitude)
    assert rel_err(state.temperature, temperature) < BELOW_86_KM_RTOL
    assert rel_err(state.pressure, pressure) < BELOW_86_KM_RTOL
    assert rel_err(state.density, density) < BELOW_86_KM_RTOL
    # eq. 50 with the Table I temperature (T_M = T below 80 km; the 86 km row uses M/M0 = 0.999579,
    # Table 8)
    molecular_temperature = temperature / (0.999579 if altitude == 86_000.0 else 1.0)
    expected_sound = math.sqrt(GAMMA * R_STAR * molecular_temperature / M0)
    assert rel_err(state.speed_of_sound, expected_sound) < BELOW_86_KM_RTOL


@pytest.mark.parametrize("altitude, layer", TABLE_4_ROWS)
def test_us76_matches_table_4_layers(altitude, layer):
    temperature, pressure, density = layer_state(altitude, *layer)
    state = us76(altitude)
    assert rel_err(state.temperature, temperature) < 1e-6
    assert rel_err(state.pressure, pressure) < 1e-5
    assert rel_err(state.density, density) < 1e-5
    # eq. 50
    assert rel_err(state.speed_of_sound, math.sqrt(GAMMA * R_STAR * temperature / M0)) < 1e-6


@pytest.mark.parametrize("altitude, speed", TABLE_I_SPEED_OF_SOUND)
def test_us76_speed_of_sound_matches_table_i(altitude, speed):
    # Table I prints 3 decimals: 1e-5 relative covers the rounding.
    assert rel_err(us76(altitude).speed_of_sound, speed) < 1e-5


def test_us76_kinetic_temperature_at_86_km():
    # NOAA-S/T 76-1562 Table I, 86 km: T = 186.87 K (= T_M 186.946 K x M/M0 0.999579, Table 8)
    assert us76(86_000.0).temperature == pytest.approx(186.87, abs=0.005)
    # Just above 86 km the kinetic temperature is the standard's isothermal T7 = 186.8673 K.
    assert us76(86_000.1).temperature == pytest.approx(186.8673, abs=1e-4)
    # M/M0 correction starts at 80 km (Table 8): kinetic T = T_M there.
    assert us76(80_000.0).temperature == pytest.approx(198.639, abs=0.001)  # Table I, 80 km


def test_us76_layer_base_pressures_are_hydrostatically_consistent():
    """The transcribed Table 4 base pressures agree with integrating the layers from 101325 Pa."""
    heights = list(atm._LAYER_BASE_GEOPOTENTIAL) + [84_852.0]
    pressure = 101_325.0   # Table 2, sea-level pressure
    for i in range(len(heights) - 1):
        assert rel_err(atm._LAYER_BASE_PRESSURE[i], pressure) < 2e-6
        base_t, lapse = atm._LAYER_BASE_TEMPERATURE[i], atm._LAYER_LAPSE_RATE[i]
        dh = heights[i + 1] - heights[i]
        if lapse == 0.0:
            pressure *= math.exp(-G0 * M0 * dh / (R_STAR * base_t))
        else:
            pressure *= (base_t / (base_t + lapse * dh)) ** (G0 * M0 / (R_STAR * lapse))
    # NOAA-S/T 76-1562 Table I, geometric 86 km (H = 84.852 km): 3.7338e-1 Pa, printed rounding
    assert rel_err(pressure, 0.37338) < 2e-5


@pytest.mark.parametrize("altitude, temperature, pressure, density", TABLE_I_ABOVE_86_KM)
def test_us76_matches_table_i_above_86_km(altitude, temperature, pressure, density):
    state = us76(altitude)
    assert state.temperature == pytest.approx(temperature, abs=0.01)
    assert rel_err(state.pressure, pressure) < ABOVE_86_KM_RTOL
    assert rel_err(state.density, density) < ABOVE_86_KM_RTOL
    # Not defined by the standard: documented as sqrt(gamma R* T / M0) with kinetic T.
    assert state.speed_of_sound == pytest.approx(math.sqrt(GAMMA * R_STAR * state.temperature / M0))


@pytest.mark.parametrize("species", sorted(TABLE_VIII))
def test_us76_number_densities_match_table_viii(species):
    computed = upper_number_densities(TABLE_VIII_ALTITUDES)[species]
    for altitude, value, expected in zip(TABLE_VIII_ALTITUDES, computed, TABLE_VIII[species]):
        if expected == 0.0:     # H is zero below 150 km (Table VIII leaves it blank)
            assert value == 0.0, altitude
        else:
            assert rel_err(value, expected) < ABOVE_86_KM_RTOL, (species, altitude, value, expected)


def test_us76_is_continuous_at_86_km():
    below, above = us76(86_000.0 - 1e-3), us76(86_000.0 + 1e-3)
    assert rel_err(above.pressure, below.pressure) < 1e-4
    assert rel_err(above.density, below.density) < 1e-4
    assert rel_err(above.temperature, below.temperature) < 1e-5
    # The documented speed-of-sound switch to kinetic T and M0: a 0.02 % step.
    assert rel_err(above.speed_of_sound, below.speed_of_sound) < 5e-4


def test_us76_scalar_gives_floats_and_array_gives_arrays():
    state = us76(11_000.0)
    assert isinstance(state, AtmosphereState)
    assert all(type(value) is float for value in state)
    assert isinstance(us76(np.float64(5e3)).density, float)
    assert isinstance(us76(7).pressure, float)

    altitudes = np.array([[0.0, 11e3, 50e3], [86e3, 300e3, 1e6]])
    vector = us76(altitudes)
    for field in AtmosphereState._fields:
        values = getattr(vector, field)
        assert isinstance(values, np.ndarray) and values.shape == altitudes.shape
        scalars = [getattr(us76(float(z)), field) for z in altitudes.ravel()]
        np.testing.assert_allclose(values.ravel(), scalars, rtol=1e-14)
    assert us76([0.0, 1e3]).density.shape == (2,)


@pytest.mark.parametrize("bad", [1.2e6, -6_000.0, 1_000_000.5, -5_000.1])
def test_us76_rejects_out_of_range_altitude(bad):
    with pytest.raises(ModelError, match=r"outside the valid range \[-5000 m, 1000000 m\]"):
        us76(bad)


def test_us76_error_names_the_value():
    with pytest.raises(ModelError, match=r"altitude 1200000 m is outside"):
        us76(1.2e6)
    with pytest.raises(ModelError, match=r"altitude -7000 m .*2 values are outside"):
        us76(np.array([0.0, -7000.0, 1.1e6]))


def test_us76_rejects_nan():
    with pytest.raises(ModelError, match="NaN"):
        us76(float("nan"))
    with pytest.raises(ModelError, match="NaN"):
        us76(np.array([0.0, np.nan]))
    with pytest.raises(ModelError, match="number"):
        us76("ten km")


def test_us76_accepts_the_range_ends():
    assert math.isfinite(us76(-5_000.0).density)
    assert math.isfinite(us76(1_000_000.0).density)


def test_us76_profiles_are_monotone_in_pressure_and_density():
    z = np.linspace(-5e3, 1e6, 20_001)
    state = us76(z)
    assert np.all(np.diff(state.pressure) < 0)
    assert np.all(np.diff(state.density) < 0)


# =============================================================================================
# SmoothUS76
# =============================================================================================

@pytest.fixture(scope="module")
def smooth():
    return SmoothUS76()


DENSE_GRID = np.arange(0.0, 1_000_000.0 + 1.0, 100.0)   # every 100 m, 0..1000 km


@pytest.mark.parametrize("quantity", ["density", "pressure", "speed_of_sound", "temperature"])
def test_smooth_us76_within_one_percent_on_dense_grid(smooth, quantity):
    reference = getattr(us76(DENSE_GRID), quantity)
    approximation = getattr(smooth, quantity)(DENSE_GRID)
    errors = np.abs(approximation / reference - 1.0)
    worst = int(np.argmax(errors))
    # Worst found when written: density 6.2e-4 (11.1 km), pressure 1.1e-4 (100.1 km),
    # speed of sound 3.1e-4 (11.1 km), temperature 6.1e-4 (11.1 km).
    assert errors[worst] < 1e-2, f"{quantity}: {errors[worst]:.2e} at {DENSE_GRID[worst]} m"
    # Also below sea level (the standard's table starts at -5 km).
    below = np.arange(-5_000.0, 0.0, 100.0)
    assert np.max(np.abs(getattr(smooth, quantity)(below) / getattr(us76(below), quantity) - 1)) < 1e-2


def test_smooth_us76_is_exact_at_sea_level(smooth):
    # NOAA-S/T 76-1562 Table I, 0 km: 1.2250 kg/m^3, 101325 Pa, 340.294 m/s, 288.150 K
    assert smooth.density(0.0) == pytest.approx(1.2250, rel=1e-4)
    assert smooth.pressure(0.0) == pytest.approx(101_325.0, rel=1e-6)
    assert smooth.speed_of_sound(0.0) == pytest.approx(340.294, rel=1e-5)
    assert smooth.temperature(0.0) == pytest.approx(288.15, rel=1e-5)


def _slope_function(model, quantity):
    h = ca.SX.sym("h")
    value = getattr(model, quantity)(h)
    if quantity in ("density", "pressure"):
        value = ca.log(value)
    return ca.Function("slope", [h], [ca.jacobian(value, h)])


def _us76_log_or_value(quantity, z):
    value = getattr(us76(z), quantity)
    return math.log(value) if quantity in ("density", "pressure") else value


KINKS = [atm.US76_EARTH_RADIUS * h / (atm.US76_EARTH_RADIUS - h)   # geometric of Table 4 bases
         for h in (11_000.0, 20_000.0, 32_000.0, 47_000.0, 51_000.0, 71_000.0)] + [86_000.0]


@pytest.mark.parametrize("quantity", ["temperature", "density", "speed_of_sound", "pressure"])
def test_smooth_us76_derivative_is_continuous_across_layer_boundaries(smooth, quantity):
    slope = _slope_function(smooth, quantity)
    for boundary in KINKS + [91e3, 100e3, 110e3, 120e3, 150e3, 300e3]:
        left, right = float(slope(boundary - 0.5)), float(slope(boundary + 0.5))
        near_left, near_right = float(slope(boundary - 0.05)), float(slope(boundary + 0.05))
        # C1: the jump of the jacobian shrinks with the distance (linearly, C2 spline).
        assert abs(near_right - near_left) <= 0.2 * abs(right - left) + 1e-15, boundary
        # At the kinks of us76 (lapse-rate changes below 86 km) the spline's jump over 1 m is
        # much smaller than us76's own jump between its left and right 10 m finite slopes.
        if boundary in KINKS and quantity != "pressure":   # log p has no kink
            true_left = (_us76_log_or_value(quantity, boundary)
                         - _us76_log_or_value(quantity, boundary - 10.0)) / 10.0
            true_right = (_us76_log_or_value(quantity, boundary + 10.0)
                          - _us76_log_or_value(quantity, boundary)) / 10.0
            true_jump = abs(true_right - true_left)
            assert true_jump > 1e-3 * abs(true_left), boundary
            assert abs(right - left) < 0.05 * true_jump, (boundary, right - left, true_jump)


def test_smooth_us76_evaluates_on_sx_and_mx(smooth):
    h = ca.SX.sym("h")
    for quantity in ("density", "pressure", "speed_of_sound", "temperature"):
        expression = getattr(smooth, quantity)(h)
        assert isinstance(expression, ca.SX) and expression.shape == (1, 1)
        function = ca.Function("f", [h], [expression, ca.jacobian(expression, h)])
        for altitude in (-2_000.0, 0.0, 40e3, 1_500e3):
            value, derivative = (float(v) for v in function(altitude))
            assert math.isfinite(value) and math.isfinite(derivative), (quantity, altitude)
    y = ca.MX.sym("y", 3)
    density = ca.Function("rho", [y], [smooth.density(y)])(ca.DM([0.0, 11e3, 20e3]))
    # NOAA-S/T 76-1562 Table I, geometric 0, 11, 20 km: 1.2250, 0.36480, 0.088910 kg/m^3
    np.testing.assert_allclose(np.array(density).ravel(), [1.2250, 0.36480, 0.088910], rtol=2e-3)


def test_smooth_us76_stays_finite_and_decreasing_outside_the_table(smooth):
    above = np.array([1_000e3, 1_100e3, 1_200e3, 1_500e3, 3_000e3])
    density = smooth.density(above)
    assert np.all(np.isfinite(density)) and np.all(density > 0)
    assert np.all(np.diff(density) < 0)
    assert np.all(np.diff(smooth.pressure(above)) < 0)
    assert np.all(np.abs(smooth.temperature(above) - 1000.0) < 1.0)   # T_inf = 1000 K (Table I)
    below = np.array([-10e3, -5e3, -2e3])
    assert np.all(np.isfinite(smooth.density(below))) and np.all(np.diff(smooth.density(below)) < 0)
    # -2 km is inside the fit: NOAA-S/T 76-1562 Table I, geometric -2 km: 1.4782 kg/m^3, 301.154 K
    assert smooth.density(-2_000.0) == pytest.approx(1.4782, rel=1e-3)
    assert smooth.temperature(-2_000.0) == pytest.approx(301.154, rel=1e-3)


def test_smooth_us76_return_types(smooth):
    assert isinstance(smooth.density(1_000.0), float)
    assert isinstance(smooth.temperature(np.float64(1_000.0)), float)
    values = smooth.pressure(np.array([[0.0, 1e3], [2e3, 3e3]]))
    assert isinstance(values, np.ndarray) and values.shape == (2, 2)
    assert isinstance(smooth.density(ca.DM(5e3)), ca.DM)


def test_smooth_us76_grid_is_exposed(smooth):
    grid = smooth.grid
    assert grid[0] == -5_000.0 and grid[-1] == 1_000_000.0
    assert np.all(np.diff(grid) > 0)
    np.testing.assert_array_equal(grid, smooth_us76_grid())
    for kink in KINKS:
        assert np.min(np.abs(grid - kink)) < 1e-6, kink
    grid[0] = 123.0                      # a copy: the model is not affected
    assert smooth.grid[0] == -5_000.0


def test_smooth_us76_builds_fast_and_once():
    smooth_module._smooth_us76_model.cache_clear()
    atm._upper_region_table.cache_clear()
    start = time.perf_counter()
    first = SmoothUS76()
    elapsed = time.perf_counter() - start
    assert elapsed < 1.0, f"building SmoothUS76 took {elapsed:.2f} s"
    start = time.perf_counter()
    second = SmoothUS76()
    assert time.perf_counter() - start < 0.01
    assert first._functions is second._functions


# =============================================================================================
# ExponentialAtmosphere, NoAtmosphere, make_atmosphere
# =============================================================================================

def test_exponential_atmosphere_values():
    model = ExponentialAtmosphere(1.225, 7_200.0)
    assert model.density(0.0) == pytest.approx(1.225)
    assert model.density(7_200.0) == pytest.approx(1.225 / math.e)
    assert model.pressure(14_400.0) == pytest.approx(101_325.0 / math.e ** 2)
    assert model.speed_of_sound(50e3) == pytest.approx(340.294)
    # eq. 50 inverted: 340.294 m/s <-> 288.15 K (NOAA-S/T 76-1562 Table I, sea level)
    assert model.temperature(50e3) == pytest.approx(288.15, rel=1e-5)
    values = model.density(np.array([0.0, 7_200.0]))
    np.testing.assert_allclose(values, [1.225, 1.225 / math.e])
    h = ca.SX.sym("h")
    assert isinstance(model.density(h), ca.SX)
    assert float(ca.Function("f", [h], [model.speed_of_sound(h)])(3.0)) == pytest.approx(340.294)


@pytest.mark.parametrize("kwargs, message", [
    ({"sea_level_density": -1.0, "scale_height": 7_000.0}, r"sea_level_density must be >= 0"),
    ({"sea_level_density": 1.2, "scale_height": 0.0}, r"scale_height must be > 0"),
    ({"sea_level_density": 1.2, "scale_height": -5.0}, r"scale_height must be > 0"),
    ({"sea_level_density": 1.2, "scale_height": float("nan")}, r"scale_height must be finite"),
    ({"sea_level_density": 1.2, "scale_height": 7e3, "sea_level_pressure": -1.0},
     r"sea_level_pressure must be >= 0"),
    ({"sea_level_density": 1.2, "scale_height": 7e3, "speed_of_sound": 0.0},
     r"speed_of_sound must be > 0"),
    ({"sea_level_density": "dense", "scale_height": 7e3}, r"sea_level_density must be a number"),
])
def test_exponential_atmosphere_rejects_bad_parameters(kwargs, message):
    with pytest.raises(ModelError, match=message):
        ExponentialAtmosphere(**kwargs)


def test_exponential_atmosphere_allows_zero_density():
    assert ExponentialAtmosphere(0.0, 7_000.0).density(1e3) == 0.0


def test_no_atmosphere():
    model = NoAtmosphere()
    assert model.density(10e3) == 0.0 and model.pressure(10e3) == 0.0
    assert model.speed_of_sound(10e3) == pytest.approx(340.294)
    np.testing.assert_array_equal(model.density(np.array([0.0, 1e5])), [0.0, 0.0])
    h = ca.SX.sym("h")
    mach = 7_000.0 / model.speed_of_sound(h)
    assert math.isfinite(float(ca.Function("m", [h], [mach])(1e5)))


def test_models_satisfy_the_protocol():
    for model in (SmoothUS76(), ExponentialAtmosphere(1.225, 7_200.0), NoAtmosphere()):
        assert isinstance(model, Atmosphere)


def test_make_atmosphere():
    assert isinstance(make_atmosphere("us76"), SmoothUS76)
    assert isinstance(make_atmosphere("none"), NoAtmosphere)
    model = make_atmosphere("exponential", sea_level_density=1.2, scale_height=8_000.0)
    assert isinstance(model, ExponentialAtmosphere) and model.scale_height == 8_000.0
    assert set(ATMOSPHERE_KINDS) == {"us76", "exponential", "none"}


def test_make_atmosphere_errors():
    with pytest.raises(ModelError, match=r"'isa' is not one of us76, exponential, none"):
        make_atmosphere("isa")
    with pytest.raises(ModelError, match=r"missing parameter\(s\) scale_height"):
        make_atmosphere("exponential", sea_level_density=1.2)
    with pytest.raises(ModelError, match=r"unknown parameter\(s\) scale"):
        make_atmosphere("exponential", sea_level_density=1.2, scale=8e3)
    with pytest.raises(ModelError, match=r"takes no parameters"):
        make_atmosphere("us76", scale_height=7e3)
    with pytest.raises(ModelError, match=r"scale_height must be > 0"):
        make_atmosphere("exponential", sea_level_density=1.2, scale_height=-1.0)


# =============================================================================================
# TabulatedUS76: the standard as a table lookup (five-figure ratios, linear interpolation)
# =============================================================================================

def test_tabulated_us76_default_nodes_every_kilometre_over_the_standard():
    table = TabulatedUS76()
    np.testing.assert_array_equal(table.nodes, np.arange(-5_000.0, 1_000_001.0, 1_000.0))
    np.testing.assert_array_equal(us76_table_nodes(500.0, 0.0, 2_000.0),
                                  [0.0, 500.0, 1_000.0, 1_500.0, 2_000.0])
    assert US76_SEA_LEVEL_DENSITY == 1.2250          # NOAA-S/T 76-1562 Table I, geometric 0 km


# rho/rho0 and rho as printed in NOAA-S/T 76-1562 (U.S. Standard Atmosphere 1976) Table I, geometric
# altitude, rho0 = 1.2250 kg/m^3. The rows are ones whose exact ratio lies well away from a rounding
# tie in the fifth figure (20 km, 7.25795e-2, is a tie to 3e-7 and is left out).
@pytest.mark.parametrize("altitude, ratio, density", [
    (0.0, 1.0000, 1.2250),               # NOAA-S/T 76-1562 Table I, geometric 0 km
    (5_000.0, 6.0117e-1, 7.3643e-1),     # NOAA-S/T 76-1562 Table I, geometric 5 km
    (10_000.0, 3.3756e-1, 4.1351e-1),    # NOAA-S/T 76-1562 Table I, geometric 10 km
    (30_000.0, 1.5029e-2, 1.8410e-2),    # NOAA-S/T 76-1562 Table I, geometric 30 km
    (50_000.0, 8.3827e-4, 1.0269e-3),    # NOAA-S/T 76-1562 Table I, geometric 50 km
    (70_000.0, 6.7615e-5, 8.2829e-5),    # NOAA-S/T 76-1562 Table I, geometric 70 km
])
def test_tabulated_us76_nodes_are_five_figure_density_ratios(altitude, ratio, density):
    """At a node the table holds Table I's five-figure rho/rho0 and gives 1.2250 kg/m^3 times it."""
    # Hand check of the 5 km row (Table 4 troposphere, L = -6.5 K/km', eq. 18 and 33a):
    #   H = r0 Z / (r0 + Z) = 6356766 * 5000 / 6361766 = 4996.070 m'
    #   T = 288.15 - 0.0065 * 4996.070 = 255.6755 K, T / T0 = 0.887300
    #   rho/rho0 = (T / T0) ** (g0 M0 / (R* |L|) - 1) = 0.887300 ** 4.255876 = 0.601166 -> 6.0117e-1
    table = TabulatedUS76()
    assert table.density(altitude) / 1.2250 == pytest.approx(ratio, rel=1e-12)   # the rounded ratio
    # and Table I's density: two five-figure roundings, each within half a unit of the fifth figure
    assert rel_err(table.density(altitude), density) < 1e-4


def test_tabulated_us76_interpolates_linearly_and_over_estimates_between_nodes():
    exact_ratios = TabulatedUS76(digits=None)
    assert exact_ratios.density(3_000.0) == pytest.approx(us76(3_000.0).density, rel=1e-15)
    midpoint = exact_ratios.density(3_500.0)
    assert midpoint == pytest.approx(0.5 * (us76(3_000.0).density + us76(4_000.0).density),
                                     rel=1e-15)
    # linear interpolation of a near-exponential: about (dh/H)^2/8 too dense midway,
    # H = 10.0 km density scale height at 3.5 km -> 1.2e-3; the power law of the layer gives less
    excess = midpoint / us76(3_500.0).density - 1.0
    assert 8e-4 < excess < (1_000.0 / 10_000.0) ** 2 / 8
    h = np.linspace(0.0, 11_000.0, 2_201)
    assert np.all(exact_ratios.density(h) >= us76(h).density * (1 - 1e-15))


def test_tabulated_us76_state_is_consistent():
    table = TabulatedUS76(spacing_m=500.0, sea_level_density=1.2250039)
    h = np.array([[120.0, 7_777.0], [30_250.0, 150_500.0]])
    state, exact = table(h), us76(h)
    assert isinstance(state, AtmosphereState) and state.density.shape == (2, 2)
    np.testing.assert_array_equal(state.temperature, exact.temperature)
    np.testing.assert_array_equal(state.speed_of_sound, exact.speed_of_sound)
    np.testing.assert_allclose(state.pressure / state.density, exact.pressure / exact.density,
                               rtol=1e-14)                       # same gas law
    np.testing.assert_array_equal(state.density, table.density(h))
    assert isinstance(table.density(100.0), float)
    assert isinstance(table.pressure(100.0), float)
    assert table.temperature(100.0) == us76(100.0).temperature
    assert table.speed_of_sound(100.0) == us76(100.0).speed_of_sound
    assert us76_tabulated(100.0, spacing_m=500.0, sea_level_density=1.2250039) == table(100.0)
    assert isinstance(table, Atmosphere)


def test_tabulated_us76_custom_nodes():
    table = TabulatedUS76([0.0, 1_000.0, 1_500.0, 2_000.0])
    # no node at 500 m: the value there is the mean of the 0 and 1 km nodes
    assert table.density(500.0) == pytest.approx(0.5 * (table.density(0.0) + table.density(1_000.0)))
    assert "4 nodes" in repr(table)


@pytest.mark.parametrize("kwargs, message", [
    ({"nodes_m": [0.0]}, "at least two strictly increasing"),
    ({"nodes_m": [0.0, 0.0, 1.0]}, "at least two strictly increasing"),
    ({"nodes_m": [0.0, 2.0e6]}, "outside the valid range"),
    ({"nodes_m": ["a", "b"]}, "nodes must be numbers"),
    ({"digits": 0}, "digits must be an integer"),
    ({"digits": 5.0}, "digits must be an integer"),
    ({"sea_level_density": -1.0}, "sea_level_density must be > 0"),
    ({"sea_level_density": "x"}, "sea_level_density must be a number"),
    ({"spacing_m": 0.0}, "spacing must be > 0"),
])
def test_tabulated_us76_rejects_bad_parameters(kwargs, message):
    with pytest.raises(ModelError, match=message):
        TabulatedUS76(**kwargs)


def test_tabulated_us76_rejects_altitudes_outside_the_table_and_casadi():
    table = TabulatedUS76([0.0, 1_000.0, 2_000.0])
    with pytest.raises(ModelError, match=r"-1 m is outside the table \[0 m, 2000 m\]"):
        table.density(-1.0)
    with pytest.raises(ModelError, match="outside the table"):
        table(np.array([500.0, 2_500.0]))
    with pytest.raises(ModelError, match="NaN"):
        table.density(float("nan"))
    with pytest.raises(ModelError, match="numpy only"):
        table.density(ca.SX.sym("h"))
