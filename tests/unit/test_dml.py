"""Tests of ascentopt.nesc.dml, the DAVE-ML (ANSI/AIAA S-119) reader.

The three NASA two-stage-rocket models (NASA/TM-2015-218675 check-case 17, copied to
ascentopt/data/nesc/) are checked against the values written in them: table entries at their
breakpoints, the constants' initialValues, the propulsion model's Isp relation and the inertia
model's full/empty mass properties. Small synthetic models cover the parts of the standard they
do not use (2-D tables, extrapolation, e-notation, errors).
"""

import math
from pathlib import Path

import pytest

from ascentopt.nesc.dml import DmlError, DmlModel, load_dml

DATA = Path(__file__).resolve().parents[2] / "ascentopt" / "data" / "nesc"


@pytest.fixture(scope="module")
def aero():
    return load_dml(DATA / "twostage_aero.dml")


@pytest.fixture(scope="module")
def propulsion():
    return load_dml(DATA / "twostage_prop.dml")


@pytest.fixture(scope="module")
def inertia():
    return load_dml(DATA / "twostage_inertia.dml")


# -- the NASA aero model ------------------------------------------------------------------------

def test_aero_model_interface(aero):
    assert aero.inputs == ("alpha", "beta")
    assert set(aero.outputs) >= {"totalCoefficientOfLift", "totalCoefficientOfDrag",
                                 "aeroBodyForceCoefficient_Y", "aeroBodyMomentCoefficient_Roll",
                                 "aeroBodyMomentCoefficient_Pitch", "aeroBodyMomentCoefficient_Yaw",
                                 "sref", "cbar", "bspan"}
    assert aero.var_id("liftCoefficient") == "totalCoefficientOfLift"
    values = aero.evaluate({"alpha": 0.0, "beta": 0.0})
    assert (values["sref"], values["cbar"], values["bspan"]) == (7.0, 3.0, 3.0)


@pytest.mark.parametrize("alpha, lift, moment", [(-10, -1.6, 0.3), (-4, -0.49, 0.12), (0, 0.0, 0.0),
                                                 (2, 0.24, -0.06), (8, 1.0, -0.24), (10, 1.6, -0.3)])
def test_aero_tables_at_breakpoints(aero, alpha, lift, moment):
    values = aero.evaluate({"alpha": alpha, "beta": 0.0})
    assert values["totalCoefficientOfLift"] == pytest.approx(lift, abs=1e-15)
    assert values["aeroBodyMomentCoefficient_Pitch"] == pytest.approx(moment, abs=1e-15)


def test_aero_linear_interpolation_and_clamping(aero):
    # halfway between 4 and 6 deg
    assert aero.evaluate({"alpha": 5.0, "beta": 0.0})["totalCoefficientOfLift"] == pytest.approx(0.61)
    # extrapolate="neither" with min/max = +-10: beyond the table the end value holds
    assert aero.evaluate({"alpha": 34.78, "beta": 0.0})["totalCoefficientOfLift"] == 1.6
    assert aero.evaluate({"alpha": -34.78, "beta": 0.0})["totalCoefficientOfLift"] == -1.6
    # the moment table is +-20 deg wide
    assert aero.evaluate({"alpha": -34.78, "beta": 0.0})["aeroBodyMomentCoefficient_Pitch"] == 0.6


def test_aero_drag_uses_total_angle_and_sideforce_uses_sideslip(aero):
    values = aero.evaluate({"alpha": 3.0, "beta": 4.0})
    assert values["alphaT"] == pytest.approx(5.0)                    # sqrt(3^2 + 4^2)
    assert values["totalCoefficientOfDrag"] == pytest.approx(0.28)    # between 0.25 and 0.31
    assert values["aeroBodyForceCoefficient_Y"] == pytest.approx(-0.49)
    assert values["aeroBodyMomentCoefficient_Yaw"] == pytest.approx(0.12)
    assert values["aeroBodyMomentCoefficient_Roll"] == 0.0


# -- the NASA propulsion model ------------------------------------------------------------------

def test_propulsion_piecewise(propulsion):
    stage_1 = propulsion.evaluate({"stg1firing": 1, "stg2firing": 0})
    assert (stage_1["thrust"], stage_1["isp"]) == (17.0e6, 360.0)
    assert stage_1["mdot"] == pytest.approx(17.0e6 / (360.0 * 9.8066), rel=1e-15)
    stage_2 = propulsion.evaluate({"stg1firing": 0, "stg2firing": 1})
    assert (stage_2["thrust"], stage_2["isp"]) == (5.0e6, 390.0)
    assert stage_2["mdot"] == pytest.approx(5.0e6 / (390.0 * 9.8066), rel=1e-15)
    off = propulsion.evaluate({"stg1firing": 0, "stg2firing": 0})
    assert (off["thrust"], off["mdot"], off["isp"]) == (0.0, 0.0, 0.001)
    assert all(off[key] == 0.0 for key in ("thrustY", "thrustZ", "thrustll", "thrustlm", "thrustln"))


