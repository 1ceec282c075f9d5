"""6-DOF speed: one thesis-vehicle ascent on one core, and a Monte Carlo on two.

    python benchmarks/sixdof_speed.py                 # 1000-sample Monte Carlo on 2 workers
    python benchmarks/sixdof_speed.py --runs 200      # a shorter Monte Carlo

Prints (after solving thesis_300km, not timed):
- the model build (CasADi graph + JIT compile of the RK4 step) once per process;
- one full 6-DOF ascent (lift-off to cut-off, rigid body + actuators + autopilot + guidance),
  best and median of repeated flights, as a real-time factor (flight time / wall time);
  target >= 200x;
- the Monte Carlo wall time on ``--workers`` local processes (default 2), including the pool
  start-up and the nominal flight; target < 120 s for 1000 samples on 2 cores; and the CPU time
  the workers used (what the run costs on otherwise idle cores).
Timings on a shared machine are noisy: compare within one run.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import time
from pathlib import Path

import ascentopt
from ascentopt.optimal.solve import solve
from ascentopt.simulate.autopilot import AttitudeHistory
from ascentopt.simulate.sixdof import SixDofSettings, SixDofSimulator
from ascentopt.verification import run_montecarlo

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=1000)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--flights", type=int, default=10, help="repeated single flights")
    args = parser.parse_args()

    problem = ascentopt.MissionProblem.from_toml(ROOT / "problems" / "thesis_300km.toml")
    t0 = time.perf_counter()
    result = solve(problem)
    print(f"thesis_300km solved in {time.perf_counter() - t0:.1f} s (not part of the benchmark): "
          f"payload {result.payload_mass:.2f} kg, insertion at {result.insertion.time:.1f} s")
    history = AttitudeHistory.from_result(result)

    t0 = time.perf_counter()
    simulator = SixDofSimulator(problem, history, SixDofSettings.from_problem(problem))
    flight = simulator.fly()
    print(f"model build + JIT compile + first flight: {time.perf_counter() - t0:.2f} s "
          f"(compiled step: {'yes' if simulator.model.compiled else 'no, interpreted'})")
    walls = []
    for _ in range(args.flights):
        t0 = time.perf_counter()
        flight = simulator.fly()
        walls.append(time.perf_counter() - t0)
    duration = flight.insertion.time
    print(f"one 6-DOF ascent ({duration:.1f} s of flight, {flight.steps} RK4 steps, one core): "
          f"best {min(walls) * 1e3:.0f} ms = {duration / min(walls):.0f}x real time, "
          f"median {statistics.median(walls) * 1e3:.0f} ms = "
          f"{duration / statistics.median(walls):.0f}x real time (target >= 200x)")

    t0 = time.perf_counter()
    cpu0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    outcome = run_montecarlo(problem, history=history, runs=args.runs, seed=0, workers=args.workers,
                             progress=True)
    wall = time.perf_counter() - t0
    cpu1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (cpu1.ru_utime + cpu1.ru_stime) - (cpu0.ru_utime + cpu0.ru_stime)
    print(f"Monte Carlo: {args.runs} samples on {args.workers} worker processes "
          f"({os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}): {wall:.1f} s wall"
          + (" (target < 120 s)" if args.runs == 1000 and args.workers == 2 else "")
          + f"; the workers used {cpu:.1f} CPU-s ({cpu / args.runs * 1e3:.0f} ms per sample), "
          f"i.e. {cpu / args.workers:.1f} s on {args.workers} otherwise idle cores")
    print(outcome.summary_text())


if __name__ == "__main__":
    main()
