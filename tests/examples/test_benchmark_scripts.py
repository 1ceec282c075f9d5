"""The benchmark scripts that are cheap enough to run here still run (their figures are quoted in
the README and the issue notes; they are not timed tests)."""

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def test_paired_benchmark_compares_two_checkouts():
    # this checkout against itself: one interleaved run of Delta III each
    out = subprocess.run([sys.executable, "benchmarks/paired.py", str(ROOT), "--runs", "1", "delta_iii"],
                         cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    row = next(line for line in out.stdout.splitlines() if line.startswith("delta_iii"))
    _, this_min, this_median, this_iter, other_min, other_median, other_iter, ratio = row.split()
    # the same solve on both sides: the same Ipopt iteration count, whatever it is; a sane one
    # (Delta III converges in a few dozen iterations; a run that hit the 1000-iteration cap is nonsense)
    assert this_iter == other_iter
    assert 1 <= int(this_iter) <= 200
    seconds = [float(s) for s in (this_min, this_median, other_min, other_median)]
    assert all(0.0 < s < 300.0 for s in seconds)
    # one run: fastest = median, and the printed ratio is other / this to the print's rounding
    assert this_min == this_median and other_min == other_median
    assert float(ratio) == pytest.approx(seconds[2] / seconds[0], rel=0.02, abs=0.01)


def test_paired_benchmark_rejects_a_folder_that_is_not_a_checkout(tmp_path):
    out = subprocess.run([sys.executable, "benchmarks/paired.py", str(tmp_path)], cwd=ROOT,
                         capture_output=True, text=True, timeout=60)
    assert out.returncode != 0 and "is not an ascentopt checkout" in out.stderr
