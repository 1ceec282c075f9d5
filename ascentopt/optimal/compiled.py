"""Compiled per-point derivative functions, cached on disk, checked before every load.

The per-point Jacobian and Hessian of :mod:`ascentopt.optimal.derivatives` are evaluated at every
collocation point at every Ipopt iteration. As C (CasADi's code generator, compiled with the system
C compiler) they run several times faster than in CasADi's SX virtual machine. Compiling takes
seconds, so each library is kept in a cache directory and loaded by every later solve with the same
models, without building the derivative graphs.

What keeps a wrong library out (``casadi.external`` dlopens the file: a truncated library can kill
the process with SIGBUS, another vehicle's computes other derivatives without a sign):

- the key is the SHA-256 of everything that determines the library: the caller's key (what the
  functions are derived from and the code deriving them), the function names, the compiler (path
  and first line of ``--version``), the flags, CasADi's version and the platform;
- beside each library ``point_<key>.so`` a manifest ``point_<key>.json`` holds the full key, the
  library's size and SHA-256, the function names and the versions. Before loading, the manifest
  must match the key and the file its size and checksum; a library that fails (or has no
  manifest) is removed and rebuilt, with a warning saying why. Nothing unchecked is loaded;
- a new library is compared with the SX functions it was compiled from at a fixed input (typical
  values from the caller where it gives them) before it is published. A cache hit relies on the
  manifest instead: the SX functions would have to be built first, which costs as much as the
  cache saves;
- the library is compiled in a private directory, renamed into place, and the manifest written
  after it (temporary file and rename), under a lock on ``point_<key>.lock``: concurrent solves
  compile it once and never see a half-written library or a manifest of another build.

After each build the directory is pruned: libraries not used for 90 days (a load touches the file)
and all but the newest 64 are removed with their manifests, only files untouched for a minute, so
never one that another process is about to load.

Settings (environment): ``ASCENTOPT_COMPILE=0`` turns it off (the SX functions run as they are,
same results to rounding); ``ASCENTOPT_CACHE`` chooses the directory (default
``$XDG_CACHE_HOME/ascentopt`` or ``~/.cache/ascentopt``); ``CC`` the compiler (default ``cc``, else
``gcc``, else ``clang``). Without a working compiler or a writable cache the functions run
uncompiled, with one warning. Timings and the flags: docs/design-notes.md#compiled-derivatives.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
import warnings
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np

from ..jsonio import write_json

try:
    import fcntl
except ImportError:                     # not POSIX: no lock, the checks still hold
    fcntl = None  # type: ignore[assignment]

#: compiler flags: -O1, as fast to run as -O2 and faster to compile (docs/design-notes.md#compiled-derivatives)
_FLAGS = ("-O1", "-shared", "-fPIC")
_TIMEOUT_S = 300
#: version of the manifest and of what the key covers
_FORMAT = 1
#: pruning: keep at most this many libraries, none unused for longer, and remove nothing younger
_KEEP = 64
_MAX_AGE_S = 90 * 86400.0
_GRACE_S = 60.0
#: a lock, temporary file or build directory this old belongs to no running build (> _TIMEOUT_S)
_STALE_S = 3600.0
#: a manifest is a few hundred bytes: what is read of one at most
_MANIFEST_BYTES = 1 << 16
#: the compiled and the SX functions agree to rounding at the check's input
_CHECK_TOLERANCE = 1e-9
#: the warning given (once per process: the first reason the derivatives run uncompiled)
_warned: set[str] = set()


def enabled() -> bool:
    """False when ``ASCENTOPT_COMPILE`` is 0, false, no or off."""
    return os.environ.get("ASCENTOPT_COMPILE", "1").strip().lower() not in ("0", "false", "no", "off")


def cache_directory() -> Path:
    """Where the libraries are kept: ``ASCENTOPT_CACHE``, else the user's cache directory."""
    explicit = os.environ.get("ASCENTOPT_CACHE")
    if explicit:
        return Path(explicit)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "ascentopt"


def _compiler() -> str | None:
    named = os.environ.get("CC")
    if named:
        return shutil.which(named) or named
    for candidate in ("cc", "gcc", "clang"):
        found = shutil.which(candidate)
        if found:
            return found
    return None


