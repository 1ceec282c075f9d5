"""Tabulated coefficients over Mach and angle of attack: :class:`AeroTable` and its CSV reader."""

from __future__ import annotations

import csv
import math
import re
from pathlib import Path

import casadi
import numpy as np
from numpy.typing import ArrayLike

from ...errors import ModelError
from ...symbolic import Numeric
from ..splines import call_spline
from ._common import (
    _MAX_ALPHA_PAD_STEP,
    _MAX_TABLE_ALPHA,
    CSV_COLUMNS,
    _call_function_elementwise,
    _require_finite,
    _require_positive,
    _select_axial,
)


def _soft_upper(x: Numeric, identity_limit: Numeric, width: Numeric) -> Numeric:
    """C1 saturation: x below ``identity_limit``; ``identity_limit + width`` beyond
    ``identity_limit + 2 width``; a parabola in between (value and slope continuous)."""
    excess = x - identity_limit
    blend = x - excess * excess / (4.0 * width)
    return casadi.if_else(excess <= 0, x,
                          casadi.if_else(excess >= 2.0 * width, identity_limit + width, blend))


def _soft_clamp(x: Numeric, low_identity: Numeric, low_width: Numeric, high_identity: Numeric,
                high_width: Numeric) -> Numeric:
    """C1 clamp of x into [low_identity - low_width, high_identity + high_width]; the
    identity on [low_identity, high_identity]."""
    upper = _soft_upper(x, high_identity, high_width)
    return -_soft_upper(-upper, -low_identity, low_width)


def _potential_shape(alpha: Numeric) -> Numeric:
    """sin(2a) cos(a/2): Jorgensen's potential (slender-body) normal-force term, odd."""
    return casadi.sin(2.0 * alpha) * casadi.cos(alpha / 2.0)


def _crossflow_shape(alpha: Numeric) -> Numeric:
    """sin(a)|sin(a)|: the crossflow (viscous) normal-force term, made odd in alpha."""
    return casadi.sin(alpha) * casadi.fabs(casadi.sin(alpha))


def _axial_shape(alpha: Numeric) -> Numeric:
    """cos(a)|cos(a)|: axial force follows the axial dynamic pressure, even in alpha,
    changes sign beyond 90 deg (the base leads)."""
    return casadi.cos(alpha) * casadi.fabs(casadi.cos(alpha))