# -- the NASA inertia model ---------------------------------------------------------------------

def test_inertia_model_inputs_are_found_without_is_input_flags(inertia):
    assert set(inertia.inputs) == {"stagedFlag", "stg1fuelUsed", "stg2fuelUsed"}


@pytest.mark.parametrize("staged, used_1, used_2, mass, ixx, iyy, xcg, mrc", [
    (0, 0.0, 0.0, 314000.0, 353250.0, 33501637.473461, 16.91879, 16.918790),        # lift-off
    (0, 180000.0, 0.0, 134000.0, 150750.0, 10886636.572139, 9.421642, 16.918790),   # S1 burnout
    (1, 180000.0, 0.0, 99000.0, 111375.0, 941063.762626, 4.79798, 4.797980),        # S2 ignition
    (1, 180000.0, 80000.0, 19000.0, 21375.0, 212384.868421, 3.947368, 4.797980),    # S2 burnout
])
def test_inertia_model_end_points(inertia, staged, used_1, used_2, mass, ixx, iyy, xcg, mrc):
    values = inertia.evaluate({"stagedFlag": staged, "stg1fuelUsed": used_1, "stg2fuelUsed": used_2})
    assert values["XMASS"] == pytest.approx(mass, rel=1e-14)
    assert values["XIXX"] == pytest.approx(ixx, rel=1e-14)
    assert values["XIYY"] == pytest.approx(iyy, rel=1e-14)
    assert values["XIZZ"] == values["XIYY"]
    assert values["vrsPositionOfCM_X"] == pytest.approx(xcg, rel=1e-14)
    assert values["vrsPositionOfMrc_X"] == mrc
    assert values["DXCG"] == pytest.approx(mrc - xcg, abs=1e-12)
    assert values["XIZX"] == values["XIXY"] == values["XIYZ"] == 0.0


def test_inertia_model_interpolates_linearly_and_limits_the_fraction(inertia):
    half = inertia.evaluate({"stagedFlag": 0, "stg1fuelUsed": 90000.0, "stg2fuelUsed": 0.0})
    assert half["stg1fuelFrac"] == 0.5
    assert half["XMASS"] == pytest.approx(224000.0)
    # minValue="0": burning past the capacity does not make the fraction negative
    over = inertia.evaluate({"stagedFlag": 0, "stg1fuelUsed": 200000.0, "stg2fuelUsed": 0.0})
    assert over["stg1fuelFrac"] == 0.0 and over["XMASS"] == pytest.approx(134000.0)


def test_missing_and_unknown_inputs(inertia):
    with pytest.raises(DmlError, match="stg2fuelUsed"):
        inertia.evaluate({"stagedFlag": 0, "stg1fuelUsed": 0.0})
    with pytest.raises(KeyError, match="stg3fuelUsed"):
        inertia.evaluate({"stagedFlag": 0, "stg1fuelUsed": 0, "stg2fuelUsed": 0, "stg3fuelUsed": 1})


# -- synthetic models ---------------------------------------------------------------------------

def model(body: str) -> DmlModel:
    return DmlModel.from_string(
        '<DAVEfunc xmlns="http://daveml.org/2010/DAVEML">'
        '<fileHeader name="test"/>' + body + "</DAVEfunc>")


MATH = '<calculation><math xmlns="http://www.w3.org/1998/Math/MathML">{}</math></calculation>'