@functools.cache
def _compiler_identity(compiler: str) -> str:
    """The compiler's path and the first line of its ``--version`` (once per process)."""
    try:
        run = subprocess.run([compiler, "--version"], capture_output=True, text=True, timeout=30, check=False)
    except (OSError, subprocess.SubprocessError) as exc:
        return f"{compiler} (no version: {type(exc).__name__})"
    lines = (run.stdout or run.stderr).strip().splitlines()
    return f"{compiler} ({lines[0].strip() if lines else f'exit status {run.returncode}'})"


def _context(compiler: str) -> dict[str, Any]:
    """What besides the caller's key determines a library. No Python ABI: the library is plain C
    that CasADi loads, its interface fixed by CasADi's version and the platform."""
    return {"format": _FORMAT, "compiler": _compiler_identity(compiler), "flags": list(_FLAGS),
            "casadi": ca.__version__, "machine": platform.machine(), "platform": sys.platform}


def _warn(message: str) -> None:
    if not _warned:
        warnings.warn(f"ascentopt: {message}; the NLP derivatives run uncompiled (slower, same results)",
                      RuntimeWarning, stacklevel=3)
        _warned.add(message)


@dataclass(frozen=True)
class _Entry:
    """The files of one library in the cache: named by the key's first 96 bits (the manifest
    holds all of it, and is checked)."""

    directory: Path
    key: str

    def path(self, suffix: str) -> Path:
        return self.directory / f"point_{self.key[:24]}{suffix}"

    @property
    def library(self) -> Path:
        return self.path(".so")

    @property
    def manifest(self) -> Path:
        return self.path(".json")

    def remove(self) -> None:
        """Remove the library and its manifest (gone already, or not removable: nothing to do)."""
        for path in (self.library, self.manifest):
            with contextlib.suppress(OSError):
                path.unlink(missing_ok=True)


def compiled(key: str, names: list[str], build: Callable[[], list[ca.Function]],
             probe: Sequence[np.ndarray | None] = ()) -> list[ca.Function]:
    """The functions ``build()`` makes (named ``names``), loaded from the compiled library cached
    under ``key`` (a string that determines them, e.g. what they are derived from and the code
    that derives them), compiled now if it is not there or fails its check, or as they are when
    compilation is off or not possible. With a good library in the cache ``build`` is not called
    at all: building the derivative graphs costs more than loading them.

    ``probe``: typical values of the functions' first inputs for the check of a new library (where
    the fixed input of :func:`_probe` would be meaningless, e.g. a unit of length of 1 m); the
    other inputs get that fixed input."""
    if not enabled():
        return build()
    compiler = _compiler()
    if compiler is None:
        _warn("no C compiler found (set CC, or ASCENTOPT_COMPILE=0 to silence this)")
        return build()
    context = _context(compiler)
    digest = hashlib.sha256(f"{json.dumps([context, names])}\n{key}".encode()).hexdigest()
    entry = _Entry(cache_directory(), digest)
    loaded, _ = _load(entry, names, context)
    if loaded is not None:
        return loaded
    functions: list[ca.Function] | None = None
    try:
        entry.directory.mkdir(parents=True, exist_ok=True)
        with _locked(entry):
            # under the lock: a concurrent solve may have built it, or be the one that left it incomplete
            loaded, suspect = _load(entry, names, context)
            if loaded is not None:
                return loaded
            if suspect is not None:
                warnings.warn(f"ascentopt: the compiled derivatives {entry.library} failed their check "
                              f"({suspect}); removed, compiling them again", RuntimeWarning, stacklevel=2)
                entry.remove()
            functions = build()
            failure = _publish(compiler, functions, entry, names, context, probe)
    except OSError as exc:
        _warn(f"writing the compiled-derivative cache {entry.directory} failed ({exc.strerror or exc})")
        return build() if functions is None else functions
    if failure is not None:
        _warn(failure)
        return functions
    _prune(entry.directory)
    loaded, suspect = _load(entry, names, context)
    if loaded is None:
        _warn(f"loading the compiled derivatives {entry.library} failed ({suspect or 'it is gone'})")
        return functions
    return loaded


