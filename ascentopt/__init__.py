"""ascentopt: optimal launch-vehicle ascent trajectories.

Load a mission, solve for the optimal ascent, inspect the result::

    import ascentopt
    problem = ascentopt.MissionProblem.from_toml("problems/delta_iii.toml")
    result = ascentopt.solve(problem)
    print(result.summary_text())
"""

from .errors import ModelError, ProblemError
from .mission.problem import MissionProblem
from .mission.summary import summarize
from .models.atmosphere import us76
from .optimal.ipopt import IpoptOptions
from .optimal.refinement import RefinementRule
from .optimal.solve import solve
from .results import AscentResult

__version__ = "0.1.0"

__all__ = [
    "AscentResult",
    "IpoptOptions",
    "MissionProblem",
    "ModelError",
    "ProblemError",
    "RefinementRule",
    "solve",
    "summarize",
    "us76",
    "__version__",
]
