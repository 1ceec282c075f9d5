"""Exceptions raised for bad input.

Every message names the mission-file key path and the rule that was broken, e.g.
``vehicle.stages[1].propellant_mass: 9000 kg exceeds the stage mass 7100 kg``.
"""


class ProblemError(ValueError):
    """A mission file or mission object breaks a rule.

    ``path`` is the dotted key path (``vehicle.stages[1].propellant_mass``) or ``""``
    when the error concerns the whole file; ``rule`` is the human-readable rule.
    """

    def __init__(self, path: str, rule: str) -> None:
        self.path = path
        self.rule = rule
        super().__init__(f"{path}: {rule}" if path else rule)


class ModelError(ValueError):
    """A physics model was given parameters outside its domain (e.g. a negative scale height)."""
