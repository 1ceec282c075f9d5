"""Aerodynamic coefficient models and the body-axis force/moment helpers (thesis 2.4)."""

import importlib.util
import math
from pathlib import Path

import casadi
import numpy as np
import pytest

from ascentopt.errors import ModelError
from ascentopt.models.aero import (
    CSV_COLUMNS,
    GENERIC_REFERENCE_AREA,
    GENERIC_REFERENCE_LENGTH,
    AeroTable,
    ConstantDrag,
    NoAero,
    aerodynamic_angles,
    aerodynamic_forces_body,
    aerodynamic_moments_body,
    generic_slender_launcher,
    make_aero,
)

REPO = Path(__file__).resolve().parents[2]
SHIPPED_CSV = REPO / "ascentopt" / "data" / "generic_slender_launcher.csv"


def load_generator():
    spec = importlib.util.spec_from_file_location(
        "make_generic_aero_table", REPO / "tools" / "make_generic_aero_table.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def table():
    return generic_slender_launcher()


@pytest.fixture(scope="module")
def generator():
    return load_generator()


def parse_csv(text):
    lines = text.strip().splitlines()
    return lines[0].split(","), [[float(c) for c in line.split(",")] for line in lines[1:]]


# --------------------------------------------------------------------------- table --

def test_generic_table_loads_with_its_grid_and_geometry(table, generator):
    assert np.array_equal(table.mach, generator.MACH_GRID)
    assert np.allclose(np.degrees(table.alpha), generator.ALPHA_GRID_DEG)
    shape = (len(generator.MACH_GRID), len(generator.ALPHA_GRID_DEG))
    for array in (table.axial_power_on, table.axial_power_off, table.normal,
                  table.pitching_moment):
        assert array.shape == shape
    assert table.reference_area == pytest.approx(math.pi * 0.6 ** 2)
    assert table.reference_area == GENERIC_REFERENCE_AREA
    assert table.reference_length == GENERIC_REFERENCE_LENGTH == 1.2
    assert table.moment_reference_station == 0.0


def test_generic_table_scales_to_other_reference_values():
    scaled = generic_slender_launcher(reference_area=4.0, reference_length=2.0)
    assert (scaled.reference_area, scaled.reference_length) == (4.0, 2.0)
    assert scaled.coefficients(2.0, 0.1) == pytest.approx(generic_slender_launcher()
                                                          .coefficients(2.0, 0.1))


def test_shipped_csv_equals_generator_output(generator):
    """The shipped table is exactly what tools/make_generic_aero_table.py produces (grid
    and header identical; values equal to the printed 6 decimals)."""
    shipped_header, shipped = parse_csv(SHIPPED_CSV.read_text())
    fresh_header, fresh = parse_csv(generator.render_csv())
    assert shipped_header == fresh_header == list(CSV_COLUMNS)
    assert len(shipped) == len(fresh)
    for old, new in zip(shipped, fresh):
        assert old[:2] == new[:2]
        assert np.allclose(old[2:], new[2:], rtol=0.0, atol=1.01e-6), (old, new)


def test_interpolant_reproduces_every_grid_value(table):
    _, rows = parse_csv(SHIPPED_CSV.read_text())
    for mach, alpha_deg, axial_on, axial_off, normal, moment in rows:
        alpha = math.radians(alpha_deg)
        on = table.coefficients(mach, alpha, thrusting=True)
        off = table.coefficients(mach, alpha, thrusting=False)
        assert on == pytest.approx((axial_on, normal, moment), abs=1e-9)
        assert off[0] == pytest.approx(axial_off, abs=1e-9)


def test_normal_force_and_moment_vanish_at_zero_alpha(table):
    for mach in np.linspace(-1.0, 15.0, 33):
        axial, normal, moment = table.coefficients(float(mach), 0.0, thrusting=False)
        # Parity comes from fitting the spline to data mirrored to negative alpha (an even/odd
        # interpolant on a symmetric grid), not from a second evaluation at -alpha, which would
        # cost 20% more derivative work at every collocation point; what is left is rounding.
        assert abs(normal) < 1e-12 and abs(moment) < 1e-12
        assert axial > 0.0


def test_coefficients_are_symmetric_in_alpha(table):
    rng = np.random.default_rng(1)
    for mach, alpha in zip(rng.uniform(0, 12, 40), rng.uniform(0, math.pi, 40)):
        a_pos, n_pos, m_pos = table.coefficients(mach, alpha, True)
        a_neg, n_neg, m_neg = table.coefficients(mach, -alpha, True)
        assert a_neg == pytest.approx(a_pos, abs=1e-12)
        assert n_neg == pytest.approx(-n_pos, abs=1e-12)
        assert m_neg == pytest.approx(-m_pos, abs=1e-12)


def test_power_on_axial_force_is_lower_and_blends(table):
    mach = np.linspace(0.0, 10.0, 41)
    on = table.coefficients(mach, 0.05, True)[0]
    off = table.coefficients(mach, 0.05, False)[0]
    assert np.all(on < off)
    half = table.coefficients(mach, 0.05, 0.5)[0]
    assert np.allclose(half, 0.5 * (on + off))
    with pytest.raises(ModelError, match="thrusting"):
        table.coefficients(1.0, 0.1, 2.0)


def test_numpy_arrays_broadcast(table):
    mach = np.array([0.3, 1.0, 2.5, 7.0])
    alpha = np.radians([0.0, 3.0, 9.0, 18.0])
    axial, normal, moment = table.coefficients(mach, alpha, False)
    assert axial.shape == normal.shape == moment.shape == (4,)
    for i in range(4):
        assert (axial[i], normal[i], moment[i]) == pytest.approx(
            table.coefficients(float(mach[i]), float(alpha[i]), False))
    grid_a, grid_n, _ = table.coefficients(mach[:, None], alpha[None, :], True)
    assert grid_a.shape == grid_n.shape == (4, 4)


def test_evaluates_on_sx_and_mx(table):
    mach_sx, alpha_sx = casadi.SX.sym("mach"), casadi.SX.sym("alpha")
    expressions = table.coefficients(mach_sx, alpha_sx, True)
    assert all(isinstance(e, casadi.SX) for e in expressions)
    function = casadi.Function("f", [mach_sx, alpha_sx], list(expressions))
    assert [float(v) for v in function(2.2, 0.12)] == pytest.approx(
        table.coefficients(2.2, 0.12, True))
    gradient = casadi.Function("g", [mach_sx, alpha_sx],
                               [casadi.gradient(expressions[1], alpha_sx)])
    assert math.isfinite(float(gradient(2.2, 0.12)))

    mach_mx, alpha_mx = casadi.MX.sym("mach"), casadi.MX.sym("alpha")
    expressions = table.coefficients(mach_mx, alpha_mx, False)
    assert all(isinstance(e, casadi.MX) for e in expressions)
    function = casadi.Function("f", [mach_mx, alpha_mx], list(expressions))
    assert [float(v) for v in function(0.7, -0.3)] == pytest.approx(
        table.coefficients(0.7, -0.3, False))

    vector = casadi.SX.sym("mach", 3)
    axial, normal, _ = table.coefficients(vector, 0.1, True)
    assert axial.shape == (3, 1)
    values = casadi.Function("v", [vector], [normal])([0.5, 1.5, 4.0])
    assert np.asarray(values).ravel() == pytest.approx(
        table.coefficients(np.array([0.5, 1.5, 4.0]), 0.1, True)[1])


def _jump(jacobian, point, direction, step):
    """Largest change of the jacobian across ``point`` along ``direction``."""
    below = np.asarray(jacobian(*(point - step * direction)))
    above = np.asarray(jacobian(*(point + step * direction)))
    return float(np.max(np.abs(above - below)))


def test_interpolant_is_c1_across_grid_points_and_extensions(table):
    """The jacobian must be continuous: its change across a point shrinks with the
    step (linear for a jump in the second derivative). A kink (C0 only) would not."""
    mach, alpha = casadi.SX.sym("mach"), casadi.SX.sym("alpha")
    outputs = casadi.vertcat(*table.coefficients(mach, alpha, True),
                             table.coefficients(mach, alpha, False)[0])
    jacobian = casadi.Function("J", [mach, alpha],
                               [casadi.jacobian(outputs, casadi.vertcat(mach, alpha))])
    edge = table.alpha[-1]
    pad = table._alpha_pad_width
    alpha_points = list(table.alpha[1:]) + [edge + pad, edge + 3 * pad, math.pi / 2]
    mach_points = list(table.mach) + [table.mach[-1] + 2.0, table.mach[-1] + 6.0, -0.2, -0.6]
    points = ([np.array([1.7, a]) for a in alpha_points]
              + [np.array([m, 0.15]) for m in mach_points])
    diagonal = np.array([1.0, 1.0]) / math.sqrt(2.0)
    for point in points:
        coarse = _jump(jacobian, point, diagonal, 1e-5)
        fine = _jump(jacobian, point, diagonal, 1e-7)
        assert fine <= max(0.05 * coarse, 1e-7), (point, coarse, fine)

    # the criterion does detect a kink
    x, y = casadi.SX.sym("x"), casadi.SX.sym("y")
    kink = casadi.Function("k", [x, y], [casadi.jacobian(casadi.fabs(x), x)])
    assert _jump(kink, np.array([0.0, 0.0]), diagonal, 1e-7) > 1.0


def test_behaviour_beyond_the_table(table):
    degrees = np.radians
    # normal force keeps growing (crossflow sin^2 law) up to 90 deg and returns to 0
    normal = table.coefficients(2.0, degrees(np.arange(20.0, 91.0, 5.0)), True)[1]
    assert np.all(np.diff(normal) > 0)
    assert abs(table.coefficients(2.0, math.pi, True)[1]) < 1e-9
    # axial force: edge value fading with cos|cos|, zero at 90 deg, reversed beyond
    axial_edge = table.coefficients(2.0, degrees(20.0), False)[0]
    assert table.coefficients(2.0, degrees(30.0), False)[0] < axial_edge
    assert abs(table.coefficients(2.0, math.pi / 2, False)[0]) < 1e-12
    assert table.coefficients(2.0, math.pi, False)[0] < 0.0
    # Mach: smooth constant extrapolation
    at_edge = table.coefficients(10.0, 0.1, False)
    for mach in (12.0, 20.0, 100.0):
        assert table.coefficients(mach, 0.1, False) == pytest.approx(at_edge, rel=0.01)
    assert table.coefficients(-0.5, 0.1, False) == pytest.approx(
        table.coefficients(0.0, 0.1, False), rel=0.01)


def test_slender_body_normal_force_slope(table, generator):
    """Slender-body theory (Munk 1924; Jorgensen TR R-474 eq. for bodies alone): a body
    of revolution with A_b = A_r has C_N_alpha = 2 per radian at alpha -> 0."""
    body = generator.body_properties()
    assert body["base_area"] == body["reference_area"]
    for mach in generator.MACH_GRID:
        tiny = 1e-6
        normal = generator.coefficients(mach, math.degrees(tiny), body)[2]
        assert normal / tiny == pytest.approx(2.0, rel=1e-5)
    # the spline of the table keeps the slope at 0 near 2 (the crossflow term is
    # alpha|alpha|, which a cubic spline cannot follow exactly at 0)
    alpha = casadi.SX.sym("alpha")
    for mach in (0.5, 2.0, 6.0):
        slope = casadi.Function("s", [alpha], [casadi.jacobian(
            table.coefficients(mach, alpha, True)[1], alpha)])
        assert float(slope(0.0)) == pytest.approx(2.0, rel=0.03)
    # at 1 deg: 2 alpha (potential) + eta C_dc (A_p/A_r) alpha^2 (crossflow)
    alpha_1 = math.radians(1.0)
    expected = (math.sin(2 * alpha_1) * math.cos(alpha_1 / 2)
                + generator.ETA_CROSSFLOW * 1.2 * body["planform_area"]
                / body["reference_area"] * math.sin(alpha_1) ** 2)
    assert table.coefficients(0.5, alpha_1, True)[1] == pytest.approx(expected, abs=1e-6)


def test_generator_geometry_matches_quadrature(generator):
    from scipy.integrate import quad

    body = generator.body_properties()
    radius, nose = 0.6, body["nose_length"]
    rho = (radius ** 2 + nose ** 2) / (2 * radius)

    def r(x):
        return math.sqrt(rho ** 2 - (nose - x) ** 2) - (rho - radius)

    def slope(x):
        return (nose - x) / math.sqrt(rho ** 2 - (nose - x) ** 2)

    cylinder = body["length"] - nose
    planform = 2 * quad(r, 0, nose)[0] + 1.2 * cylinder
    moment = 2 * quad(lambda x: x * r(x), 0, nose)[0] + 1.2 * cylinder * (nose + cylinder / 2)
    volume = math.pi * quad(lambda x: r(x) ** 2, 0, nose)[0] + math.pi * 0.36 * cylinder
    wetted = (2 * math.pi * quad(lambda x: r(x) * math.sqrt(1 + slope(x) ** 2), 0, nose)[0]
              + math.pi * 1.2 * cylinder)
    assert body["planform_area"] == pytest.approx(planform, rel=1e-10)
    assert body["planform_centroid"] == pytest.approx(moment / planform, rel=1e-10)
    assert body["volume"] == pytest.approx(volume, rel=1e-10)
    assert body["wetted_area"] == pytest.approx(wetted, rel=1e-8)
    # slender-body potential centre of pressure of the nose: L_n - V_n/A_b, ~0.46 L_n
    assert body["potential_centre_of_pressure"] / nose == pytest.approx(0.4625, abs=1e-3)


def test_representative_values_are_plausible(table):
    def axial_off(mach):
        return table.coefficients(mach, 0.0, False)[0]

    assert 0.2 < axial_off(0.5) < 0.3
    assert axial_off(1.0) > axial_off(0.8) and axial_off(1.0) > axial_off(1.5)  # transonic peak
    assert 0.4 < axial_off(1.2) < 0.5
    assert 0.2 < axial_off(3.0) < 0.3
    normal = table.coefficients(2.0, math.radians(4.0), True)[1]
    assert normal == pytest.approx(0.214089, abs=1e-6)


# ------------------------------------------------------------------- CSV validation --

GOOD_ROWS = [
    "mach,alpha_deg,axial_power_on,axial_power_off,normal,pitching_moment",
    "0,0,0.2,0.3,0,0", "0,5,0.2,0.3,0.2,-0.5", "0,10,0.2,0.3,0.45,-1.1",
    "2,0,0.25,0.35,0,0", "2,5,0.25,0.35,0.21,-0.6", "2,10,0.25,0.35,0.5,-1.3",
]


def write(tmp_path, rows, name="table.csv"):
    path = tmp_path / name
    path.write_text("\n".join(rows) + "\n")
    return path


def test_from_csv_reads_a_small_table(tmp_path):
    table = AeroTable.from_csv(write(tmp_path, GOOD_ROWS), 2.0, 1.5, moment_reference=3.0)
    assert table.mach.tolist() == [0.0, 2.0]
    assert np.degrees(table.alpha).tolist() == pytest.approx([0.0, 5.0, 10.0])
    assert table.coefficients(2.0, math.radians(5.0), False) == pytest.approx((0.35, 0.21, -0.6))
    assert table.centre_of_mass_offset(6.0) == pytest.approx((6.0 - 3.0) / 1.5)


@pytest.mark.parametrize("rows, message", [
    ([GOOD_ROWS[0]] + GOOD_ROWS[1:3] + ["0,10,0.2,nan,0.45,-1.1"] + GOOD_ROWS[4:],
     r"row 3 \(line 4\): column 'axial_power_off' = 'nan' is not finite"),
    ([GOOD_ROWS[0]] + GOOD_ROWS[1:5] + ["2,5,0.25,0.35,abc,-0.6"] + GOOD_ROWS[6:],
     r"row 5 \(line 6\): column 'normal' = 'abc' is not a number"),
    (["mach,alpha,axial_power_on,axial_power_off,normal,pitching_moment"] + GOOD_ROWS[1:],
     r"missing \['alpha_deg'\], unknown \['alpha'\]"),
    ([GOOD_ROWS[0]] + GOOD_ROWS[4:] + GOOD_ROWS[1:4],
     r"row 4 \(line 5\): column 'mach' = 0 breaks the increasing Mach order"),
    ([GOOD_ROWS[0], GOOD_ROWS[2], GOOD_ROWS[1]] + GOOD_ROWS[3:],
     r"row 2 \(line 3\): column 'alpha_deg' = 0 must increase"),
    ([GOOD_ROWS[0]] + GOOD_ROWS[1:4] + ["2,0,0.25,0.35,0,0", "2,6,0.25,0.35,0.21,-0.6"]
     + GOOD_ROWS[6:], r"row 5 \(line 6\): column 'alpha_deg' = 6 does not match"),
    (GOOD_ROWS[:-1], r"last Mach block 2 has 2 rows, expected 3"),
    ([GOOD_ROWS[0], "0,0,0.2,0.3,0.01,0"] + GOOD_ROWS[2:],
     r"normal at alpha = 0 must be 0"),
    ([GOOD_ROWS[0]] + [r.replace("0,", "1,", 1) if r.startswith("0,") else r
                       for r in GOOD_ROWS[1:]][:3] + ["3,0,1,1,0,0"],
     r"has 1 rows, expected 3"),
    (GOOD_ROWS[:1], r"has a header but no rows"),
    ([GOOD_ROWS[0], "0,0,0.2,0.3,0"] + GOOD_ROWS[2:], r"row 1 \(line 2\): 5 cells, expected 6"),
])
def test_from_csv_rejects_bad_tables(tmp_path, rows, message):
    with pytest.raises(ModelError, match=message):
        AeroTable.from_csv(write(tmp_path, rows), 1.0, 1.0)


def test_constructor_validation():
    mach, alpha = [0.0, 1.0], np.radians([0.0, 5.0, 10.0])
    good = np.ones((2, 3))
    odd = np.array([[0.0, 0.1, 0.2], [0.0, 0.1, 0.2]])
    AeroTable(mach, alpha, good, good, odd, -odd, 1.0, 1.0)
    with pytest.raises(ModelError, match="mach grid must be strictly increasing"):
        AeroTable([1.0, 1.0], alpha, good, good, odd, -odd, 1.0, 1.0)
    with pytest.raises(ModelError, match="alpha grid must start at 0"):
        AeroTable(mach, alpha + 0.01, good, good, odd, -odd, 1.0, 1.0)
    with pytest.raises(ModelError, match="at least 3 angles"):
        AeroTable(mach, alpha[:2], good[:, :2], good[:, :2], odd[:, :2], odd[:, :2], 1.0, 1.0)
    with pytest.raises(ModelError, match="60 deg"):
        AeroTable(mach, np.radians([0.0, 30.0, 70.0]), good, good, odd, -odd, 1.0, 1.0)
    with pytest.raises(ModelError, match=r"normal must have shape .* \(2, 3\)"):
        AeroTable(mach, alpha, good, good, odd[:, :2], -odd, 1.0, 1.0)
    with pytest.raises(ModelError, match=r"reference_area = -1.*> 0"):
        AeroTable(mach, alpha, good, good, odd, -odd, -1.0, 1.0)
    with pytest.raises(ModelError, match="reference_length"):
        AeroTable(mach, alpha, good, good, odd, -odd, 1.0, 0.0)
    with pytest.raises(ModelError, match="mach\\[0\\] = -1 must be >= 0"):
        AeroTable([-1.0, 1.0], alpha, good, good, odd, -odd, 1.0, 1.0)


# ------------------------------------------------------------------ simple models --

def test_constant_drag_and_no_aero_coefficients():
    model = ConstantDrag(0.5, 4.0)
    axial, normal, moment = model.coefficients(3.0, 0.3, True)
    assert (axial, normal, moment) == pytest.approx((0.5 * math.cos(0.3), 0.5 * math.sin(0.3), 0))
    arrays = model.coefficients(np.ones(3), np.array([0.0, 0.1, 0.2]), False)
    assert arrays[0].shape == (3,) and arrays[1][0] == 0.0
    alpha = casadi.SX.sym("alpha")
    assert isinstance(model.coefficients(1.0, alpha)[1], casadi.SX)
    assert NoAero().coefficients(2.0, 0.4, True) == (0.0, 0.0, 0.0)
    assert NoAero().coefficients(np.ones(2), np.zeros(2))[0].tolist() == [0.0, 0.0]
    with pytest.raises(ModelError, match=r"drag_coefficient = -0\.1"):
        ConstantDrag(-0.1, 1.0)
    with pytest.raises(ModelError, match="reference_area"):
        ConstantDrag(0.5, 0.0)


def test_make_aero(tmp_path):
    assert isinstance(make_aero("none"), NoAero)
    drag = make_aero("constant-drag", drag_coefficient=0.5, reference_area=4 * math.pi)
    assert isinstance(drag, ConstantDrag) and drag.drag_coefficient == 0.5
    assert isinstance(make_aero("constant_drag", drag_coefficient=0.5, reference_area=1.0),
                      ConstantDrag)
    generic = make_aero("table", table="generic_slender_launcher", reference_area=2.0,
                        reference_length=1.5)
    assert (generic.reference_area, generic.reference_length) == (2.0, 1.5)
    assert make_aero("table").reference_area == GENERIC_REFERENCE_AREA
    custom = make_aero("table", table=str(write(tmp_path, GOOD_ROWS)), reference_area=1.0,
                       reference_length=1.0, moment_reference=2.0)
    assert custom.moment_reference_station == 2.0
    with pytest.raises(ModelError, match="must be 'table', 'constant-drag' or 'none'"):
        make_aero("wind-tunnel")
    with pytest.raises(ModelError, match=r"unknown parameter\(s\) \['cd'\]"):
        make_aero("constant-drag", cd=0.5, reference_area=1.0)
    with pytest.raises(ModelError, match="drag_coefficient is required"):
        make_aero("constant-drag", reference_area=1.0)
    with pytest.raises(ModelError, match="reference_area is required"):
        make_aero("table", table=str(write(tmp_path, GOOD_ROWS)), reference_length=1.0)
    with pytest.raises(ModelError, match="cannot be read"):
        make_aero("table", table=str(tmp_path / "missing.csv"), reference_area=1.0,
                  reference_length=1.0)


# ------------------------------------------------------------- forces and moments --

def random_air_velocities():
    rng = np.random.default_rng(7)
    cases = [np.array([100.0, 0.0, 10.0]),     # pure pitch, phi = 0
             np.array([100.0, 10.0, 0.0]),     # pure sideslip, phi = 90 deg
             np.array([100.0, -7.0, -3.0]),    # phi in the third quadrant
             np.array([-50.0, 5.0, 20.0])]     # alpha_c > 90 deg
    return cases + [rng.normal(size=3) * [300.0, 60.0, 60.0] for _ in range(20)]


def test_constant_drag_force_is_exactly_along_minus_v_rel():
    """Pure drag composed through eq. 2.24 must point exactly along -v_rel.

    This is also the check of the typo in thesis eq. 2.24, which prints
    C_fy = -C_N sin(phi) and C_fz = -C_N sin(phi): with v_rel = V (cos a, sin a sin phi,
    sin a cos phi) the normal force opposes the crossflow (0, sin phi, cos phi), so
    C_fz = -C_N cos(phi). The printed version fails this test for any phi != 45 deg.
    """
    model = ConstantDrag(drag_coefficient=0.42, reference_area=3.0)
    q = 2.5e4
    for velocity in random_air_velocities():
        alpha, phi, speed = aerodynamic_angles(*velocity)
        assert speed == pytest.approx(np.linalg.norm(velocity))
        axial, normal, moment = model.coefficients(2.0, alpha)
        force = np.array(aerodynamic_forces_body(q, axial, normal, model.reference_area, phi))
        expected = -q * model.reference_area * 0.42 * velocity / np.linalg.norm(velocity)
        assert force == pytest.approx(expected, rel=1e-12, abs=1e-9)
        assert moment == 0.0

    # the literal thesis print (sin(phi) in both components) is not a drag
    alpha, phi, _ = aerodynamic_angles(100.0, -7.0, -3.0)
    axial, normal, _ = model.coefficients(2.0, alpha)
    literal = np.array([-axial, -normal * math.sin(phi), -normal * math.sin(phi)])
    direction = -np.array([100.0, -7.0, -3.0]) / np.linalg.norm([100.0, -7.0, -3.0])
    assert np.linalg.norm(np.cross(literal, direction)) > 1e-3


def test_moments_equal_r_cross_f_of_the_normal_force():
    """Eq. 2.26 is the moment, about the centre of mass, of the eq. 2.24 normal force
    acting at the centre of pressure -- with C_fz = -C_N cos(phi)."""
    area, length = 1.5, 1.2
    reference_station, cg_station, cp_station = 0.0, 9.0, 4.0    # m aft of the nose
    q, normal = 3.0e4, 0.8
    moment_about_reference = -normal * (cp_station - reference_station) / length
    offset = (cg_station - reference_station) / length
    for phi in np.radians([0.0, 30.0, 90.0, 135.0, -60.0, 200.0]):
        force = np.array(aerodynamic_forces_body(q, 0.0, normal, area, phi))
        lever = np.array([-(cp_station - cg_station), 0.0, 0.0])   # body x points forward
        expected = np.cross(lever, force)
        moment = np.array(aerodynamic_moments_body(q, normal, moment_about_reference, area,
                                                   length, offset, phi))
        assert moment == pytest.approx(expected, rel=1e-12, abs=1e-9)
    # phi = 0, centre of pressure ahead of the c.g.: nose-up (destabilising) moment
    assert aerodynamic_moments_body(q, normal, moment_about_reference, area, length,
                                    offset, 0.0)[1] > 0.0


def test_force_and_moment_helpers_accept_arrays_and_symbols():
    phi = np.radians([0.0, 90.0])
    fx, fy, fz = aerodynamic_forces_body(np.array([1.0, 2.0]), 0.3, 0.5, 2.0, phi)
    assert fx.tolist() == pytest.approx([-0.6, -1.2])
    assert fy == pytest.approx([0.0, -2.0]) and fz == pytest.approx([-1.0, 0.0], abs=1e-15)
    q, c_n, angle = casadi.SX.sym("q"), casadi.SX.sym("c_n"), casadi.SX.sym("phi")
    forces = aerodynamic_forces_body(q, 0.3, c_n, 2.0, angle)
    moments = aerodynamic_moments_body(q, c_n, -0.4, 2.0, 1.2, 0.5, angle)
    assert all(isinstance(f, casadi.SX) for f in forces + moments)
    evaluate = casadi.Function("f", [q, c_n, angle], list(forces) + list(moments))
    values = [float(v) for v in evaluate(1.0, 0.5, 0.0)]
    assert values == pytest.approx([-0.6, 0.0, -1.0, 0.0, 2.0 * 1.2 * (-0.4 + 0.25), 0.0])
