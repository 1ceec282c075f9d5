"""The NESC atmospheric check-cases 1, 2, 6, 9 and 17 and how one is flown and compared.

What is flown (SI inside; the report's US units are converted in :mod:`.us_units`):

- Earth: WGS-84 ellipsoid with J2 gravity and rotation, with the report's own constants
  (:data:`NESC_EARTH`). ECI and Earth-fixed axes coincide at t = 0.
- Atmosphere: the exact U.S. Standard Atmosphere 1976, no wind; or the table lookup a NASA tool
  used (:func:`~.atmospheres.tool_atmosphere`).
- Equations: :mod:`ascentopt.dynamics.rigid_body` (:mod:`.flight`), the vehicles of
  :mod:`.bodies`; case 17's models are the three ``twostage_*.dml`` files.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..dynamics.rigid_body import RigidBody, inertia_tensor
from ..models.earth import Earth
from . import us_units
from .atmospheres import ATMOSPHERES, tool_atmosphere, us76_density
from .bodies import CONVENTIONS
from .compare import CaseComparison, compare_with_tools
from .flight import fly_ballistic, fly_two_stage
from .reference import default_data_dir, load_reference

__all__ = ["CASES", "NESC_EARTH", "SCENARIOS", "Scenario", "run_case"]

#: The report's Earth (Initial_Conditions "Geodetic modeling parameters", identical for all
#: scenarios here): a = 20925646.99508 ft, 1/f = 298.257223563, mu = 1.407644311e16 ft^3/s^2,
#: omega = 7.292113023867704e-5 rad/s (0.004178073 deg/s), J2 = 1.08262982e-3.
NESC_EARTH = Earth("oblate", mu=1.407644311e16 * us_units.FOOT ** 3,
                   radius=20925646.99508 * us_units.FOOT, rotation_rate=7.292113023867704e-05,
                   j2=1.08262982e-3, flattening=1.0 / 298.257223563)


@dataclass(frozen=True)
class Scenario:
    """One atmospheric check-case: initial conditions and vehicle as the report gives them.

    Euler angles are yaw, pitch, roll of the body relative to the local (geodetic) NED frame;
    velocity is relative to the Earth, in NED; body rates are either relative to inertial space
    (``rates_relative_to = "inertial"``) or to the Earth (``"earth"``), in body axes.
    """

    number: int
    title: str
    duration: float                                  # s
    tools: tuple[str, ...]                           # reference files, e.g. "Atmos_01_sim_01"
    latitude_deg: float = 0.0
    longitude_deg: float = 0.0
    altitude_ft: float = 0.0
    velocity_ned_ft_s: tuple[float, float, float] = (0.0, 0.0, 0.0)
    euler_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)       # yaw, pitch, roll
    body_rates_deg_s: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rates_relative_to: str = "inertial"
    mass_slug: float = 1.0
    #: (Ixx, Iyy, Izz, Ixy, Ixz, Iyz), slug ft^2
    inertia_slug_ft2: tuple[float, ...] = (1.0, 1.0, 1.0, 0.0, 0.0, 0.0)
    drag_coefficient: float = 0.0
    reference_area_ft2: float = 0.0
    vehicle: str = "sphere"                          # "sphere" | "brick" | "two-stage rocket"
    notes: str = ""

    @property
    def mass(self) -> float:
        """kg."""
        return self.mass_slug * us_units.SLUG

    @property
    def inertia(self) -> np.ndarray:
        """Inertia tensor about the centre of mass in body axes, kg m^2."""
        return inertia_tensor(*(value * us_units.SLUG_FT2 for value in self.inertia_slug_ft2))

    @property
    def reference_area(self) -> float:
        """m^2."""
        return self.reference_area_ft2 * us_units.FOOT ** 2


_SPHERE = dict(mass_slug=1.0, inertia_slug_ft2=(3.6, 3.6, 3.6, 0.0, 0.0, 0.0))

SCENARIOS: dict[int, Scenario] = {
    1: Scenario(1, "Dragless sphere dropped from 30,000 ft", 30.0,
                ("Atmos_01_sim_01", "Atmos_01_sim_02"), altitude_ft=30000.0, **_SPHERE,
                notes="not rotating in inertial space; C_D = 0"),
    2: Scenario(2, "Tumbling brick, no damping or drag", 30.0,
                ("Atmos_02_sim_01", "Atmos_02_sim_02"), altitude_ft=30000.0,
                body_rates_deg_s=(10.0, 20.0, 30.0), mass_slug=0.155404754,
                inertia_slug_ft2=(0.001894220, 0.006211019, 0.007194665, 0.0, 0.0, 0.0),
                vehicle="brick",
                notes="8 x 4 x 2.25 in homogeneous brick (principal axes = body axes). The "
                      "spreadsheet lists an altitude of 0 ft; the tools' histories start at "
                      "30,000 ft, which is flown here"),
    6: Scenario(6, "Sphere with drag, ellipsoidal rotating Earth", 30.0,
                ("Atmos_06_sim_01", "Atmos_06_sim_02"), altitude_ft=30000.0, **_SPHERE,
                drag_coefficient=0.1, reference_area_ft2=0.1963495),
    9: Scenario(9, "Sphere launched ballistically eastward along the equator", 30.0,
                ("Atmos_09_sim_01", "Atmos_09_sim_02"), velocity_ned_ft_s=(0.0, 1000.0, -1000.0),
                euler_deg=(90.0, 0.0, 0.0), rates_relative_to="earth", **_SPHERE,
                drag_coefficient=0.1, reference_area_ft2=0.1963495,
                notes="zero angular rate relative to the launch platform"),
    17: Scenario(17, "Two-stage rocket to orbit (unguided)", 200.0, ("Atmos_17_sim_06",),
                 velocity_ned_ft_s=(0.0, 0.0, -0.32808398950131235),
                 euler_deg=(90.0, 55.22, 0.0), rates_relative_to="earth",
                 vehicle="two-stage rocket",
                 notes="aero, propulsion and mass properties from twostage_*.dml; one NASA tool "
                       "only, so there is no spread: the floors apply"),
}
CASES = tuple(SCENARIOS)


def run_case(number: int, data_dir: Path | str | None = None, *, conventions: str = "model",
             atmosphere: str = "us76", density: Callable[[float], float] | None = None
             ) -> CaseComparison:
    """Fly check-case ``number`` (1, 2, 6, 9 or 17) and compare it with the NASA tools.

    ``conventions`` (case 17 only): ``"model"`` (default) flies the DAVE-ML models as published
    with the project's rigid-body equations; ``"sim_06"`` reproduces the modelling choices the
    NASA tool's history reveals (reference area pi (1.5 m)^2, a -1/2 dI/dt (w - w_E) moment), to
    show that they explain the difference -- see :class:`~.bodies.TwoStageRocket`.
    ``atmosphere``: ``"us76"`` (default, the exact standard) or a NASA tool's table lookup,
    ``"sim_01"`` (1 km nodes) or ``"sim_02"`` (500 m nodes) -- see :func:`tool_atmosphere`.
    ``density``: optional callable altitude (m) -> air density (kg/m^3) replacing the atmosphere
    (for studying the tools' atmosphere); not together with a tool ``atmosphere``.
    """
    if number not in SCENARIOS:
        raise ValueError(f"NESC case must be one of {', '.join(map(str, CASES))}, got {number!r}")
    if conventions not in CONVENTIONS:
        raise ValueError(f"conventions must be one of {CONVENTIONS}, got {conventions!r}")
    if atmosphere not in ATMOSPHERES:
        raise ValueError(f"atmosphere must be one of {ATMOSPHERES}, got {atmosphere!r}")
    if density is not None and atmosphere != "us76":
        raise ValueError("give either density= or a tool atmosphere=, not both")
    scenario = SCENARIOS[number]
    data_dir = Path(data_dir) if data_dir is not None else default_data_dir()
    if atmosphere != "us76":
        density = tool_atmosphere(atmosphere).density
    density = density or us76_density
    references = [load_reference(tool, data_dir) for tool in scenario.tools]
    times = references[0]["time"]
    if abs(times[-1] - scenario.duration) > 1e-3:
        raise ValueError(f"case {number}: the reference ends at {times[-1]} s, "
                         f"not at the scenario's {scenario.duration} s")
    for reference in references[1:]:
        if reference["time"].shape != times.shape or np.max(np.abs(reference["time"] - times)) > 1e-6:
            raise ValueError(f"case {number}: the tools' time stamps differ")
    earth = NESC_EARTH
    rigid_body = RigidBody(earth)
    start = time.perf_counter()
    if scenario.vehicle == "two-stage rocket":
        states, events = fly_two_stage(scenario, earth, times, rigid_body, data_dir,
                                       conventions, density)
        options = {"conventions": conventions}
    else:
        states, events = fly_ballistic(scenario, earth, times, rigid_body, density)
        options = {}
    if atmosphere != "us76":
        options["atmosphere"] = f"{atmosphere} table"
    run_time = time.perf_counter() - start

    quantities, final_checks = compare_with_tools(states, times, references, earth,
                                                  final_values=number == 17)
    return CaseComparison(number, scenario.title, scenario.tools, quantities, final_checks,
                          run_time, events, options)
