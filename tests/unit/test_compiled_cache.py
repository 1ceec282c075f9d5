"""The compiled-derivative cache (ascentopt.optimal.compiled) checks a library before loading it.

Issue 14: another vehicle's library copied over this vehicle's cache file made thesis_300km report
"optimal ascent found" at 74.24 kg (its optimum: 85.98 kg, tests/regression/test_thesis_optimum.py),
and a library cut to 50 % or 90 % of its size killed every later run with SIGBUS. Every case here
must end in the right numbers: a clean run's (same library, same bits), or for the uncompiled
fallback the same optimum to rounding. Solves run in subprocesses (a SIGBUS shows as a negative
return code), on Delta III with 8 intervals and no refinement (the smallest mission that builds
the derivatives: one library, seconds), each with its own empty or copied ASCENTOPT_CACHE. The
mechanism (key, manifest, functional check, prune) is tested in process on one-line functions.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import time
import warnings
from pathlib import Path

import casadi as ca
import pytest

from ascentopt.optimal import compiled as compiled_module

from ..conftest import PROBLEMS, ROOT

pytestmark = pytest.mark.skipif(compiled_module._compiler() is None, reason="no C compiler on this machine")

#: solves the mission in argv[1] (8 intervals, no refinement) and prints its numbers as JSON
_SOLVE = """
import json, sys, warnings
from ascentopt import MissionProblem, solve
result = solve(MissionProblem.from_toml(sys.argv[1]), intervals=8, refine=False)
print(json.dumps({"status": result.status, "objective": result.objective, "final_mass": result.final_mass,
                  "iterations": result.iterations}))
"""

DELTA = PROBLEMS / "delta_iii.toml"


def _run(mission: Path, cache: Path, *extra: str) -> subprocess.CompletedProcess:
    return subprocess.run(_command(mission, *extra), env=_env(cache), cwd=ROOT, capture_output=True, text=True,
                          timeout=600, check=False)


def _command(mission: Path, *extra: str) -> list[str]:
    return [sys.executable, *extra, "-c", _SOLVE, str(mission)]


def _env(cache: Path) -> dict[str, str]:
    env = dict(os.environ, ASCENTOPT_CACHE=str(cache), PYTHONPATH=str(ROOT))
    env.pop("ASCENTOPT_COMPILE", None)
    return env


def _numbers(run: subprocess.CompletedProcess) -> dict:
    # a negative return code is a signal (SIGBUS -7, SIGSEGV -11): the crash this cache must prevent
    assert run.returncode == 0, f"return code {run.returncode}\n{run.stderr[-2000:]}"
    return json.loads(run.stdout.strip().splitlines()[-1])


def _libraries(cache: Path) -> list[Path]:
    return sorted(cache.glob("point_*.so"))


def _assert_verified(library: Path) -> None:
    """The library has a manifest whose size and SHA-256 are the file's (hashlib, independently)."""
    manifest = json.loads(library.with_suffix(".json").read_text())
    data = library.read_bytes()
    assert manifest["size"] == len(data)
    assert manifest["sha256"] == hashlib.sha256(data).hexdigest()
    assert len(manifest["key"]) == 64 and library.name == f"point_{manifest['key'][:24]}.so"


@pytest.fixture(scope="module")
def clean(tmp_path_factory):
    """Delta III solved into an empty cache: its numbers and the cache (one library)."""
    cache = tmp_path_factory.mktemp("clean") / "cache"
    numbers = _numbers(_run(DELTA, cache))
    assert len(_libraries(cache)) == 1
    return numbers, cache


@pytest.fixture(scope="module")
def foreign(tmp_path_factory):
    """The library of another vehicle with the same function names: Delta III with a drag
    coefficient of 0.7 for 0.5 (other derivatives, the same point_jacobian_burn and
    point_hessian_burn, the same size)."""
    folder = tmp_path_factory.mktemp("foreign")
    mission = folder / "draggy.toml"
    text = DELTA.read_text()
    assert "drag_coefficient = 0.5" in text
    mission.write_text(text.replace("drag_coefficient = 0.5", "drag_coefficient = 0.7"))
    cache = folder / "cache"
    _numbers(_run(mission, cache))
    (library,) = _libraries(cache)
    return library


