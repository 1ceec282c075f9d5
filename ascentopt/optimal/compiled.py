"""Compiled per-point derivative functions, cached on disk.

The per-point Jacobian and Hessian of :mod:`ascentopt.optimal.derivatives` are evaluated at
every collocation point at every Ipopt iteration. CasADi's SX virtual machine runs them; as C
(CasADi's code generator) compiled with the system C compiler they run about five times faster
(``benchmarks/solve_times.py`` prints both). Compiling takes about 2 s, so each library is kept in
a cache directory under the hash of its C source: the first solve with a vehicle's models compiles,
every later one (any mission over the same Earth, atmosphere and aero table, any launch azimuth
and stage) loads the library in milliseconds.

Settings (environment):

- ``ASCENTOPT_COMPILE=0`` turns it off (the SX functions run as they are, same results to rounding);
- ``ASCENTOPT_CACHE`` chooses the directory (default ``$XDG_CACHE_HOME/ascentopt`` or
  ``~/.cache/ascentopt``);
- ``CC`` the compiler (default ``cc``, else ``gcc``, else ``clang``).

Without a working compiler (or writable cache) the functions run uncompiled, with one warning.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
import warnings
from pathlib import Path

import casadi as ca

#: compiler flags: -O1 compiles the 1 MB sources (mostly B-spline coefficients) in ~2 s; -O2 is
#: 30 % slower to compile and no faster to run (measured on the thesis vehicle's Hessian)
_FLAGS = ("-O1", "-shared", "-fPIC")
_TIMEOUT_S = 300
_warned = False


def enabled() -> bool:
    return os.environ.get("ASCENTOPT_COMPILE", "1").strip().lower() not in ("0", "false", "no", "off")


def cache_directory() -> Path:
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
    global _warned
    if not _warned:
        warnings.warn(f"ascentopt: {message}; the NLP derivatives run uncompiled (slower, same results)",
                      RuntimeWarning, stacklevel=3)
        _warned = True


def compiled(functions: list[ca.Function]) -> list[ca.Function] | None:
    """The same functions from a compiled library (compiled now, or loaded from the cache), or
    None when compilation is off or not possible."""
    if not enabled():
        return None
    compiler = _compiler()
    if compiler is None:
        _warn("no C compiler found (set CC, or ASCENTOPT_COMPILE=0 to silence this)")
        return None
    generator = ca.CodeGenerator("ascentopt_point", {"with_header": False})
    for function in functions:
        generator.add(function)
    source = generator.dump()
    digest = hashlib.sha256((" ".join(_FLAGS) + "\n" + source).encode()).hexdigest()[:24]
    library = cache_directory() / f"point_{digest}.so"
    if not library.exists():
        try:
            _build(compiler, source, library)
        except (OSError, subprocess.SubprocessError) as exc:
            _warn(f"compiling the per-point derivatives failed ({exc})")
            return None
    try:
        return [ca.external(function.name(), str(library)) for function in functions]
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
