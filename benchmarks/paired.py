"""End-to-end solve times of this checkout against another one, interleaved, with their ratio.

    git worktree add /tmp/before <revision>
    python benchmarks/paired.py /tmp/before                     # Delta III and thesis_300km
    python benchmarks/paired.py /tmp/before --runs 21 thesis_400km

On the shared 2-core machines the same solve varies by a factor 1.5 from minute to minute, so
two figures measured a few minutes apart say little. Here one worker process per checkout solves
each mission (load, build, solve, re-integration, as ``ascentopt solve`` does), once to warm up
and then ``--runs`` times, the two alternating (ABBA order), so both see the same noise. Printed
per mission: fastest and median seconds of each, Ipopt iterations, and the median of the paired
ratios other / this.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: one solve per line of stdin (a mission name); prints "seconds iterations"
_WORKER = """
import sys, time
import ascentopt
from ascentopt.optimal.solve import solve
for line in sys.stdin:
    t0 = time.perf_counter()
    result = solve(ascentopt.MissionProblem.from_toml(f"problems/{line.strip()}.toml"))
    print(f"{time.perf_counter() - t0:.5f} {result.iterations}", flush=True)
"""


class _Worker:
    def __init__(self, checkout: Path):
        self.process = subprocess.Popen([sys.executable, "-c", _WORKER], cwd=checkout, text=True,
                                        env={**os.environ, "PYTHONPATH": str(checkout)},
                                        stdin=subprocess.PIPE, stdout=subprocess.PIPE)

    def solve(self, mission: str) -> tuple[float, int]:
        self.process.stdin.write(mission + "\n")
        self.process.stdin.flush()
        line = self.process.stdout.readline()
        if not line:
            raise SystemExit(f"the worker in {self.process.args} stopped (see its error above)")
        seconds, iterations = line.split()
        return float(seconds), int(iterations)

    def close(self) -> None:
        self.process.stdin.close()
        self.process.wait()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("other", type=Path, help="the other checkout (e.g. a git worktree)")
    parser.add_argument("missions", nargs="*", default=["delta_iii", "thesis_300km"])
    parser.add_argument("--runs", type=int, default=15)
    args = parser.parse_intermixed_args()
    if not (args.other / "ascentopt").is_dir():
        raise SystemExit(f"{args.other} is not an ascentopt checkout (no ascentopt/ folder)")
    workers = {"this": _Worker(ROOT), "other": _Worker(args.other.resolve())}
    print(f"this checkout {ROOT} against {args.other}, {args.runs} interleaved runs")
    print(f"{'mission':<22}{'this min':>9}{'median':>8}{'iter':>6}{'other min':>11}{'median':>8}{'iter':>6}"
          f"{'other/this':>12}")
    try:
        for mission in args.missions:
            for worker in workers.values():
                worker.solve(mission)                       # imports, compiled derivatives, caches
            seconds = {name: [] for name in workers}
            iterations = {}
            for run in range(args.runs):
                order = ("this", "other") if run % 2 == 0 else ("other", "this")
                for name in order:
                    s, iterations[name] = workers[name].solve(mission)
                    seconds[name].append(s)
            ratio = statistics.median(o / t for o, t in zip(seconds["other"], seconds["this"]))
            this, other = seconds["this"], seconds["other"]
            print(f"{mission:<22}{min(this):>9.3f}{statistics.median(this):>8.3f}{iterations['this']:>6}"
                  f"{min(other):>11.3f}{statistics.median(other):>8.3f}{iterations['other']:>6}{ratio:>12.2f}")
    finally:
        for worker in workers.values():
            worker.close()


if __name__ == "__main__":
    main()