def test_two_dimensional_table_is_row_major():
    m = model(
        '<variableDef name="x" varID="x" units="nd"><isInput/></variableDef>'
        '<variableDef name="y" varID="y" units="nd"><isInput/></variableDef>'
        '<variableDef name="f" varID="f" units="nd"><isOutput/></variableDef>'
        '<breakpointDef bpID="X"><bpVals>0, 1</bpVals></breakpointDef>'
        '<breakpointDef bpID="Y"><bpVals>0 10 20</bpVals></breakpointDef>'
        '<function name="F"><independentVarRef varID="x"/><independentVarRef varID="y" '
        'extrapolate="both"/><dependentVarRef varID="f"/><functionDefn><griddedTableDef>'
        '<breakpointRefs><bpRef bpID="X"/><bpRef bpID="Y"/></breakpointRefs>'
        '<dataTable>1, 2, 3,\n 4, 5, 6</dataTable></griddedTableDef></functionDefn></function>')
    assert m.evaluate({"x": 0, "y": 10})["f"] == 2.0
    assert m.evaluate({"x": 1, "y": 0})["f"] == 4.0
    assert m.evaluate({"x": 0.5, "y": 15})["f"] == pytest.approx(4.0)     # bilinear
    assert m.evaluate({"x": 0, "y": 30})["f"] == pytest.approx(4.0)       # extrapolated in y
    assert m.evaluate({"x": 2, "y": 0})["f"] == pytest.approx(4.0)        # held in x


def test_mathml_operators_and_constants():
    m = model(
        '<variableDef name="a" varID="a" units="nd"><isInput/></variableDef>'
        '<variableDef name="b" varID="b" units="nd">' + MATH.format(
            '<apply><plus/><apply><times/><cn type="e-notation">2.5<sep/>-1</cn><ci>a</ci></apply>'
            '<apply><minus/><ci>a</ci></apply><apply><root/><cn>16</cn></apply>'
            '<apply><abs/><cn>-1</cn></apply><apply><quotient/><cn>7</cn><cn>2</cn></apply>'
            '<apply><csymbol>atan2</csymbol><cn>1</cn><cn>1</cn></apply><pi/></apply>') +
        '</variableDef>'
        '<variableDef name="c" varID="c" units="nd">' + MATH.format(
            '<piecewise><piece><cn>1</cn><apply><and/><apply><geq/><ci>a</ci><cn>0</cn></apply>'
            '<apply><lt/><ci>a</ci><cn>1</cn></apply></apply></piece>'
            '<otherwise><apply><power/><ci>a</ci><cn>2</cn></apply></otherwise></piecewise>') +
        '</variableDef>')
    values = m.evaluate({"a": 2.0})
    expected = 0.25 * 2.0 - 2.0 + 4.0 + 1.0 + 3.0 + math.pi / 4 + math.pi
    assert values["b"] == pytest.approx(expected, rel=1e-15)
    assert values["c"] == 4.0
    assert m.evaluate({"a": 0.5})["c"] == 1.0


def test_inputs_may_override_constants():
    m = model('<variableDef name="k" varID="k" units="nd" initialValue="3"/>'
              '<variableDef name="y" varID="y" units="nd">' +
              MATH.format('<apply><times/><ci>k</ci><cn>2</cn></apply>') + '</variableDef>')
    assert m.inputs == ()
    assert m.evaluate({})["y"] == 6.0
    assert m.evaluate({"k": 5.0})["y"] == 10.0


@pytest.mark.parametrize("body, message", [
    ('<variableDef name="y" varID="y" units="nd">' + MATH.format('<apply><sinh/><cn>1</cn></apply>')
     + '</variableDef>', "sinh"),
    ('<variableDef name="y" varID="y" units="nd">' + MATH.format('<ci>z</ci>') + '</variableDef>',
     "undefined variable 'z'"),
    ('<variableDef name="y" varID="y" units="nd">' + MATH.format('<ci>w</ci>') + '</variableDef>'
     '<variableDef name="w" varID="w" units="nd">' + MATH.format('<ci>y</ci>') + '</variableDef>',
     "circular"),
    ('<variableDef name="y" varID="y" units="nd"/><ungriddedTableDef/>', "ungriddedTableDef"),
])
def test_unsupported_or_inconsistent_models_are_rejected(body, message):
    with pytest.raises(DmlError, match=message):
        model(body)


def test_piecewise_without_a_matching_piece():
    m = model('<variableDef name="a" varID="a" units="nd"><isInput/></variableDef>'
              '<variableDef name="y" varID="y" units="nd">' + MATH.format(
                  '<piecewise><piece><cn>1</cn><apply><gt/><ci>a</ci><cn>0</cn></apply></piece>'
                  '</piecewise>') + '</variableDef>')
    assert m.evaluate({"a": 1.0})["y"] == 1.0
    with pytest.raises(DmlError, match="otherwise"):
        m.evaluate({"a": -1.0})


def test_not_a_dave_ml_file():
    with pytest.raises(DmlError, match="DAVEfunc"):
        DmlModel.from_string("<html/>")
    with pytest.raises(DmlError, match="well-formed"):
        DmlModel.from_string("<DAVEfunc>")
