"""Sizing the last burn's flight-performance reserve from a Monte Carlo campaign."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .dispersions import input_key
from .statistics import describe

if TYPE_CHECKING:
    from ..mission.problem import MissionProblem
    from .campaign import MonteCarloResult

__all__ = ["propellant_needed", "size_propellant_reserve"]


def propellant_needed(problem: MissionProblem, sample: dict, reserve: float | None = None) -> float | None:
    """kg of last-burn propellant a flown sample needed beyond what the plan burns (None for a
    failed sample).

    A sample that burned out short of the target energy needed the plan's ``reserve`` (default:
    the mission's) plus the propellant that would have given the missing speed,
    dv = (target energy - energy) / speed, through the rocket equation at its burn-out mass and
    dispersed exhaust speed: m (exp(dv / c) - 1). One that cut off on the energy needed the
    reserve less the propellant it had left (negative: it had more than the plan's reserve).
    """
    if "insertion" not in sample:
        return None
    reserve = problem.propellant_reserve if reserve is None else reserve
    if sample.get("cutoff") != "burn-out":
        return reserve - sample["propellant_margin_kg"]
    insertion, inputs = sample["insertion"], sample.get("inputs", {})
    mu = problem.earth.mu
    shortfall = (-mu / (2 * problem.target.semi_major_axis) + mu / (2 * insertion["a_m"])) / insertion["speed_m_s"]
    thrust = flow = 0.0          # dispersed last burn: thrust x k_T, flow x k_T / k_I
    for name in problem.phases[-1].burning:
        element = problem.vehicle.element(name)
        k_thrust = 1.0 + inputs.get(input_key("thrust", name), 0.0)
        k_isp = 1.0 + inputs.get(input_key("isp", name), 0.0)
        thrust += element.vacuum_thrust * k_thrust
        flow += element.mass_flow * k_thrust / k_isp
    exhaust = thrust / flow
    return reserve + insertion["mass_kg"] * math.expm1(max(shortfall, 0.0) / exhaust)


def size_propellant_reserve(problem: MissionProblem, result: MonteCarloResult, sigmas: float = 3.0) -> dict:
    """A flight-performance reserve for the last burn from a campaign: statistics of every flown
    sample's :func:`propellant_needed` and the reserve that covers ``sigmas`` standard deviations
    above their mean (``reserve_kg``, not below zero), beside the empirical 99.7th percentile."""
    needed = [n for n in (propellant_needed(problem, s) for s in result.samples) if n is not None]
    if len(needed) < 2:
        raise ValueError("sizing a reserve needs at least two flown samples")
    stats = describe(needed)
    return {"samples": len(needed), "sigmas": float(sigmas), "mean_kg": stats["mean"],
            "std_kg": stats["std"], "max_kg": stats["max"],
            "percentile_99_7_kg": float(np.percentile(needed, 99.7)),
            "reserve_kg": max(stats["mean"] + sigmas * stats["std"], 0.0),
            "campaign_reserve_kg": problem.propellant_reserve}
