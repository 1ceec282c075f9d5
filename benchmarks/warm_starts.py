"""Warm starts versus the default guess.

    python benchmarks/warm_starts.py             # shipped missions + a 50-target sweep
    python benchmarks/warm_starts.py --sweep 0   # shipped missions only

Per shipped mission: Ipopt iterations, seconds and outcome with the default guess and with
each engineering warm start (Newton iterative design; the thesis's closed-loop law where it
applies). Then a sweep of circular targets (altitudes 200-1500 km, inclinations from the launch
latitude to 98 deg) with a free launch azimuth for the thesis's 400 km vehicle (Hsiao 2010 Table
5.1, maximum payload) or, with ``--vehicle delta_iii``, for Betts's Delta III (maximum final mass;
it reaches all but 1500 km at 98 deg, flown directly without a coast): success rate and
iterations of the default guess and of the Newton warm start, over all targets and over those the
vehicle can reach at all (see ``reachable``). A warm start whose Newton design did not converge
starts from the default guess (``ascentopt.engineering.warm_start.warm_start_guess``); the sweep counts those.
The sweep flies planar ascents at the azimuth of each inclination (``yaw_steering = false``);
``--yaw-steering`` frees the yaw instead. Each sweep point is solved in a worker process.
"""

from __future__ import annotations

import argparse
import copy
import time
import tomllib
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def attempt(problem, method: str):
    from ascentopt.engineering.warm_start import warm_start_guess
    from ascentopt.optimal.solve import solve
    t0 = time.perf_counter()
    try:
        guess, note = warm_start_guess(problem, method)
    except Exception as exc:  # noqa: BLE001 -- a benchmark row records why a method does not apply
        return {"method": method, "success": False, "iterations": 0, "seconds": time.perf_counter() - t0,
                "status": f"no warm start: {exc}", "fallback": False}
    result = solve(problem, guess=guess)
    # fallback: the method's design failed and the solve started from the default guess
    return {"method": method, "success": result.success, "iterations": result.iterations,
            "seconds": time.perf_counter() - t0, "status": result.status,
            "objective": result.objective if result.success else None, "fallback": note is not None}


def shipped(methods):
    from ascentopt import MissionProblem
    print(f"{'mission':<22}{'method':<13}{'ok':>4}{'iter':>6}{'seconds':>9}  objective")
    for path in sorted((ROOT / "problems").glob("*.toml")):
        problem = MissionProblem.from_toml(path)
        for method in methods:
            row = attempt(problem, method)
            objective = f"{row['objective']:.4f}" if row.get("objective") is not None else row["status"]
            if row["fallback"]:
                objective += " (the design failed: from the default guess)"
            print(f"{problem.name:<22}{method:<13}{'yes' if row['success'] else 'no':>4}{row['iterations']:>6}"
                  f"{row['seconds']:>9.2f}  {objective}", flush=True)


#: sweep vehicles: mission file and objective
VEHICLES = {"thesis_400km": "max-payload", "delta_iii": "max-final-mass"}


def sweep_data(vehicle: str) -> dict:
    return tomllib.loads((ROOT / "problems" / f"{vehicle}.toml").read_text())


def sweep_problem(altitude_km: float, inclination_deg: float, yaw_steering: bool = False,
                  vehicle: str = "thesis_400km", rate_limit_deg_s: float | None = None):
    """``vehicle``'s mission aimed at a circular orbit, free launch azimuth, its objective of
    VEHICLES; ``yaw_steering`` False: a planar ascent at the azimuth that reaches the inclination.
    ``rate_limit_deg_s``: attitude-rate limits instead of the file's. Delta III's file leaves them
    free (the default bound, 10 deg/s), as Betts does; to low orbits its fixed-duration burns give
    more energy than the orbit needs and that optimum wastes it in somersaults at the bound, which
    no mesh refinement resolves (777.8 km, 80.6 deg: still 930 m off after 10 refinements). With
    2 deg/s that point solves in 30 iterations (the GTO optimum peaks at 0.58 deg/s), but four
    others then end the same way, on arcs at the 2 deg/s limit."""
    from ascentopt import MissionProblem
    data = copy.deepcopy(sweep_data(vehicle))
    data["launch_site"].pop("azimuth_deg", None)
    data["launch_site"]["yaw_steering"] = yaw_steering
    data["target"] = {"kind": "circular", "altitude_km": altitude_km, "inclination_deg": inclination_deg}
    data["objective"] = {"kind": VEHICLES[vehicle]}
    if rate_limit_deg_s is not None:
        data.setdefault("path_limits", {}).update({"max_pitch_rate_deg_s": rate_limit_deg_s,
                                                   "max_yaw_rate_deg_s": rate_limit_deg_s})
    # a failing point gives up after 400 iterations (per NLP round) to keep the sweep short
    data.setdefault("solver", {})["max_iterations"] = 400
    return MissionProblem.from_dict(data)


