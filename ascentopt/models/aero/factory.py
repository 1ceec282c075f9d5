"""Aerodynamic models by name, as a mission file names them, and the shipped generic table."""

from __future__ import annotations

from collections.abc import Sequence
from importlib import resources
from typing import Any

from ...errors import ModelError
from ._common import (
    GENERIC_MOMENT_REFERENCE_STATION,
    GENERIC_REFERENCE_AREA,
    GENERIC_REFERENCE_LENGTH,
    GENERIC_TABLE_NAME,
)
from .simple import ConstantDrag, NoAero
from .table import AeroTable


def generic_slender_launcher(reference_area: float = GENERIC_REFERENCE_AREA,
                             reference_length: float = GENERIC_REFERENCE_LENGTH) -> AeroTable:
    """The shipped semi-empirical table (``ascentopt/data/generic_slender_launcher.csv``;
    method and limits in ``generic_slender_launcher.md``).

    Computed for a 1.2 m x 18 m fin-less tangent-ogive-cylinder (S = pi 0.6^2 m^2,
    C_m per diameter about the nose tip). The coefficients are dimensionless, so other
    ``reference_area``/``reference_length`` values apply them to a geometrically similar
    vehicle of that size (keep reference_length = diameter, moments about the nose).
    """
    data = resources.files("ascentopt").joinpath("data", f"{GENERIC_TABLE_NAME}.csv")
    return AeroTable._from_csv_text(data.read_text(), f"ascentopt/data/{GENERIC_TABLE_NAME}.csv",
                                    reference_area, reference_length,
                                    GENERIC_MOMENT_REFERENCE_STATION, GENERIC_TABLE_NAME)


def make_aero(kind: str, **params: Any) -> AeroTable | ConstantDrag | NoAero:
    """Build an aerodynamic model from a mission-file style description.

    * ``"table"``: ``table`` = ``"generic_slender_launcher"`` (default) or a CSV path;
      ``reference_area``, ``reference_length`` (defaults: the generic table's geometry,
      required for a CSV path) and ``moment_reference`` (station of C_m, CSV only,
      default 0 = nose).
    * ``"constant-drag"`` (or ``constant_drag``): ``drag_coefficient``, ``reference_area``.
    * ``"none"``: no parameters.
    """
    normalized = str(kind).strip().lower().replace("_", "-")

    def take(allowed: Sequence[str]) -> None:
        unknown = sorted(set(params) - set(allowed))
        if unknown:
            raise ModelError(f"aero kind '{kind}': unknown parameter(s) {unknown}; "
                             f"allowed {sorted(allowed)}")

    if normalized == "table":
        take(("table", "reference_area", "reference_length", "moment_reference"))
        table = params.get("table", GENERIC_TABLE_NAME)
        if table == GENERIC_TABLE_NAME:
            if "moment_reference" in params:
                raise ModelError("aero kind 'table': moment_reference is fixed (nose, 0 m) "
                                 f"for the '{GENERIC_TABLE_NAME}' table")
            return generic_slender_launcher(
                params.get("reference_area", GENERIC_REFERENCE_AREA),
                params.get("reference_length", GENERIC_REFERENCE_LENGTH))
        for key in ("reference_area", "reference_length"):
            if key not in params:
                raise ModelError(f"aero kind 'table' with a CSV file: {key} is required")
        return AeroTable.from_csv(table, params["reference_area"], params["reference_length"],
                                  params.get("moment_reference", 0.0))
    if normalized == "constant-drag":
        take(("drag_coefficient", "reference_area", "reference_length"))
        for key in ("drag_coefficient", "reference_area"):
            if key not in params:
                raise ModelError(f"aero kind 'constant-drag': {key} is required")
        return ConstantDrag(**params)
    if normalized == "none":
        take(("reference_area", "reference_length"))
        return NoAero(**params)
    raise ModelError(f"aero kind = {kind!r}: must be 'table', 'constant-drag' or 'none'")
