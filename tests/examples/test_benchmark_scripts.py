"""The benchmark scripts that are cheap enough to run here still run (their figures are quoted in
the README and the issue notes; they are not timed tests)."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_paired_benchmark_compares_two_checkouts():
    # this checkout against itself: one interleaved run of Delta III each
    out = subprocess.run([sys.executable, "benchmarks/paired.py", str(ROOT), "--runs", "1", "delta_iii"],
                         cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    row = next(line for line in out.stdout.splitlines() if line.startswith("delta_iii"))
    fields = row.split()
    assert fields[3] == fields[6] == "19"          # the same solve: the same Ipopt iterations
    assert float(fields[7]) > 0


def test_paired_benchmark_rejects_a_folder_that_is_not_a_checkout(tmp_path):
    out = subprocess.run([sys.executable, "benchmarks/paired.py", str(tmp_path)], cwd=ROOT,
                         capture_output=True, text=True, timeout=60)
    assert out.returncode != 0 and "is not an ascentopt checkout" in out.stderr
