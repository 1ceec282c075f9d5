"""Figures are bare ``matplotlib.figure.Figure`` objects: importing ascentopt (or drawing with it)
never switches the caller's matplotlib backend, so a notebook keeps its inline backend."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
from matplotlib.figure import Figure

from ascentopt.plotting import ground_track_figure, new_figure, save_figure, trajectory_figure

ROOT = Path(__file__).resolve().parents[2]

#: every module that draws a figure (plus the package and the CLIs that call them)
FIGURE_MODULES = (
    "ascentopt", "ascentopt.plotting", "ascentopt.verification", "ascentopt.verification.plots",
    "ascentopt.studies.compare",
    "ascentopt.engineering.closed_loop", "ascentopt.engineering.newton", "ascentopt.studies",
    "ascentopt.studies.common", "ascentopt.studies.payload_map", "ascentopt.studies.split",
    "ascentopt.studies.sensitivities", "ascentopt.studies.fractions", "ascentopt.cli",
    "ascentopt.cli.studies", "ascentopt.cli.verify", "ascentopt.cli.design",
)

_SERIES = ("time", "altitude", "inertial_speed", "flight_path_angle", "pitch", "alpha", "dynamic_pressure",
           "axial_acceleration", "mass", "longitude", "latitude")


def _phases():
    t = np.linspace(0.0, 100.0, 21)
    return [SimpleNamespace(name=f"stage {k}", series={n: t if n == "time" else np.sin(t / 10 + k + i)
                                                       for i, n in enumerate(_SERIES)})
            for k in (1, 2)]


_CHILD = f"""
import importlib, json, sys
import numpy as np
from types import SimpleNamespace
import matplotlib
before = matplotlib.get_backend()
for name in {FIGURE_MODULES!r}:
    importlib.import_module(name)
after_import = matplotlib.get_backend()
from ascentopt.plotting import save_figure, trajectory_figure
t = np.linspace(0.0, 10.0, 5)
phase = SimpleNamespace(name="p", series={{n: t for n in {_SERIES!r}}})
save_figure(trajectory_figure([phase], "t"), sys.argv[1])
print(json.dumps({{"before": before, "after_import": after_import, "after_figure": matplotlib.get_backend(),
                  "pyplot": "matplotlib.pyplot" in sys.modules}}))
"""


def test_importing_and_drawing_keep_the_backend(tmp_path):
    env = dict(os.environ, MPLBACKEND="svg",
               PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    png = tmp_path / "t.png"
    out = subprocess.run([sys.executable, "-c", _CHILD, str(png)], env=env, cwd=ROOT, check=True,
                         capture_output=True, text=True).stdout
    state = json.loads(out.strip().splitlines()[-1])
    assert state["before"] == "svg"
    assert state["after_import"] == "svg" and state["after_figure"] == "svg"
    assert not state["pyplot"]                 # nothing imports pyplot: no figure manager, no backend
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"   # still a PNG, rendered with Agg by savefig


def test_figure_functions_return_bare_figures(tmp_path):
    for fig in (trajectory_figure(_phases(), "test"), ground_track_figure(_phases(), "test")):
        assert isinstance(fig, Figure)
        assert fig.canvas.manager is None         # not registered with pyplot: nothing to close
    fig, axes = new_figure(2, 2, figsize=(4, 3), sharex=True)
    assert isinstance(fig, Figure) and axes.shape == (2, 2)
    assert tuple(fig.get_size_inches()) == (4, 3)
    path = save_figure(fig, tmp_path / "grid.png", dpi=50)
    assert path == tmp_path / "grid.png" and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


_BACKEND_OR_PYPLOT = ("matplotlib.use(", "import matplotlib.pyplot", "from matplotlib import pyplot")


def test_no_module_uses_pyplot_or_switches_the_backend():
    # the figure functions import matplotlib lazily, inside their bodies: importing them (above)
    # would not run a ``matplotlib.use`` there, so the sources are checked too
    offenders = [f"{path.relative_to(ROOT)}:{n}" for path in sorted((ROOT / "ascentopt").rglob("*.py"))
                 for n, line in enumerate(path.read_text().splitlines(), 1)
                 if not line.lstrip().startswith("#") and any(bad in line for bad in _BACKEND_OR_PYPLOT)]
    assert not offenders, offenders
