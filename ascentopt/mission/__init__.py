"""The mission: the validated problem a mission file states (SI units, frozen), its summary and
the launch helpers every method shares."""

from .problem import MissionProblem

__all__ = ["MissionProblem"]