def _load(entry: _Entry, names: list[str], context: dict[str, Any]) -> tuple[list[ca.Function] | None, str | None]:
    """(the functions, None) when the library passes its check and loads (and it is touched:
    used now); (None, why not) when it is there but fails; (None, None) when there is none."""
    try:
        if not entry.library.exists():
            return None, None
    except OSError:                         # a directory that cannot be searched: as if empty
        return None, None
    suspect = _check(entry, names, context)
    if suspect is not None:
        return None, suspect
    try:
        functions = [ca.external(name, str(entry.library)) for name in names]
    except RuntimeError as exc:
        return None, f"loading it failed: {_first_line(exc)}"
    with contextlib.suppress(OSError):
        os.utime(entry.library)
    return functions, None


def _first_line(exc: BaseException) -> str:
    lines = str(exc).strip().splitlines()
    return lines[0][:200] if lines else type(exc).__name__


def _check(entry: _Entry, names: list[str], context: dict[str, Any]) -> str | None:
    """Why the library may not be loaded (its manifest missing, of another key or build, or the
    file of another size or checksum), or None."""
    try:
        with entry.manifest.open("rb") as stream:
            manifest = json.loads(stream.read(_MANIFEST_BYTES).decode("utf-8"))
    except FileNotFoundError:
        return "it has no manifest"
    except (OSError, ValueError, RecursionError) as exc:     # UnicodeDecodeError is a ValueError
        return f"its manifest is unreadable ({type(exc).__name__})"
    if not isinstance(manifest, dict) or manifest.get("key") != entry.key:
        return "its manifest is of another key"
    if manifest.get("functions") != names or manifest.get("context") != context:
        return "its manifest names other functions or another build"
    try:
        with entry.library.open("rb") as stream:
            size = os.fstat(stream.fileno()).st_size
            if size != manifest.get("size"):
                return f"its size is {size} bytes, its manifest says {manifest.get('size')}"
            checksum = hashlib.file_digest(stream, "sha256").hexdigest()
    except OSError as exc:
        return f"it is unreadable ({exc.strerror or exc})"
    if checksum != manifest.get("sha256"):
        return "its SHA-256 differs from its manifest's"
    return None


@contextlib.contextmanager
def _locked(entry: _Entry) -> Iterator[None]:
    """An exclusive lock on the library's lock file while it is checked, built and published
    (no lock where there is no ``fcntl``, or the file system refuses it: the checks still hold)."""
    if fcntl is None:
        yield
        return
    descriptor = os.open(entry.path(".lock"), os.O_RDWR | os.O_CREAT, 0o644)
    try:
        with contextlib.suppress(OSError):
            fcntl.flock(descriptor, fcntl.LOCK_EX)
        with contextlib.suppress(OSError):
            os.utime(descriptor)             # in use: the prune leaves it
        yield
    finally:
        os.close(descriptor)


def _source(functions: list[ca.Function]) -> str:
    generator = ca.CodeGenerator("ascentopt_point", {"with_header": False})
    for function in functions:
        generator.add(function)
    return generator.dump()


def _publish(compiler: str, functions: list[ca.Function], entry: _Entry, names: list[str],
             context: dict[str, Any], probe: Sequence[np.ndarray | None]) -> str | None:
    """Compile ``functions`` into the entry's library, check it against them, rename it into
    place and write its manifest; None, or why it was not published."""
    with tempfile.TemporaryDirectory(prefix=".build-", dir=entry.directory) as work:
        Path(work, "point.c").write_text(_source(functions))
        try:
            # relative names: the library does not depend on the temporary directory's name
            subprocess.run([compiler, *_FLAGS, "point.c", "-o", "point.so", "-lm"], cwd=work, check=True,
                           capture_output=True, timeout=_TIMEOUT_S)
        except (OSError, subprocess.SubprocessError) as exc:
            return f"compiling the per-point derivatives failed ({exc})"
        built = Path(work, "point.so")
        try:
            disagreement = _disagreement(functions, [ca.external(name, str(built)) for name in names], probe)
        except RuntimeError as exc:
            return f"loading the compiled per-point derivatives failed ({_first_line(exc)})"
        if disagreement is not None:
            return f"the compiled per-point derivatives disagree with their SX functions ({disagreement})"
        with built.open("rb") as stream:
            size, checksum = os.fstat(stream.fileno()).st_size, hashlib.file_digest(stream, "sha256").hexdigest()
        os.replace(built, entry.library)
    try:
        write_json(entry.manifest, {"key": entry.key, "functions": names, "size": size, "sha256": checksum,
                                    "context": context})
    except OSError:
        entry.remove()
        raise
    return None


