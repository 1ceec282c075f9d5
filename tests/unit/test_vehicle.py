"""Vehicle mass properties (``ascentopt.models.vehicle.mass_properties``).

The model (module docstring): each element is a thin cylindrical shell of dry mass (I_x = m R^2,
I_t = m (R^2/2 + L^2/12)) holding a solid cylinder of propellant that fills the lowest part of
the element and drains from the top (I_x = m R^2/2, I_t = m (R^2/4 + l^2/12)); stations are
measured aft from the nose; transverse inertias are moved to the stack's centre of mass with the
parallel-axis theorem. The hand computations below use exactly these textbook formulas.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from ascentopt.mission.problem import MissionProblem
from ascentopt.models.propulsion import Engine
from ascentopt.models.vehicle import (
    Jettisonable,
    PropulsiveElement,
    Vehicle,
    ideal_delta_v,
    mass_properties,
)

REPO = Path(__file__).resolve().parents[2]
ENGINE = Engine(vacuum_thrust=1.0e5, vacuum_isp=300.0)


@pytest.fixture(scope="module")
def thesis():
    """Hsiao 2010 Table 3.2 vehicle with the file's geometry: stages 11 / 5 / 1.5 m, 1.2 m diameter."""
    return MissionProblem.from_toml(REPO / "problems" / "thesis_300km.toml").vehicle


FULL = {"stage 1": 16400.0, "stage 2": 5680.0, "stage 3": 480.0}


def test_mass_adds_up(thesis):
    props = mass_properties(thesis, thesis.names, FULL)
    assert props.mass == pytest.approx(28200.0, rel=1e-15)       # lift-off mass, Table 3.2
    # after stage 1 burn-out and jettison: 7700 kg stack (Table 3.2)
    upper = mass_properties(thesis, ("stage 2", "stage 3"), FULL)
    assert upper.mass == pytest.approx(7700.0, rel=1e-15)
    # stage 1 burnt out but still attached: 28200 - 16400 = 11800 kg
    burnt = mass_properties(thesis, thesis.names, dict(FULL, **{"stage 1": 0.0}))
    assert burnt.mass == pytest.approx(11800.0, rel=1e-15)
    # last stage: 570 + 30 kg payload = 600 kg
    assert mass_properties(thesis, ("stage 3",), FULL).mass == pytest.approx(600.0, rel=1e-15)


def test_jettisonables_count_while_attached():
    stage = PropulsiveElement("s", "stage", 1000.0, 4000.0, ENGINE, length=10.0)
    vehicle = Vehicle((stage,), jettisonables=(Jettisonable("fairing", 200.0),), payload_mass=50.0, diameter=2.0)
    assert mass_properties(vehicle, ("s", "fairing"), {"s": 4000.0}).mass == pytest.approx(5250.0)
    assert mass_properties(vehicle, ("s",), {"s": 4000.0}).mass == pytest.approx(5050.0)


def test_nothing_attached():
    stage = PropulsiveElement("s", "stage", 1000.0, 4000.0, ENGINE, length=10.0)
    with pytest.raises(ValueError, match="no mass attached"):
        mass_properties(Vehicle((stage,), diameter=2.0), (), {})


def _free_surface_station(top, length, remaining, total):
    """Station of the propellant's free surface (it fills the lowest part of the element)."""
    return top + length - length * remaining / total


def test_centre_of_mass_moves_aft_while_the_upper_propellant_burns(thesis):
    # Stage 1 spans stations 6.5 .. 17.5 m (stage 3: 0 .. 1.5, stage 2: 1.5 .. 6.5). Propellant
    # drains from the top, so the first kilograms burnt are the most forward ones: while the
    # free surface is forward of the centre of mass, the centre of mass moves aft; once the
    # surface has passed it, the centre of mass moves forward again (classic free-surface result).
    stations = []
    for remaining in np.linspace(16400.0, 0.0, 41):
        stations.append(mass_properties(thesis, thesis.names, dict(FULL, **{"stage 1": remaining})).centre_of_mass)
    assert stations[1] > stations[0]                 # upper propellant burning: aft
    assert stations[-1] < stations[-2]               # near burn-out: forward
    peak = int(np.argmax(stations))
    assert all(np.diff(stations[:peak + 1]) > 0) and all(np.diff(stations[peak:]) < 0)