def _copied(clean_cache: Path, tmp_path: Path) -> tuple[Path, Path]:
    cache = tmp_path / "cache"
    shutil.copytree(clean_cache, cache)
    (library,) = _libraries(cache)
    return cache, library


@pytest.mark.parametrize("with_manifest", [False, True])
def test_a_foreign_library_is_rebuilt(clean, foreign, tmp_path, with_manifest):
    numbers, clean_cache = clean
    cache, library = _copied(clean_cache, tmp_path)
    shutil.copyfile(foreign, library)
    if with_manifest:
        shutil.copyfile(foreign.with_suffix(".json"), library.with_suffix(".json"))
    run = _run(DELTA, cache)
    assert _numbers(run) == numbers
    assert run.stderr.count("failed their check") == 1
    assert ("its manifest is of another key" if with_manifest else "its SHA-256 differs") in run.stderr
    _assert_verified(library)
    assert library.read_bytes() != foreign.read_bytes()
    again = _run(DELTA, cache)                 # repaired: no warning the next time
    assert _numbers(again) == numbers and "RuntimeWarning" not in again.stderr


@pytest.mark.parametrize("fraction", [0.5, 0.9])
def test_a_truncated_library_is_rebuilt_without_a_crash(clean, tmp_path, fraction):
    numbers, clean_cache = clean
    cache, library = _copied(clean_cache, tmp_path)
    size = library.stat().st_size
    os.truncate(library, int(size * fraction))
    run = _run(DELTA, cache)
    assert _numbers(run) == numbers
    assert f"its size is {int(size * fraction)} bytes, its manifest says {size}" in run.stderr
    _assert_verified(library)
    assert library.stat().st_size == size


def test_an_unwritable_cache_runs_uncompiled_with_one_warning(clean, tmp_path):
    numbers, _ = clean
    blocker = tmp_path / "a file"
    blocker.write_text("not a directory")
    run = _run(DELTA, blocker / "cache")
    result = _numbers(run)
    assert run.stderr.count("RuntimeWarning") == 1 and "run uncompiled" in run.stderr
    # the SX virtual machine: the same derivatives to rounding, the same optimum
    assert result["status"] == numbers["status"] and result["iterations"] == numbers["iterations"]
    assert result["objective"] == pytest.approx(numbers["objective"], rel=1e-9)


def test_concurrent_solves_build_one_library(clean, tmp_path):
    """Two solves start at once into an empty cache: both right, one library, its manifest true."""
    numbers, _ = clean
    cache = tmp_path / "cache"
    runs = [subprocess.Popen(_command(DELTA), env=_env(cache), cwd=ROOT, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True) for _ in range(2)]
    for process in runs:
        stdout, stderr = process.communicate(timeout=600)
        assert _numbers(subprocess.CompletedProcess(process.args, process.returncode, stdout, stderr)) == numbers
        assert "RuntimeWarning" not in stderr
    (library,) = _libraries(cache)
    _assert_verified(library)
    assert not [p for p in cache.iterdir() if p.name.startswith(".")]     # no temporary left


@pytest.mark.slow
def test_thesis_reproducer_another_vehicles_library(clean, tmp_path):
    """The issue's reproducer: Delta III's library copied over thesis_300km's burn library."""
    from tests.regression.test_thesis_optimum import PAYLOAD_300KM
    _, clean_cache = clean
    cache = tmp_path / "cache"

    def solve_thesis() -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, "-m", "ascentopt", "solve", str(PROBLEMS / "thesis_300km.toml")],
                              env=_env(cache), cwd=ROOT, capture_output=True, text=True, timeout=900, check=False)
    first = solve_thesis()
    assert first.returncode == 0, first.stderr
    (delta_library,) = _libraries(clean_cache)
    burn = [p for p in _libraries(cache) if "point_jacobian_burn" in p.with_suffix(".json").read_text()]
    assert len(burn) == 1
    shutil.copyfile(delta_library, burn[0])
    shutil.copyfile(delta_library.with_suffix(".json"), burn[0].with_suffix(".json"))
    run = solve_thesis()
    assert run.returncode == 0, run.stderr
    assert "optimal ascent found" in run.stdout and "failed their check" in run.stderr
    payload = float(run.stdout.split(" payload ")[1].split(" kg")[0])
    assert payload == pytest.approx(PAYLOAD_300KM, abs=0.3)


