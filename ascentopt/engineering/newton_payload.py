"""The payload capability of a Newton-designed program (:mod:`ascentopt.engineering.newton`).

A mission that asks for the largest payload is designed, with the Newton method, at the payload
the program can carry: the last burn's propellant used down to its flight-performance reserve.
That design is also the Newton warm start of such a mission (``ascentopt solve --warm-start
newton``): its masses are those of the optimum's neighbourhood, not of the file's payload.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

from .newton import NewtonResult, design_newton, propellant_margin

__all__ = ["PAYLOAD_MARGIN_TOLERANCE", "PAYLOAD_DESIGNS", "design_newton_max_payload"]

#: payload capability search: stop when the propellant margin is within this, kg
PAYLOAD_MARGIN_TOLERANCE = 0.05
#: ... or after this many Newton designs
PAYLOAD_DESIGNS = 8


def design_newton_max_payload(problem, **options) -> NewtonResult:
    """The Newton design that carries the most payload: the largest payload whose design still
    converges with the last burn's propellant used up to its reserve (``propellant_margin`` = 0
    within PAYLOAD_MARGIN_TOLERANCE). A secant iteration on the payload; each design starts from
    the previous one's unknowns. ``options`` go to :func:`design_newton` (not ``payload_mass``,
    ``initial``). The result's ``payload_search`` lists every design tried; if even the mission's
    own payload does not converge, that design is returned as it is."""
    started = time.perf_counter()
    search: list[dict] = []

    def design(payload: float, start: NewtonResult | None):
        initial = fpa = None
        if start is not None:     # its unknowns and its theta_1k* (which may come from a scan)
            initial = start.unknown_values
            fpa = start.targets["stage1_flight_path_angle_deg"]
        result = design_newton(problem, payload_mass=payload, initial=initial,
                               stage1_cutoff_fpa_deg=options.get("stage1_cutoff_fpa_deg", fpa),
                               **{k: v for k, v in options.items() if k != "stage1_cutoff_fpa_deg"})
        margin = propellant_margin(problem, result.flight) if result.flight is not None else None
        result = replace(result, propellant_margin_kg=margin)
        search.append({"payload_kg": payload, "converged": result.converged, "propellant_margin_kg": margin})
        return result

    def finish(result: NewtonResult) -> NewtonResult:
        message = result.message
        if result.converged:
            message += (f"; payload capability of this program {result.payload_kg:.2f} kg "
                        f"(propellant margin {result.propellant_margin_kg:.3f} kg, {len(search)} designs)")
        return replace(result, payload_search=search, run_seconds=time.perf_counter() - started,
                       message=message)

    best = design(problem.vehicle.payload_mass, None)
    if not best.converged:
        return finish(best)
    # aim inside: at zero margin the design sits on the edge of burn-out, where it may not converge
    goal = 0.5 * PAYLOAD_MARGIN_TOLERANCE
    previous, current, ceiling = None, best, math.inf     # ceiling: least payload that failed
    slope = None                                           # d(margin)/d(payload), < 0
    # a kg more payload costs the last burn about a kg of propellant on these vehicles: the first
    # step, then secant steps through the last two converged designs, kept below the ceiling
    trial_payload = current.payload_kg + 0.5 * (current.propellant_margin_kg - goal)
    while len(search) < PAYLOAD_DESIGNS and not 0.0 <= current.propellant_margin_kg <= PAYLOAD_MARGIN_TOLERANCE:
        if trial_payload >= ceiling:
            trial_payload = 0.5 * (current.payload_kg + ceiling)
        trial = design(max(trial_payload, 0.0), current)
        if not trial.converged:
            # out of reach at that payload: just below it (the secant aims close to the edge), or
            # half-way back to the last design without a slope
            ceiling = trial.payload_kg
            trial_payload = 0.5 * (current.payload_kg + ceiling)
            if slope is not None:
                trial_payload = max(trial_payload, ceiling + 4 * PAYLOAD_MARGIN_TOLERANCE / slope)
            continue
        previous, current = current, trial
        if current.propellant_margin_kg >= 0 and (not best.propellant_margin_kg >= 0
                                                  or current.payload_kg > best.payload_kg):
            best = current
        slope = ((current.propellant_margin_kg - previous.propellant_margin_kg)
                 / (current.payload_kg - previous.payload_kg))
        if not slope < 0:
            break
        trial_payload = current.payload_kg - (current.propellant_margin_kg - goal) / slope
    if best.propellant_margin_kg < 0 and current.propellant_margin_kg > best.propellant_margin_kg:
        best = current
    return finish(best)