def _probe(rows: int, columns: int, seed: int) -> np.ndarray:
    """A fixed input of the check: values in [0.6, 1.4], none zero, none repeated."""
    k = np.arange(rows * columns, dtype=float) + 1.0 + 7.0 * seed
    return (0.6 + 0.8 * np.mod(k * 0.6180339887498949, 1.0)).reshape(columns, rows).T


def check_arguments(function: ca.Function, probe: Sequence[np.ndarray | None] = ()) -> list[np.ndarray]:
    """The inputs at which a new library is compared with ``function``: ``probe``'s values, the
    fixed :func:`_probe` for the others."""
    return [np.reshape(np.asarray(probe[i], dtype=float), function.size_in(i), order="F")
            if i < len(probe) and probe[i] is not None else _probe(*function.size_in(i), i)
            for i in range(function.n_in())]


def _disagreement(reference: list[ca.Function], candidate: list[ca.Function],
                  probe: Sequence[np.ndarray | None]) -> str | None:
    """Where the compiled functions differ from the SX ones at the check's input, beyond rounding
    (relative to each entry, and to the output's largest), or None."""
    for expected_function, function in zip(reference, candidate):
        arguments = check_arguments(expected_function, probe)
        expected, got = expected_function.call(arguments), function.call(arguments)
        for i, (e, g) in enumerate(zip(expected, got)):
            e, g = np.asarray(ca.DM(e).full()), np.asarray(ca.DM(g).full())
            finite = np.isfinite(e)
            if e.shape != g.shape or not np.array_equal(finite, np.isfinite(g)):
                return f"{function.name()} output {i}: shape or non-finite entries"
            scale = float(np.abs(e[finite]).max(initial=0.0))
            error = np.abs(e[finite] - g[finite])
            allowed = _CHECK_TOLERANCE * (np.abs(e[finite]) + 1e-3 * scale)
            if (error > allowed).any():
                return f"{function.name()} output {i}: difference up to {error.max():.3g}, largest entry {scale:.3g}"
    return None


def _prune(directory: Path, now: float | None = None) -> None:
    """Remove the libraries (with manifest and lock) beyond the newest ``_KEEP`` or unused for
    ``_MAX_AGE_S``, and what interrupted builds left; nothing touched in the last ``_GRACE_S``.
    Best effort: a file another process removed or cannot be removed is skipped."""
    now = time.time() if now is None else now
    try:
        entries = list(os.scandir(directory))
    except OSError:
        return
    ages: dict[str, float] = {}
    for item in entries:
        with contextlib.suppress(OSError):
            ages[item.name] = now - item.stat(follow_symlinks=False).st_mtime
    libraries = sorted((n for n in ages if n.startswith("point_") and n.endswith(".so")), key=ages.__getitem__)
    kept = {name[:-3] for rank, name in enumerate(libraries)
            if (rank < _KEEP and ages[name] <= _MAX_AGE_S) or ages[name] <= _GRACE_S}
    for name, age in ages.items():
        stem, _, suffix = name.rpartition(".")
        if name.startswith("point_") and suffix in ("so", "json", "lock") and stem not in kept:
            # an orphan manifest or lock may belong to a build in progress: those wait longer
            if age > (_GRACE_S if suffix == "so" or f"{stem}.so" in ages else _STALE_S):
                with contextlib.suppress(OSError):
                    (directory / name).unlink()
        elif name.startswith((".build-", ".point_")) and age > _STALE_S:
            with contextlib.suppress(OSError):
                if (directory / name).is_dir():
                    shutil.rmtree(directory / name, ignore_errors=True)
                else:
                    (directory / name).unlink()