# -- the mechanism, in process, on one-line functions ------------------------------------------

X = ca.SX.sym("x", 2)


@pytest.fixture
def cache(monkeypatch, tmp_path):
    monkeypatch.setenv("ASCENTOPT_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("ASCENTOPT_COMPILE", raising=False)
    monkeypatch.setattr(compiled_module, "_warned", set())
    return tmp_path / "cache"


class Builder:
    """Counts the calls of ``build``; x * x, or x * x * x with ``cube``."""

    def __init__(self, name: str = "square", cube: bool = False) -> None:
        self.name, self.cube, self.calls = name, cube, 0

    def __call__(self) -> list[ca.Function]:
        self.calls += 1
        return [ca.Function(self.name, [X], [X * X * X if self.cube else X * X])]


def _value(functions: list[ca.Function]) -> float:
    return float(functions[0](ca.DM([3.0, 0.0]))[0])


def _replace(path: Path, data: bytes) -> None:
    """Write ``data`` as a new file at ``path`` (a new inode: this process may have the old one
    mapped, and writing into it in place would change the code it runs)."""
    staged = path.with_name(path.name + ".staged")
    staged.write_bytes(data)
    os.replace(staged, path)


def test_a_library_is_built_once_with_its_manifest(cache):
    build = Builder()
    first = compiled_module.compiled("key", ["square"], build)
    assert build.calls == 1 and first[0].class_name() == "External" and _value(first) == 9.0
    (library,) = _libraries(cache)
    _assert_verified(library)
    manifest = json.loads(library.with_suffix(".json").read_text())
    assert manifest["functions"] == ["square"] and manifest["context"]["casadi"] == ca.__version__
    again = compiled_module.compiled("key", ["square"], build)
    assert build.calls == 1 and _value(again) == 9.0


@pytest.mark.parametrize("change", ["flags", "casadi", "machine", "compiler", "key"])
def test_the_key_covers_the_build(cache, monkeypatch, change):
    build = Builder()
    compiled_module.compiled("key", ["square"], build)
    key = "key"
    if change == "flags":
        monkeypatch.setattr(compiled_module, "_FLAGS", ("-O2", "-shared", "-fPIC"))
    elif change == "casadi":
        monkeypatch.setattr(ca, "__version__", "0.0.1")
    elif change == "machine":
        monkeypatch.setattr(compiled_module.platform, "machine", lambda: "another-machine")
    elif change == "compiler":
        monkeypatch.setattr(compiled_module, "_compiler_identity", lambda compiler: "another compiler 1.0")
    else:
        key = "another key"
    compiled_module.compiled(key, ["square"], build)
    assert build.calls == 2 and len(_libraries(cache)) == 2


def test_the_compiler_identity_is_its_version_line():
    compiler = compiled_module._compiler()
    first_line = subprocess.run([compiler, "--version"], capture_output=True, text=True,
                                check=True).stdout.splitlines()[0]
    assert compiled_module._compiler_identity(compiler) == f"{compiler} ({first_line.strip()})"


@pytest.mark.parametrize("with_manifest", [False, True])
def test_a_foreign_library_is_never_loaded(cache, with_manifest):
    compiled_module.compiled("cube key", ["square"], Builder(cube=True))   # same name, other function
    (cube_library,) = _libraries(cache)
    build = Builder()
    compiled_module.compiled("key", ["square"], build)
    (square_library,) = set(_libraries(cache)) - {cube_library}
    _replace(square_library, cube_library.read_bytes())
    if with_manifest:
        _replace(square_library.with_suffix(".json"), cube_library.with_suffix(".json").read_bytes())
    with pytest.warns(RuntimeWarning, match="failed their check"):
        functions = compiled_module.compiled("key", ["square"], build)
    assert build.calls == 2 and _value(functions) == 9.0
    _assert_verified(square_library)


@pytest.mark.parametrize(("damage", "reason"), [
    ("checksum", "SHA-256 differs"),
    ("byte", "SHA-256 differs"),          # same size, one byte changed
    ("manifest gone", "no manifest"),
    ("manifest garbage", "manifest is unreadable"),
    ("manifest nested", "manifest is unreadable"),   # json.loads: RecursionError
    ("names", "other functions"),
])
def test_a_damaged_library_or_manifest_is_rebuilt(cache, damage, reason):
    build = Builder()
    compiled_module.compiled("key", ["square"], build)
    (library,) = _libraries(cache)
    manifest_path = library.with_suffix(".json")
    manifest = json.loads(manifest_path.read_text())
    if damage == "checksum":
        manifest["sha256"] = "0" * 64
    elif damage == "names":
        manifest["functions"] = ["cube"]
    if damage == "byte":
        data = bytearray(library.read_bytes())
        data[len(data) // 2] ^= 0xFF
        _replace(library, bytes(data))
    elif damage == "manifest gone":
        manifest_path.unlink()
    elif damage == "manifest garbage":
        _replace(manifest_path, b"{not json")
    elif damage == "manifest nested":
        _replace(manifest_path, b"[" * 60000)
    else:
        _replace(manifest_path, json.dumps(manifest).encode())
    with pytest.warns(RuntimeWarning, match=reason):
        functions = compiled_module.compiled("key", ["square"], build)
    assert build.calls == 2 and _value(functions) == 9.0
    _assert_verified(library)


def test_a_library_that_disagrees_with_its_functions_is_not_published(cache, monkeypatch):
    """After compiling, the library is evaluated against the SX functions at a fixed input: C of
    another function under the same name (a miscompilation, in effect) is caught."""
    wrong = Builder(cube=True)()
    source = compiled_module._source(wrong)
    monkeypatch.setattr(compiled_module, "_source", lambda functions: source)
    build = Builder()
    with pytest.warns(RuntimeWarning, match="disagree with their SX functions"):
        functions = compiled_module.compiled("key", ["square"], build)
    assert functions[0].class_name() == "SXFunction" and _value(functions) == 9.0
    assert _libraries(cache) == []


def test_the_check_input_gives_finite_derivatives_of_the_mission(monkeypatch):
    """The functional check is not vacuous on the real functions: at its input the Delta III
    burn derivatives are finite and not all zero (agreeing NaN for NaN would prove nothing)."""
    import numpy as np

    from ascentopt.optimal import derivatives

    from .test_structured_derivatives import _nlp
    seen: list[tuple[ca.Function, list]] = []

    def record(key, names, build, probe=()):
        functions = build()
        seen.extend((function, list(probe)) for function in functions)
        return functions
    monkeypatch.setattr(derivatives, "compiled", record)
    monkeypatch.setattr(derivatives._PointDerivatives, "_cache", {})
    _, nlp, _ = _nlp("delta_iii.toml", "hermite-simpson")
    derivatives.structured_derivatives(nlp)
    assert [f.name() for f, _ in seen] == ["point_jacobian_burn", "point_hessian_burn"]
    for function, probe in seen:
        for output in function.call(compiled_module.check_arguments(function, probe)):
            values = np.asarray(ca.DM(output).full())
            assert np.isfinite(values).all() and np.count_nonzero(values) >= 6


def test_loading_touches_the_library(cache):
    build = Builder()
    compiled_module.compiled("key", ["square"], build)
    (library,) = _libraries(cache)
    old = time.time() - 10 * 86400
    os.utime(library, (old, old))
    compiled_module.compiled("key", ["square"], build)
    assert build.calls == 1 and library.stat().st_mtime > time.time() - 60


#: compiled() of x * x in a process of its own, the build slowed down (so two overlap); prints
#: whether it built and the value at 3
_CONCURRENT = """
import json, sys, time
import casadi as ca
from ascentopt.optimal import compiled
if sys.argv[1] == "unlocked":
    compiled.fcntl = None
x = ca.SX.sym("x", 2)
built = []
def build():
    built.append(True)
    time.sleep(1.0)
    return [ca.Function("square", [x], [x * x])]
functions = compiled.compiled("concurrent key", ["square"], build)
print(json.dumps({"built": bool(built), "class": functions[0].class_name(),
                  "value": float(functions[0](ca.DM([3.0, 0.0]))[0])}))
"""


@pytest.mark.parametrize("locking", ["locked", "unlocked"])
def test_concurrent_builds_of_one_library(tmp_path, locking):
    """Two processes build one library into an empty cache at once: with the lock one compiles
    and the other loads its library; without it (no fcntl) both compile, and still neither sees a
    half-written library or loads one that fails its check."""
    cache = tmp_path / "cache"
    runs = [subprocess.Popen([sys.executable, "-c", _CONCURRENT, locking], env=_env(cache), cwd=ROOT,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    reports = []
    for process in runs:
        stdout, stderr = process.communicate(timeout=300)
        assert process.returncode == 0, stderr
        reports.append(json.loads(stdout))
    assert all(r["value"] == 9.0 for r in reports)
    if locking == "locked":
        assert sorted(r["built"] for r in reports) == [False, True]
        assert all(r["class"] == "External" for r in reports)
    (library,) = _libraries(cache)
    _assert_verified(library)


def _file(directory: Path, name: str, age_s: float, now: float) -> Path:
    path = directory / name
    path.write_text("x")
    os.utime(path, (now - age_s, now - age_s))
    return path


def test_the_prune_keeps_the_newest_64_used_in_90_days(tmp_path):
    """The rule (issue 14's brief): at most 64 libraries, none unused for 90 days, nothing
    touched in the last minute removed; a manifest and lock go with their library; a lock,
    manifest or build folder with no library waits an hour (a build may be in progress)."""
    now = time.time()
    day = 86400.0
    # 70 libraries used 1..70 days ago, each with a manifest and a lock
    for k in range(70):
        for suffix in (".so", ".json", ".lock"):
            _file(tmp_path, f"point_{k:024d}{suffix}", (k + 1) * day, now)
    _file(tmp_path, "point_old_but_just_loaded.so", 30.0, now)         # newest: touched 30 s ago
    for k in range(3):                                                # unused for 100 days
        _file(tmp_path, f"point_ancient_{k}.so", 100 * day, now)
    _file(tmp_path, "point_orphan_young.lock", 600.0, now)              # a build in progress
    _file(tmp_path, "point_orphan_old.json", 2 * 3600.0, now)
    (tmp_path / ".build-stale").mkdir()
    os.utime(tmp_path / ".build-stale", (now - 2 * 3600.0, now - 2 * 3600.0))
    (tmp_path / ".build-running").mkdir()
    _file(tmp_path, "unrelated.txt", 1000 * day, now)
    compiled_module._prune(tmp_path, now)
    left = {p.name for p in tmp_path.iterdir()}
    libraries = sorted(n for n in left if n.endswith(".so"))
    # the one just loaded and the 63 newest of the 70 (1..63 days old)
    assert libraries == sorted(["point_old_but_just_loaded.so"] + [f"point_{k:024d}.so" for k in range(63)])
    for k in range(70):
        assert (f"point_{k:024d}.json" in left) == (k < 63) and (f"point_{k:024d}.lock" in left) == (k < 63)
    assert "point_orphan_young.lock" in left and "point_orphan_old.json" not in left
    assert ".build-stale" not in left and ".build-running" in left and "unrelated.txt" in left


def test_the_prune_removes_what_is_unused_for_90_days_even_among_the_newest(tmp_path):
    now = time.time()
    _file(tmp_path, "point_recent.so", 89 * 86400.0, now)
    _file(tmp_path, "point_stale.so", 91 * 86400.0, now)
    _file(tmp_path, "point_stale.json", 91 * 86400.0, now)
    compiled_module._prune(tmp_path, now)
    assert {p.name for p in tmp_path.iterdir()} == {"point_recent.so"}


def test_a_build_prunes_the_cache(cache):
    cache.mkdir(parents=True)
    now = time.time()
    _file(cache, "point_stale.so", 91 * 86400.0, now)
    compiled_module.compiled("key", ["square"], Builder())
    assert not (cache / "point_stale.so").exists() and len(_libraries(cache)) == 1


def test_without_a_compiler_the_functions_run_uncompiled(cache, monkeypatch, tmp_path):
    monkeypatch.setenv("CC", str(tmp_path / "no-such-compiler"))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        functions = compiled_module.compiled("key", ["square"], Builder())
    assert [str(w.message) for w in caught if "uncompiled" in str(w.message)] and len(caught) == 1
    assert functions[0].class_name() == "SXFunction" and _value(functions) == 9.0
