"""Compiled per-point derivative functions, cached on disk.

The per-point Jacobian and Hessian of :mod:`ascentopt.optimal.derivatives` are evaluated at every
collocation point at every Ipopt iteration. As C (CasADi's code generator, compiled with the system
C compiler) they run several times faster than in CasADi's SX virtual machine. Compiling takes
seconds, so each library is kept in a cache directory under the hash of what determines it (the
point function it is derived from, the code that derives it, CasADi's version): the first solve
with a vehicle's models compiles, every later one (any mission over the same Earth, atmosphere and
aero table, any launch azimuth and stage) loads the library without building the derivative graphs.

Settings (environment):

- ``ASCENTOPT_COMPILE=0`` turns it off (the SX functions run as they are, same results to rounding);
- ``ASCENTOPT_CACHE`` chooses the directory (default ``$XDG_CACHE_HOME/ascentopt`` or
  ``~/.cache/ascentopt``);
- ``CC`` the compiler (default ``cc``, else ``gcc``, else ``clang``).

Without a working compiler (or writable cache) the functions run uncompiled, with one warning.
Timings and the compiler flags: docs/design-notes.md#compiled-derivatives.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
import warnings
from collections.abc import Callable
from pathlib import Path

import casadi as ca

#: compiler flags: -O1, as fast to run as -O2 and faster to compile (docs/design-notes.md#compiled-derivatives)
_FLAGS = ("-O1", "-shared", "-fPIC")
_TIMEOUT_S = 300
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


def _warn(message: str) -> None:
    if not _warned:
        warnings.warn(f"ascentopt: {message}; the NLP derivatives run uncompiled (slower, same results)",
                      RuntimeWarning, stacklevel=3)
        _warned.add(message)


def compiled(key: str, names: list[str], build: Callable[[], list[ca.Function]]) -> list[ca.Function]:
    """The functions ``build()`` makes (named ``names``), loaded from the compiled library cached
    under ``key`` (a string that determines them, e.g. a serialisation of what they are derived
    from and the code that derives them), compiled now if it is not there yet, or as they are
    when compilation is off or not possible. With the library in the cache ``build`` is not
    called at all: building the derivative graphs costs more than loading them."""
    if not enabled():
        return build()
    compiler = _compiler()
    if compiler is None:
        _warn("no C compiler found (set CC, or ASCENTOPT_COMPILE=0 to silence this)")
        return build()
    digest = hashlib.sha256((" ".join(_FLAGS) + "\n" + ca.__version__ + "\n" + key).encode()).hexdigest()[:24]
    library = cache_directory() / f"point_{digest}.so"
    if library.exists():
        loaded = _load(library, names)
        if loaded is not None:
            return loaded
    functions = build()
    generator = ca.CodeGenerator("ascentopt_point", {"with_header": False})
    for function in functions:
        generator.add(function)
    try:
        _build(compiler, generator.dump(), library)
    except (OSError, subprocess.SubprocessError) as exc:
        _warn(f"compiling the per-point derivatives failed ({exc})")
        return functions
    return _load(library, names) or functions


def _load(library: Path, names: list[str]) -> list[ca.Function] | None:
    try:
        return [ca.external(name, str(library)) for name in names]
    except RuntimeError as exc:
        _warn(f"loading {library} failed ({exc})")
        return None


def _build(compiler: str, source: str, library: Path) -> None:
    """Compile ``source`` into ``library``; written under a temporary name and renamed, so a
    concurrent solve never loads a half-written file."""
    library.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=library.parent) as work:
        c_file = Path(work) / "point.c"
        c_file.write_text(source)
        built = Path(work) / library.name
        subprocess.run([compiler, *_FLAGS, str(c_file), "-o", str(built), "-lm"], check=True,
                       capture_output=True, timeout=_TIMEOUT_S)
        os.replace(built, library)