def reachable(problem) -> bool:
    """Whether the vehicle reaches the target at all: Ipopt converges on the easiest version of the
    point -- a planar ascent at the launch azimuth of the target inclination (seed 001 eq. 15 with
    the rotating-Earth correction), inclination left free -- whether or not the re-integration
    then meets the mesh tolerance (an inaccurate optimum is still an ascent that reaches the
    orbit). Targets it cannot reach are outside the vehicle's envelope (the thesis 400 km
    vehicle: 26.7 kg to 1000 km due east, nothing at 1300 km), so their failure says nothing
    about the optimizer's robustness."""
    import math

    from ascentopt.optimal.azimuth import planar_problem
    from ascentopt.optimal.solve import solve
    from ascentopt.orbit import launch_azimuth_rotating
    earth, site, target = problem.earth, problem.launch_site, problem.target
    speed = math.sqrt(earth.mu / target.perigee_radius)
    azimuth = launch_azimuth_rotating(target.inclination, site.latitude, speed, earth.rotation_rate, earth.radius)
    from ascentopt.optimal.ipopt import CONVERGED_STATUSES
    return solve(planar_problem(problem, azimuth)).status in CONVERGED_STATUSES


def sweep_point(args):
    altitude, inclination, methods, yaw_steering, vehicle, rate_limit = args
    problem = sweep_problem(altitude, inclination, yaw_steering, vehicle, rate_limit)
    rows = [attempt(problem, m) for m in methods]
    return altitude, inclination, rows, any(r["success"] for r in rows) or reachable(problem)


def sweep(points: int, workers: int, methods=("default", "newton"), yaw_steering: bool = False,
          vehicle: str = "thesis_400km", rate_limit: float | None = None):
    altitudes = np.linspace(200.0, 1500.0, 10)
    latitude = round(sweep_data(vehicle)["launch_site"]["latitude_deg"], 1)
    inclinations = np.linspace(max(latitude, 22.5), 98.0, 5)
    grid = [(float(a), float(i), methods, yaw_steering, vehicle, rate_limit)
            for a in altitudes for i in inclinations][:points]
    print(f"\nsweep: {len(grid)} circular targets, {vehicle} vehicle, free azimuth "
          f"({'with' if yaw_steering else 'no'} yaw steering), {VEHICLES[vehicle]}"
          + (f", attitude rates <= {rate_limit:g} deg/s" if rate_limit is not None else ""))
    totals = {m: [0, []] for m in methods}
    fallbacks = dict.fromkeys(methods, 0)
    reachable_count = 0
    with ProcessPoolExecutor(workers) as pool:
        for altitude, inclination, rows, within in pool.map(sweep_point, grid):
            reachable_count += within
            line = [f"{altitude:7.1f} km {inclination:5.1f} deg{'' if within else ' (beyond the vehicle)'}"]
            for row in rows:
                totals[row["method"]][0] += row["success"]
                fallbacks[row["method"]] += row["fallback"]
                if row["success"]:
                    totals[row["method"]][1].append(row["iterations"])
                start = " from the default guess: the design failed" if row["fallback"] else ""
                line.append(f"{row['method']}: {'ok' if row['success'] else row['status']} "
                            f"({row['iterations']} it{start})")
            print("  " + "  ".join(line), flush=True)
    print(f"{reachable_count} of {len(grid)} targets are within the vehicle's reach (see reachable())")
    for method, (ok, iterations) in totals.items():
        median = np.median(iterations) if iterations else float("nan")
        designs = "" if method == "default" else (f"; its design failed on {fallbacks[method]} "
                                                  "targets, which then started from the default guess")
        print(f"{method}: {ok}/{len(grid)} succeeded, {ok}/{reachable_count} of the reachable "
              f"({100 * ok / max(reachable_count, 1):.0f} %), median iterations {median:.0f}{designs}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sweep", type=int, default=50, help="number of sweep targets (0: none)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--sweep-methods", default="default,newton", help="starts tried at every sweep point")
    parser.add_argument("--skip-shipped", action="store_true", help="only the sweep")
    parser.add_argument("--vehicle", choices=sorted(VEHICLES), default="thesis_400km",
                        help="the vehicle of the sweep")
    parser.add_argument("--rate-limit", type=float, default=None, metavar="DEG_S",
                        help="pitch and yaw rate limits of the sweep missions (default: the file's)")
    parser.add_argument("--yaw-steering", action="store_true",
                        help="sweep with yaw steering (one NLP with the yaw free) instead of planar ascents")
    args = parser.parse_args()
    methods = ["default", "newton"]
    try:
        import ascentopt.engineering.closed_loop  # noqa: F401
        methods.append("closed-loop")
    except ImportError:
        pass
    if not args.skip_shipped:
        shipped(methods)
    if args.sweep:
        sweep(args.sweep, args.workers, tuple(args.sweep_methods.split(",")), args.yaw_steering, args.vehicle,
              args.rate_limit)


if __name__ == "__main__":
    main()