@pytest.mark.parametrize("fraction", [0.95, 0.8, 0.5, 0.2, 0.05])
def test_centre_of_mass_rate_is_set_by_the_free_surface(thesis, fraction):
    # Burning dm at the free surface x_s moves the centre of mass by d(cg)/d(m_prop) = (x_s - cg)/M
    # (first moment M cg loses dm x_s). Checked by a central difference.
    remaining = 16400.0 * fraction
    dm = 1e-3
    props = mass_properties(thesis, thesis.names, dict(FULL, **{"stage 1": remaining}))
    plus = mass_properties(thesis, thesis.names, dict(FULL, **{"stage 1": remaining + dm})).centre_of_mass
    minus = mass_properties(thesis, thesis.names, dict(FULL, **{"stage 1": remaining - dm})).centre_of_mass
    surface = _free_surface_station(6.5, 11.0, remaining, 16400.0)
    assert (plus - minus) / (2 * dm) == pytest.approx((surface - props.centre_of_mass) / props.mass, rel=1e-5)


def test_centre_of_mass_of_the_last_stage_moves_aft_then_forward(thesis):
    # stage 3 alone (0 .. 1.5 m) with the 30 kg payload block at 0.36 m: same free-surface behaviour
    cgs = [mass_properties(thesis, ("stage 3",), {"stage 3": m}).centre_of_mass for m in (480.0, 432.0, 120.0, 0.0)]
    assert cgs[1] > cgs[0] and cgs[3] < cgs[2]


@pytest.mark.parametrize("stack, burning", [(("stage 1", "stage 2", "stage 3"), "stage 1"),
                                            (("stage 2", "stage 3"), "stage 2"),
                                            (("stage 3",), "stage 3")])
def test_inertia_positive_and_decreasing_as_propellant_burns(thesis, stack, burning):
    # Removing mass can only lower the inertia about the (moving) centre of mass:
    # I_new = I_old - dm d^2 - (M - dm) delta_cg^2 (parallel-axis theorem), so it is monotonic.
    rolls, pitches = [], []
    for remaining in np.linspace(FULL[burning], 0.0, 33):
        props = mass_properties(thesis, stack, dict(FULL, **{burning: remaining}))
        rolls.append(props.roll_inertia)
        pitches.append(props.pitch_inertia)
    assert min(rolls) > 0 and min(pitches) > 0
    assert all(np.diff(rolls) < 0)
    assert all(np.diff(pitches) < 0)


def test_parallel_axis_two_parts_by_hand():
    # One stage: dry 1000 kg shell, 4000 kg propellant, L = 10 m, R = 1 m, no payload, half full.
    # dry:        m1 = 1000 at x1 = 5 m,  I_t1 = 1000 (1/2 + 100/12),    I_x1 = 1000 * 1
    # propellant: m2 = 2000, fill 5 m, at x2 = 10 - 2.5 = 7.5 m,
    #             I_t2 = 2000 (1/4 + 25/12),  I_x2 = 2000 / 2
    # cg = (1000 * 5 + 2000 * 7.5) / 3000 = 20/3 m
    # I_pitch = I_t1 + m1 (x1 - cg)^2 + I_t2 + m2 (x2 - cg)^2 = 53000/3 kg m^2
    stage = PropulsiveElement("s", "stage", 1000.0, 4000.0, ENGINE, length=10.0)
    props = mass_properties(Vehicle((stage,), diameter=2.0), ("s",), {"s": 2000.0})
    cg = 20.0 / 3.0
    pitch = (1000 * (0.5 + 100 / 12) + 1000 * (5 - cg) ** 2 + 2000 * (0.25 + 25 / 12) + 2000 * (7.5 - cg) ** 2)
    assert props.mass == 3000.0
    assert props.centre_of_mass == pytest.approx(cg, rel=1e-14)
    assert props.pitch_inertia == pytest.approx(pitch, rel=1e-14)
    assert props.pitch_inertia == pytest.approx(53000.0 / 3.0, rel=1e-14)
    assert props.roll_inertia == pytest.approx(1000.0 + 1000.0, rel=1e-14)


def test_parallel_axis_full_and_empty_tank_by_hand():
    stage = PropulsiveElement("s", "stage", 1000.0, 4000.0, ENGINE, length=10.0)
    vehicle = Vehicle((stage,), diameter=2.0)
    # full: both parts centred at 5 m, so no parallel-axis term
    full = mass_properties(vehicle, ("s",), {"s": 4000.0})
    assert full.centre_of_mass == pytest.approx(5.0)
    assert full.pitch_inertia == pytest.approx(1000 * (0.5 + 100 / 12) + 4000 * (0.25 + 100 / 12), rel=1e-14)
    # empty: the shell alone
    empty = mass_properties(vehicle, ("s",), {"s": 0.0})
    assert (empty.mass, empty.centre_of_mass) == (1000.0, 5.0)
    assert empty.pitch_inertia == pytest.approx(1000 * (0.5 + 100 / 12), rel=1e-14)
    assert empty.roll_inertia == pytest.approx(1000.0, rel=1e-14)


