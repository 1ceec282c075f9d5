"""Coefficient models without a table: constant drag and no aerodynamics."""

from __future__ import annotations

import casadi

from ...errors import ModelError
from ...symbolic import Numeric
from ._common import _apply_elementwise, _require_finite, _require_positive, _show


class ConstantDrag:
    """Pure drag ``C_D`` along -v_rel, no lift, no moment (e.g. Betts's Delta III).

    In body axes a force -q S C_D v_rel/|v_rel| has ``C_A = C_D cos(alpha)`` and
    ``C_N = C_D sin(alpha)`` (then eq. 2.24 gives exactly -q S C_D v_rel/|v_rel|);
    ``C_m = 0``. Thrust state has no effect. Meant for point-mass use: the drag acts
    through the centre of mass (use a zero centre-of-mass offset).
    """

    def __init__(self, drag_coefficient: float, reference_area: float,
                 reference_length: float = 1.0) -> None:
        coefficient = _require_finite("drag_coefficient", drag_coefficient)
        if coefficient < 0.0:
            raise ModelError(f"drag_coefficient = {_show(drag_coefficient)}: must be >= 0")
        self.drag_coefficient = coefficient
        self.reference_area = _require_positive("reference_area", reference_area, " m^2")
        self.reference_length = _require_positive("reference_length", reference_length, " m")

    def coefficients(self, mach: Numeric, total_alpha: Numeric,
                     thrusting: Numeric = True) -> tuple[Numeric, Numeric, Numeric]:
        """``(C_D cos(alpha), C_D sin(alpha), 0)``, whatever the thrust."""
        drag = self.drag_coefficient

        def expression(_mach: Numeric, alpha: Numeric) -> tuple[Numeric, Numeric, Numeric]:
            return drag * casadi.cos(alpha), drag * casadi.sin(alpha), 0.0 * alpha

        return _apply_elementwise(expression, mach, total_alpha)

    def __repr__(self) -> str:
        return f"ConstantDrag(C_D = {self.drag_coefficient:g}, S = {self.reference_area:g} m^2)"


class NoAero:
    """No aerodynamic force or moment (vacuum problems)."""

    def __init__(self, reference_area: float = 1.0, reference_length: float = 1.0) -> None:
        self.reference_area = _require_positive("reference_area", reference_area, " m^2")
        self.reference_length = _require_positive("reference_length", reference_length, " m")

    def coefficients(self, mach: Numeric, total_alpha: Numeric,
                     thrusting: Numeric = True) -> tuple[Numeric, Numeric, Numeric]:
        """Zeros, shaped as ``total_alpha``."""
        def expression(_mach: Numeric, alpha: Numeric) -> tuple[Numeric, Numeric, Numeric]:
            zero = 0.0 * alpha
            return zero, zero, zero

        return _apply_elementwise(expression, mach, total_alpha)

    def __repr__(self) -> str:
        return "NoAero()"