class AeroTable:
    """Tabulated C_A (power on / off), C_N and C_m versus (Mach, alpha) with smooth
    (C2 inside the grid, C1 everywhere) CasADi B-spline interpolants.

    Attributes
    ----------
    mach : (n_mach,) strictly increasing Mach grid, >= 0.
    alpha : (n_alpha,) strictly increasing angle-of-attack grid in radians, starting at 0
        and ending at most at 60 deg.
    axial_power_on, axial_power_off, normal, pitching_moment : (n_mach, n_alpha) arrays.
        ``normal`` and ``pitching_moment`` must vanish at alpha = 0 (odd in alpha).
    reference_area : m^2.   reference_length : m (for C_m).
    moment_reference_station : m aft of the nose, where C_m is given.

    Outside the grid (valid for alpha in [-pi, pi]; how: docs/design-notes.md#aerodynamic-tables):

    * Mach: smooth constant extrapolation; values on the grid are exact.
    * alpha: mirrored to negative angles (C_A even, C_N and C_m odd, C_N(0) = C_m(0) = 0 exactly);
      beyond the last angle a_e the Jorgensen (1977) forms fitted to the last columns at each Mach,
      ``C_N, C_m -> a(M) sin(2a) cos(a/2) + b(M) sin(a)|sin(a)|`` and
      ``C_A -> C_A(M, a_e) cos(a)|cos(a)| / cos^2(a_e)``, joined C1:
      ``C = C_table(M, s) + E(M, alpha) - E(M, s)`` with s = soft_clamp(alpha).
    """

    def __init__(self, mach: ArrayLike, alpha: ArrayLike, axial_power_on: ArrayLike, axial_power_off: ArrayLike,
                 normal: ArrayLike, pitching_moment: ArrayLike, reference_area: float, reference_length: float,
                 moment_reference_station: float = 0.0, name: str = "aero_table") -> None:
        self.name = str(name)
        self.mach = self._grid("mach", mach, minimum=0.0, unit="")
        self.alpha = self._grid("alpha", alpha, minimum=0.0, unit=" rad")
        if self.alpha[0] != 0.0:
            raise ModelError(f"{self.name}: alpha grid must start at 0 (the table is "
                             f"mirrored to negative angles), got {self.alpha[0]:g} rad")
        if self.alpha.size < 3:
            raise ModelError(f"{self.name}: alpha grid needs at least 3 angles (0 and two "
                             f"more for the continuation fit), got {self.alpha.size}")
        if self.alpha[-1] > _MAX_TABLE_ALPHA:
            raise ModelError(f"{self.name}: alpha grid must end at or below 60 deg, got "
                             f"{math.degrees(self.alpha[-1]):.6g} deg")
        shape = (self.mach.size, self.alpha.size)
        self.axial_power_on = self._values("axial_power_on", axial_power_on, shape)
        self.axial_power_off = self._values("axial_power_off", axial_power_off, shape)
        self.normal = self._values("normal", normal, shape)
        self.pitching_moment = self._values("pitching_moment", pitching_moment, shape)
        for column, values in (("normal", self.normal), ("pitching_moment", self.pitching_moment)):
            worst = int(np.argmax(np.abs(values[:, 0])))
            if abs(values[worst, 0]) > 1e-9:
                raise ModelError(
                    f"{self.name}: {column} at alpha = 0 must be 0 (odd in alpha), got "
                    f"{values[worst, 0]:g} at mach = {self.mach[worst]:g}")
        self.reference_area = _require_positive("reference_area", reference_area, " m^2")
        self.reference_length = _require_positive("reference_length", reference_length, " m")
        self.moment_reference_station = _require_finite(
            "moment_reference_station", moment_reference_station, " m")
        self._build()

    # ------------------------------------------------------------------ construction --
    def _grid(self, label: str, values: ArrayLike, minimum: float, unit: str) -> np.ndarray:
        grid = np.asarray(values, dtype=float)
        if grid.ndim != 1 or grid.size < 2:
            raise ModelError(f"{self.name}: {label} grid must be 1-D with at least 2 values, "
                             f"got shape {grid.shape}")
        bad = np.flatnonzero(~np.isfinite(grid))
        if bad.size:
            raise ModelError(f"{self.name}: {label}[{bad[0]}] = {grid[bad[0]]:g} is not finite")
        if grid[0] < minimum:
            raise ModelError(f"{self.name}: {label}[0] = {grid[0]:g}{unit} must be >= {minimum:g}")
        steps = np.diff(grid)
        bad = np.flatnonzero(steps <= 0)
        if bad.size:
            i = int(bad[0])
            raise ModelError(f"{self.name}: {label} grid must be strictly increasing, but "
                             f"{label}[{i + 1}] = {grid[i + 1]:g} <= {label}[{i}] = {grid[i]:g}")
        return grid

    def _values(self, label: str, values: ArrayLike, shape: tuple[int, int]) -> np.ndarray:
        array = np.asarray(values, dtype=float)
        if array.shape != shape:
            raise ModelError(f"{self.name}: {label} must have shape (len(mach), len(alpha)) = "
                             f"{shape}, got {array.shape}")
        bad = np.argwhere(~np.isfinite(array))
        if bad.size:
            i, j = bad[0]
            raise ModelError(f"{self.name}: {label} at mach = {self.mach[i]:g}, alpha = "
                             f"{math.degrees(self.alpha[j]):g} deg is {array[i, j]:g} "
                             f"(not finite)")
        return array.copy()

    def _build(self) -> None:
        mach, alpha = self.mach, self.alpha
        edge = alpha[-1]
        before_edge = alpha[-2]
        pad_step = min(edge - before_edge, _MAX_ALPHA_PAD_STEP)
        self._alpha_identity_limit = edge + pad_step
        self._alpha_pad_width = pad_step

        # continuation fits through the last two columns: [a, b] = fit @ [C(a_-2), C(a_-1)]
        basis = np.array([[math.sin(2 * a) * math.cos(a / 2), math.sin(a) * abs(math.sin(a))]
                          for a in (before_edge, edge)])
        self._odd_fit = np.linalg.inv(basis)
        self._axial_scale = 1.0 / (math.cos(edge) * abs(math.cos(edge)))

        def odd_continuation(column_before, column_edge, angle):
            a_coef, b_coef = self._odd_fit @ np.array([column_before, column_edge])
            return (a_coef * math.sin(2 * angle) * math.cos(angle / 2)
                    + b_coef * math.sin(angle) * abs(math.sin(angle)))

        pads = (edge + pad_step, edge + 2 * pad_step)
        positive_alpha = np.concatenate([alpha, pads])
        full_alpha = np.concatenate([-positive_alpha[:0:-1], positive_alpha])

        tables = []
        for values, parity in ((self.axial_power_on, +1), (self.axial_power_off, +1),
                               (self.normal, -1), (self.pitching_moment, -1)):
            if parity > 0:
                pad_columns = [values[:, -1] * self._axial_scale
                               * math.cos(p) * abs(math.cos(p)) for p in pads]
            else:
                pad_columns = [np.array([odd_continuation(row[-2], row[-1], p) for row in values])
                               for p in pads]
            positive = np.column_stack([values] + pad_columns)
            mirrored = parity * positive[:, :0:-1]
            tables.append(np.column_stack([mirrored, positive]))

        low_step = mach[1] - mach[0]
        high_step = mach[-1] - mach[-2]
        full_mach = np.concatenate([[mach[0] - 2 * low_step, mach[0] - low_step], mach,
                                    [mach[-1] + high_step, mach[-1] + 2 * high_step]])
        tables = [np.vstack([t[:1], t[:1], t, t[-1:], t[-1:]]) for t in tables]
        self._mach_clamp = (mach[0] - low_step, low_step, mach[-1] + high_step, high_step)

        # CasADi layout: for each grid point (first dimension fastest) the outputs in a row
        stacked = np.stack(tables, axis=-1)                   # (n_mach, n_alpha, 4)
        data = stacked.transpose(1, 0, 2).reshape(-1)
        safe_name = re.sub(r"\W", "_", self.name) or "aero_table"
        self._interpolant = casadi.interpolant(
            f"{safe_name}_spline", "bspline", [full_mach, full_alpha], data)
        self._alpha_fit_columns = (float(before_edge), float(edge))
        # The last two alpha columns as one 1-D spline over Mach (eight outputs: four before the
        # edge, four at it): on a grid line the tensor-product interpolant *is* the 1-D
        # interpolant of that line's data, and a 1-D call is far cheaper to differentiate than a
        # 2-D one. One call, not two: CasADi differentiates every call direction by direction.
        index_before = int(np.argmin(np.abs(full_alpha - before_edge)))
        index_edge = int(np.argmin(np.abs(full_alpha - edge)))
        columns = [t[:, k_index] for k_index in (index_before, index_edge) for t in tables]
        self._edge_interpolant = casadi.interpolant(
            f"{safe_name}_edge_columns", "bspline", [full_mach], np.stack(columns, axis=-1).reshape(-1))

        mach_symbol = casadi.SX.sym("mach")
        alpha_symbol = casadi.SX.sym("alpha")
        outputs = self._expressions(mach_symbol, alpha_symbol)
        self._function = casadi.Function(
            f"{safe_name}_coefficients", [mach_symbol, alpha_symbol], list(outputs),
            ["mach", "alpha"], ["axial_power_on", "axial_power_off", "normal",
                                "pitching_moment"])

    def _expressions(self, mach, alpha):
        """(C_A on, C_A off, C_N, C_m) as CasADi expressions of scalar mach, alpha."""
        clamped_mach = _soft_clamp(mach, *self._mach_clamp)
        limit, width = self._alpha_identity_limit, self._alpha_pad_width
        s = _soft_clamp(alpha, -limit, width, limit, width)

        def table(angle):
            return call_spline(self._interpolant, casadi.vertcat(clamped_mach, angle))

        # The table is mirrored to negative alpha before fitting, so the spline is even (C_A)
        # or odd (C_N, C_m) already; no second evaluation at -alpha is needed.
        plus = table(s)
        columns = call_spline(self._edge_interpolant, clamped_mach)
        before, at_edge = columns[0:4], columns[4:8]

        def odd(index):
            a_coef = self._odd_fit[0, 0] * before[index] + self._odd_fit[0, 1] * at_edge[index]
            b_coef = self._odd_fit[1, 0] * before[index] + self._odd_fit[1, 1] * at_edge[index]
            continuation = (a_coef * (_potential_shape(alpha) - _potential_shape(s))
                            + b_coef * (_crossflow_shape(alpha) - _crossflow_shape(s)))
            return plus[index] + continuation

        def even(index):
            continuation = (at_edge[index] * self._axial_scale
                            * (_axial_shape(alpha) - _axial_shape(s)))
            return plus[index] + continuation

        return even(0), even(1), odd(2), odd(3)

    # ------------------------------------------------------------------------ public --
    @classmethod
    def from_csv(cls, path: str | Path, reference_area: float, reference_length: float,
                 moment_reference: float = 0.0, name: str | None = None) -> AeroTable:
        """Read a table with columns ``mach, alpha_deg, axial_power_on, axial_power_off,
        normal, pitching_moment`` (alpha in degrees), one row per grid point, Mach
        outermost and both grids increasing (blank lines and ``#`` lines are skipped).

        ``moment_reference`` is the station (m aft of the nose) about which the table's
        C_m is given; ``reference_length`` is the length C_m is normalised by.
        """
        path = Path(path)
        label = name or path.stem
        try:
            text = path.read_text()
        except OSError as error:
            raise ModelError(f"aerodynamic table {path}: cannot be read ({error})") from None
        return cls._from_csv_text(text, str(path), reference_area, reference_length,
                                  moment_reference, label)

    @classmethod
    def _from_csv_text(cls, text: str, source: str, reference_area, reference_length,
                       moment_reference, name: str) -> AeroTable:
        lines = [(number, line) for number, line in enumerate(text.splitlines(), start=1)
                 if line.strip() and not line.lstrip().startswith("#")]
        if not lines:
            raise ModelError(f"{source}: empty aerodynamic table")
        header_line, header = lines[0][0], next(csv.reader([lines[0][1]]))
        header = [h.strip() for h in header]
        missing = [c for c in CSV_COLUMNS if c not in header]
        unknown = [c for c in header if c not in CSV_COLUMNS]
        if missing or unknown:
            raise ModelError(f"{source} line {header_line}: header must be "
                             f"{', '.join(CSV_COLUMNS)}; missing {missing}, unknown {unknown}")
        index = {column: header.index(column) for column in CSV_COLUMNS}
        records = []
        for row_number, (line_number, line) in enumerate(lines[1:], start=1):
            cells = next(csv.reader([line]))
            if len(cells) != len(header):
                raise ModelError(f"{source} row {row_number} (line {line_number}): "
                                 f"{len(cells)} cells, expected {len(header)}")
            record = {}
            for column in CSV_COLUMNS:
                cell = cells[index[column]].strip()
                try:
                    value = float(cell)
                except ValueError:
                    raise ModelError(f"{source} row {row_number} (line {line_number}): column "
                                     f"'{column}' = {cell!r} is not a number") from None
                if not math.isfinite(value):
                    raise ModelError(f"{source} row {row_number} (line {line_number}): column "
                                     f"'{column}' = {cell!r} is not finite")
                record[column] = value
            records.append((row_number, line_number, record))
        if not records:
            raise ModelError(f"{source}: aerodynamic table has a header but no rows")

        # grid structure: Mach blocks in increasing order, the same increasing alpha list
        mach_grid: list[float] = []
        alpha_grid: list[float] = []
        blocks: list[list[dict]] = []
        for row_number, line_number, record in records:
            where = f"{source} row {row_number} (line {line_number})"
            mach, alpha = record["mach"], record["alpha_deg"]
            if not mach_grid or mach != mach_grid[-1]:
                if mach_grid and mach <= mach_grid[-1]:
                    raise ModelError(f"{where}: column 'mach' = {mach:g} breaks the increasing "
                                     f"Mach order (previous block mach = {mach_grid[-1]:g})")
                if blocks and len(blocks[-1]) != len(alpha_grid):
                    raise ModelError(f"{where}: Mach block {mach_grid[-1]:g} has "
                                     f"{len(blocks[-1])} rows, expected {len(alpha_grid)}")
                mach_grid.append(mach)
                blocks.append([])
            position = len(blocks[-1])
            if len(blocks) == 1:
                if alpha_grid and alpha <= alpha_grid[-1]:
                    raise ModelError(f"{where}: column 'alpha_deg' = {alpha:g} must increase "
                                     f"within a Mach block (previous {alpha_grid[-1]:g})")
                alpha_grid.append(alpha)
            elif position >= len(alpha_grid) or alpha != alpha_grid[position]:
                expected = alpha_grid[position] if position < len(alpha_grid) else "none"
                raise ModelError(f"{where}: column 'alpha_deg' = {alpha:g} does not match the "
                                 f"alpha grid of the first Mach block (expected {expected})")
            blocks[-1].append(record)
        if len(blocks[-1]) != len(alpha_grid):
            raise ModelError(f"{source}: last Mach block {mach_grid[-1]:g} has "
                             f"{len(blocks[-1])} rows, expected {len(alpha_grid)}")

        def table_of(key: str) -> np.ndarray:
            return np.array([[record[key] for record in block] for block in blocks])

        return cls(np.array(mach_grid), np.radians(alpha_grid), table_of("axial_power_on"),
                   table_of("axial_power_off"), table_of("normal"), table_of("pitching_moment"),
                   reference_area=reference_area, reference_length=reference_length,
                   moment_reference_station=moment_reference, name=name)

    def coefficients(self, mach: Numeric, total_alpha: Numeric,
                     thrusting: Numeric = True) -> tuple[Numeric, Numeric, Numeric]:
        """Return ``(C_A, C_N, C_m)`` at Mach ``mach`` and angle of attack ``total_alpha``
        (rad, [-pi, pi]); C_A is the power-on value when ``thrusting`` is True, the
        power-off value when False (a number or symbol in [0, 1] blends the two).

        Floats give floats, numpy arrays give arrays (broadcast), CasADi symbols give
        expressions (one call node per coefficient set; ``SX`` inputs are inlined).
        """
        if all(isinstance(v, casadi.SX) and v.numel() == 1 for v in (mach, total_alpha)):
            # one point: the expressions themselves, so their spline calls go through call_spline
            axial_on, axial_off, normal, moment = self._expressions(mach, total_alpha)
        else:
            axial_on, axial_off, normal, moment = _call_function_elementwise(
                self._function, mach, total_alpha)
        return _select_axial(axial_on, axial_off, thrusting), normal, moment

    @property
    def function(self) -> casadi.Function:
        """``casadi.Function`` (mach, alpha) -> (C_A on, C_A off, C_N, C_m), scalar."""
        return self._function

    def centre_of_mass_offset(self, centre_of_mass_station: Numeric) -> Numeric:
        """X_CG of eq. 2.26: c.g. station minus moment reference station, in reference
        lengths (positive when the c.g. is aft of the reference). CasADi-compatible."""
        return (centre_of_mass_station - self.moment_reference_station) / self.reference_length

    def __repr__(self) -> str:
        return (f"AeroTable({self.name!r}, mach {self.mach[0]:g}..{self.mach[-1]:g} "
                f"({self.mach.size}), alpha 0..{math.degrees(self.alpha[-1]):g} deg "
                f"({self.alpha.size}), S = {self.reference_area:g} m^2, "
                f"L = {self.reference_length:g} m)")