def test_stacked_stages_and_nose_by_hand():
    # Two empty stages stacked under a 2 m nose (payload 100 kg); the stages start after the nose:
    # upper (dry 200 kg, L 4 m) spans 2 .. 6 m, lower (dry 800 kg, L 8 m) spans 6 .. 14 m.
    # Nose block: 100 kg at 0.6 * 2 = 1.2 m, I_t = m (0.15 R^2 + L^2/18), R = 1 m.
    upper = PropulsiveElement("upper", "stage", 200.0, 100.0, ENGINE, length=4.0)
    lower = PropulsiveElement("lower", "stage", 800.0, 100.0, ENGINE, length=8.0)
    vehicle = Vehicle((lower, upper), payload_mass=100.0, diameter=2.0)
    props = mass_properties(vehicle, ("lower", "upper"), {}, nose_length=2.0)
    parts = [(100.0, 1.2, 100.0 * (0.15 + 4.0 / 18)), (200.0, 4.0, 200.0 * (0.5 + 16 / 12)),
             (800.0, 10.0, 800.0 * (0.5 + 64 / 12))]
    mass = sum(m for m, _, _ in parts)
    cg = sum(m * x for m, x, _ in parts) / mass
    assert props.mass == mass
    assert props.centre_of_mass == pytest.approx(cg, rel=1e-14)
    assert props.pitch_inertia == pytest.approx(sum(i + m * (x - cg) ** 2 for m, x, i in parts), rel=1e-14)
    assert props.roll_inertia == pytest.approx(0.3 * 100.0 + 200.0 + 800.0, rel=1e-14)


def test_booster_ring_by_hand():
    # Core: dry 1000 kg, L 10 m, R 1 m; three boosters: dry 100 kg each, L 4 m, R 0.5 m, beside
    # the bottom of the core (stations 6 .. 10 m, centre 8 m), axes offset d = 1 + 0.5 = 1.5 m.
    # Ring of N >= 3 equal masses: about the roll axis sum m d^2, about a transverse axis half that.
    core = PropulsiveElement("core", "stage", 1000.0, 100.0, ENGINE, length=10.0)
    ring = PropulsiveElement("ring", "booster", 100.0, 50.0, ENGINE, count=3, length=4.0, diameter=1.0)
    vehicle = Vehicle((core,), boosters=(ring,), diameter=2.0)
    props = mass_properties(vehicle, ("ring", "core"), {})
    m_b, d = 300.0, 1.5
    cg = (1000.0 * 5.0 + m_b * 8.0) / 1300.0
    pitch = (1000.0 * (0.5 + 100 / 12) + 1000.0 * (5.0 - cg) ** 2
             + m_b * (0.5 * 0.25 + 16 / 12) + 0.5 * m_b * d ** 2 + m_b * (8.0 - cg) ** 2)
    assert props.mass == 1300.0
    assert props.centre_of_mass == pytest.approx(cg, rel=1e-14)
    assert props.pitch_inertia == pytest.approx(pitch, rel=1e-14)
    assert props.roll_inertia == pytest.approx(1000.0 + m_b * 0.25 + m_b * d ** 2, rel=1e-14)


def test_element_totals_scale_with_count():
    ring = PropulsiveElement("ring", "booster", 2280.0, 17010.0, Engine(628.5e3, 283.333635), count=6)
    # Betts 2010 Ex. 6.15 solids: 6 x 19290 kg wet, 6 x 17010 kg propellant
    assert ring.mass == pytest.approx(6 * 19290.0)
    assert ring.total_propellant_mass == 6 * 17010.0
    assert ring.vacuum_thrust == pytest.approx(6 * 628.5e3)
    assert ring.burn_time == pytest.approx(75.2, rel=1e-6)
    assert ring.mass_flow == pytest.approx(6 * 17010.0 / 75.2, rel=1e-6)


def test_ideal_delta_v_is_tsiolkovsky():
    # 250 s * 9.80665 m/s^2 * ln(28200 / 11800) = 2135.9 m/s (thesis Table 3.2 stage 1)
    assert ideal_delta_v(250.0, 28200.0, 11800.0, 9.80665) == pytest.approx(250 * 9.80665 * math.log(28200 / 11800))
    assert ideal_delta_v(250.0, 28200.0, 11800.0, 9.80665) == pytest.approx(2135.9, abs=0.05)
