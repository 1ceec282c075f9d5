"""A small reader and evaluator of DAVE-ML (ANSI/AIAA S-119) flight-dynamics models.

DAVE-ML encodes a model as XML: ``variableDef`` elements (inputs, constants with an
``initialValue``, and internal or output variables computed by a MathML-2 ``calculation``),
``breakpointDef`` / ``griddedTableDef`` data tables, and ``function`` elements that map
independent variables (``independentVarRef``) through a table to a dependent variable
(``dependentVarRef``). This module reads such a file and evaluates it numerically::

    model = DmlModel.from_file("twostage_aero.dml")
    model.evaluate({"alpha": 2.0, "beta": 0.0})["totalCoefficientOfLift"]   # -> 0.24

Keys are the variables' ``varID``. :meth:`DmlModel.evaluate` returns every variable (inputs,
constants, internals, outputs); :attr:`DmlModel.outputs` lists those flagged ``isOutput``.

Supported (what the NASA two-stage-rocket models and similar simple models use):

- ``variableDef`` with ``initialValue``, ``calculation`` (MathML content markup), ``isInput``,
  ``isOutput``; ``minValue`` / ``maxValue`` limit the computed value. A variable that has neither a
  value nor a calculation nor a defining function is an input even without ``isInput`` (the NASA
  inertia model does not flag its inputs).
- ``breakpointDef`` + ``griddedTableDef`` (inline in ``functionDefn`` or referenced by
  ``griddedTableRef``), any number of dimensions, data in row-major order (last breakpoint varies
  fastest), and the simple ``independentVarPts`` / ``dependentVarPts`` form.
- ``independentVarRef`` attributes ``min`` / ``max`` (the input is clamped), ``extrapolate``
  (``neither`` -- the default: hold the end values --, ``min``, ``max``, ``both``: linear
  extrapolation at that end) and ``interpolate`` (``linear`` -- the default --, ``floor``,
  ``ceiling``, ``discrete`` = nearest breakpoint).
- MathML operators: plus, minus, times, divide, quotient, rem, power, root, abs, exp, ln, log,
  floor, ceiling, min, max, sin, cos, tan, arcsin, arccos, arctan, eq, neq, lt, gt, leq, geq, and,
  or, not, xor, piecewise/piece/otherwise, ``ci``, ``cn`` (incl. ``type="e-notation"``),
  ``csymbol`` atan2, and the constants pi, exponentiale, true, false.

Not supported (a :class:`DmlError` names the element): ungridded tables, spline interpolation,
``checkData`` self-verification records (ignored), statistics/uncertainty elements (ignored).
"""

from __future__ import annotations

import math
import operator
import re
import xml.etree.ElementTree as ElementTree
from bisect import bisect_right
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import ModelError

__all__ = ["DmlError", "DmlModel", "DmlVariable", "load_dml"]

Expression = Callable[[Mapping[str, float]], float]


class DmlError(ModelError):
    """A DAVE-ML file uses something this reader does not support, or is inconsistent."""


@dataclass
class DmlVariable:
    """One ``variableDef``: its identity, units, flags and how its value is obtained."""

    var_id: str
    name: str
    units: str = ""
    initial_value: float | None = None
    is_input: bool = False
    is_output: bool = False
    min_value: float | None = None
    max_value: float | None = None
    description: str = ""
    #: varIDs this variable's value depends on (calculation or function inputs)
    depends_on: tuple[str, ...] = ()
    compute: Expression | None = field(default=None, repr=False)


def _local(tag: str) -> str:
    """Tag name without its XML namespace."""
    return tag.rsplit("}", 1)[-1]


def _children(element, name: str):
    return [child for child in element if _local(child.tag) == name]


def _child(element, name: str):
    found = _children(element, name)
    return found[0] if found else None


def _numbers(text: str | None) -> list[float]:
    """Numbers separated by commas and/or white space (DAVE-ML bpVals, dataTable)."""
    return [float(token) for token in re.split(r"[,\s]+", (text or "").strip()) if token]


def _optional_float(text: str | None) -> float | None:
    return None if text is None or text.strip() == "" else float(text)


# ---------------------------------------------------------------------------------------------
# MathML content markup -> Python closures
# ---------------------------------------------------------------------------------------------

def _fold(function):
    def combine(*values):
        result = values[0]
        for value in values[1:]:
            result = function(result, value)
        return result
    return combine


def _minus(*values):
    return -values[0] if len(values) == 1 else values[0] - values[1]


def _log(*values):
    # <log/> is base 10 unless a <logbase> qualifier says otherwise (handled in _apply).
    return math.log10(values[0])


def _root(*values):
    return math.sqrt(values[0])


_OPERATORS: dict[str, Callable[..., float]] = {
    "plus": _fold(operator.add),
    "times": _fold(operator.mul),
    "minus": _minus,
    "divide": operator.truediv,
    "quotient": lambda a, b: float(math.trunc(a / b)),   # MathML: integer part of a / b
    "rem": math.fmod,
    "power": operator.pow,
    "root": _root,
    "abs": abs,
    "exp": math.exp,
    "ln": math.log,
    "log": _log,
    "floor": math.floor,
    "ceiling": math.ceil,
    "min": min,
    "max": max,
    "sin": math.sin,
    "cos": math.cos,
    "tan": math.tan,
    "arcsin": math.asin,
    "arccos": math.acos,
    "arctan": math.atan,
    "eq": operator.eq,
    "neq": operator.ne,
    "lt": operator.lt,
    "gt": operator.gt,
    "leq": operator.le,
    "geq": operator.ge,
    "and": lambda *values: all(values),
    "or": lambda *values: any(values),
    "xor": lambda *values: sum(bool(v) for v in values) % 2 == 1,
    "not": operator.not_,
}

_CONSTANTS = {"pi": math.pi, "exponentiale": math.e, "true": True, "false": False}


def _compile_math(element, references: set[str]) -> Expression:
    """Closure evaluating one MathML content element; collects the ``ci`` names it reads."""
    tag = _local(element.tag)
    if tag == "math":
        content = list(element)
        if len(content) != 1:
            raise DmlError("a <math> element must hold exactly one expression")
        return _compile_math(content[0], references)
    if tag == "ci":
        name = (element.text or "").strip()
        references.add(name)
        return lambda env: env[name]
    if tag == "cn":
        value = _number_of_cn(element)
        return lambda env: value
    if tag in _CONSTANTS:
        value = _CONSTANTS[tag]
        return lambda env: value
    if tag == "piecewise":
        return _compile_piecewise(element, references)
    if tag == "apply":
        return _compile_apply(element, references)
    raise DmlError(f"unsupported MathML element <{tag}>")


def _number_of_cn(element) -> float:
    kind = element.get("type", "real")
    if kind == "e-notation":
        # <cn type="e-notation"> mantissa <sep/> exponent </cn>
        separators = _children(element, "sep")
        mantissa = float((element.text or "").strip())
        exponent = float((separators[0].tail or "").strip()) if separators else 0.0
        return mantissa * 10.0 ** exponent
    if kind == "rational":
        separators = _children(element, "sep")
        return float((element.text or "").strip()) / float((separators[0].tail or "").strip())
    return float((element.text or "").strip())


def _compile_piecewise(element, references: set[str]) -> Expression:
    pieces = []
    otherwise = None
    for child in element:
        kind = _local(child.tag)
        if kind == "piece":
            value, condition = list(child)
            pieces.append((_compile_math(value, references), _compile_math(condition, references)))
        elif kind == "otherwise":
            otherwise = _compile_math(child[0], references)
        else:
            raise DmlError(f"unexpected <{kind}> inside <piecewise>")

    def evaluate(env):
        for value, condition in pieces:
            if condition(env):
                return value(env)
        if otherwise is None:
            raise DmlError("no <piece> of a <piecewise> applies and there is no <otherwise>")
        return otherwise(env)
    return evaluate


def _compile_apply(element, references: set[str]) -> Expression:
    children = list(element)
    if not children:
        raise DmlError("empty <apply>")
    head, arguments = children[0], children[1:]
    name = _local(head.tag)
    if name == "piecewise" and not arguments:
        # The NASA models wrap piecewise in an <apply> with no arguments.
        return _compile_piecewise(head, references)
    if name == "csymbol":
        symbol = (head.text or "").strip().lower()
        if symbol != "atan2":
            raise DmlError(f"unsupported MathML csymbol {symbol!r}")
        function = math.atan2
    elif name in _OPERATORS:
        function = _OPERATORS[name]
    else:
        raise DmlError(f"unsupported MathML operator <{name}>")
    qualifiers = {_local(a.tag): a for a in arguments if _local(a.tag) in ("degree", "logbase")}
    operands = [_compile_math(a, references) for a in arguments
                if _local(a.tag) not in ("degree", "logbase")]
    if name == "root" and "degree" in qualifiers:
        degree = _compile_math(qualifiers["degree"][0], references)
        return lambda env: operands[0](env) ** (1.0 / degree(env))
    if name == "log" and "logbase" in qualifiers:
        base = _compile_math(qualifiers["logbase"][0], references)
        return lambda env: math.log(operands[0](env), base(env))
    return lambda env: function(*(operand(env) for operand in operands))


# ---------------------------------------------------------------------------------------------
# Gridded tables
# ---------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class _Axis:
    """One independent variable of a table with its breakpoints and lookup rules."""

    var_id: str
    breakpoints: tuple[float, ...]
    lower_limit: float | None
    upper_limit: float | None
    extrapolate: str
    interpolate: str

    def locate(self, value: float) -> tuple[int, float]:
        """(index i of the left breakpoint, weight of breakpoint i + 1) for ``value``."""
        if self.lower_limit is not None:
            value = max(value, self.lower_limit)
        if self.upper_limit is not None:
            value = min(value, self.upper_limit)
        points = self.breakpoints
        if len(points) == 1:
            return 0, 0.0
        low, high = points[0], points[-1]
        if value < low and self.extrapolate not in ("min", "both"):
            value = low
        if value > high and self.extrapolate not in ("max", "both"):
            value = high
        index = min(max(bisect_right(points, value) - 1, 0), len(points) - 2)
        weight = (value - points[index]) / (points[index + 1] - points[index])
        if self.interpolate == "floor":
            weight = 1.0 if weight >= 1.0 else 0.0
        elif self.interpolate == "ceiling":
            weight = 0.0 if weight <= 0.0 else 1.0
        elif self.interpolate == "discrete":
            weight = 1.0 if weight >= 0.5 else 0.0
        return index, weight


def _table_lookup(axes: tuple[_Axis, ...], data: tuple[float, ...]) -> Expression:
    """Multilinear interpolation in a row-major table (last axis varies fastest)."""
    strides = []
    stride = 1
    for axis in reversed(axes):
        strides.insert(0, stride)
        stride *= len(axis.breakpoints)
    if stride != len(data):
        raise DmlError(f"table has {len(data)} values, its breakpoints need {stride}")

    def evaluate(env):
        corners = [(0, 1.0)]
        for axis, step in zip(axes, strides):
            index, weight = axis.locate(float(env[axis.var_id]))
            expanded = []
            for offset, factor in corners:
                expanded.append((offset + index * step, factor * (1.0 - weight)))
                if len(axis.breakpoints) > 1 and weight != 0.0:
                    expanded.append((offset + (index + 1) * step, factor * weight))
            corners = expanded
        return sum(data[offset] * factor for offset, factor in corners)
    return evaluate


# ---------------------------------------------------------------------------------------------
# The model
# ---------------------------------------------------------------------------------------------

class DmlModel:
    """A DAVE-ML model: variables, tables and functions, evaluated in dependency order."""

    def __init__(self, name: str, variables: dict[str, DmlVariable], source: str = ""):
        self.name = name
        self.source = source
        self.variables = variables
        for variable in variables.values():
            if variable.compute is None and variable.initial_value is None:
                variable.is_input = True      # an unflagged input (the NASA inertia model has some)
        self._order = self._evaluation_order()

    # -- construction -------------------------------------------------------------------------
    @classmethod
    def from_file(cls, path) -> DmlModel:
        path = Path(path)
        return cls.from_string(path.read_text(encoding="utf-8"), source=str(path))

    @classmethod
    def from_string(cls, text: str, source: str = "<string>") -> DmlModel:
        try:
            root = ElementTree.fromstring(text.encode("utf-8"))
        except ElementTree.ParseError as exc:
            raise DmlError(f"{source}: not well-formed XML ({exc})") from exc
        if _local(root.tag) != "DAVEfunc":
            raise DmlError(f"{source}: root element is <{_local(root.tag)}>, expected <DAVEfunc>")
        header = _child(root, "fileHeader")
        name = header.get("name", "") if header is not None else ""
        variables = {}
        for element in _children(root, "variableDef"):
            variable = _read_variable(element)
            if variable.var_id in variables:
                raise DmlError(f"{source}: varID {variable.var_id!r} is defined twice")
            variables[variable.var_id] = variable
        breakpoints = {bp.get("bpID"): tuple(_numbers(_child(bp, "bpVals").text))
                       for bp in _children(root, "breakpointDef")}
        tables = {table.get("gtID"): table for table in _children(root, "griddedTableDef")}
        if _children(root, "ungriddedTableDef"):
            raise DmlError(f"{source}: ungriddedTableDef is not supported")
        for element in _children(root, "function"):
            _attach_function(element, variables, breakpoints, tables, source)
        return cls(name, variables, source)

    def _evaluation_order(self) -> list[str]:
        """varIDs sorted so every variable comes after what it depends on (depth-first)."""
        order, state = [], {}

        def visit(var_id, chain):
            if state.get(var_id) == "done":
                return
            if state.get(var_id) == "visiting":
                raise DmlError(f"{self.source}: circular definition {' -> '.join(chain + [var_id])}")
            if var_id not in self.variables:
                raise DmlError(f"{self.source}: {chain[-1] if chain else '?'} refers to the "
                               f"undefined variable {var_id!r}")
            state[var_id] = "visiting"
            for dependency in self.variables[var_id].depends_on:
                visit(dependency, chain + [var_id])
            state[var_id] = "done"
            order.append(var_id)

        for var_id in self.variables:
            visit(var_id, [])
        return order

    # -- queries ------------------------------------------------------------------------------
    @property
    def inputs(self) -> tuple[str, ...]:
        """varIDs the caller must supply (flagged ``isInput`` or with no way to be computed)."""
        return tuple(v.var_id for v in self.variables.values() if v.is_input)

    @property
    def outputs(self) -> tuple[str, ...]:
        """varIDs flagged ``isOutput``."""
        return tuple(v.var_id for v in self.variables.values() if v.is_output)

    def var_id(self, name: str) -> str:
        """varID of the variable called ``name`` (or ``name`` itself if it is a varID)."""
        if name in self.variables:
            return name
        for variable in self.variables.values():
            if variable.name == name:
                return variable.var_id
        raise KeyError(name)

    # -- evaluation ---------------------------------------------------------------------------
    def evaluate(self, inputs: Mapping[str, float]) -> dict[str, float]:
        """Every variable's value (keyed by varID) for the given inputs (keyed by varID).

        Inputs may also override a constant's ``initialValue``. Missing inputs raise
        :class:`DmlError`; unknown keys raise :class:`KeyError` (a typo would otherwise be
        silently ignored).
        """
        unknown = [key for key in inputs if key not in self.variables]
        if unknown:
            raise KeyError(f"{self.source}: no variable with varID {', '.join(map(repr, unknown))}")
        env: dict[str, float] = {}
        for var_id in self._order:
            variable = self.variables[var_id]
            if var_id in inputs:
                value = float(inputs[var_id])
            elif variable.compute is not None:
                value = variable.compute(env)
            elif variable.initial_value is not None:
                value = variable.initial_value
            else:
                raise DmlError(f"{self.source}: input {var_id!r} ({variable.name}) is missing")
            if variable.min_value is not None:
                value = max(value, variable.min_value)
            if variable.max_value is not None:
                value = min(value, variable.max_value)
            env[var_id] = value
        return env

    def __repr__(self) -> str:
        return (f"DmlModel({self.name!r}, inputs={list(self.inputs)}, "
                f"outputs={list(self.outputs)})")


def _read_variable(element) -> DmlVariable:
    var_id = element.get("varID")
    if not var_id:
        raise DmlError(f"variableDef {element.get('name')!r} has no varID")
    description = _child(element, "description")
    variable = DmlVariable(
        var_id=var_id,
        name=element.get("name", var_id),
        units=element.get("units", ""),
        initial_value=_optional_float(element.get("initialValue")),
        is_input=_child(element, "isInput") is not None,
        is_output=_child(element, "isOutput") is not None,
        min_value=_optional_float(element.get("minValue")),
        max_value=_optional_float(element.get("maxValue")),
        description=" ".join((description.text or "").split()) if description is not None else "",
    )
    calculation = _child(element, "calculation")
    if calculation is not None:
        math_element = _child(calculation, "math")
        if math_element is None:
            raise DmlError(f"variable {var_id!r}: <calculation> without <math>")
        references: set[str] = set()
        variable.compute = _compile_math(math_element, references)
        variable.depends_on = tuple(sorted(references))
    return variable


def _attach_function(element, variables, breakpoints, tables, source):
    """Make the dependent variable of a ``function`` computed by its table."""
    label = element.get("name", "?")
    dependent = _child(element, "dependentVarRef")
    if dependent is None:
        raise DmlError(f"{source}: function {label!r} has no dependentVarRef")
    output = variables.get(dependent.get("varID"))
    if output is None:
        raise DmlError(f"{source}: function {label!r} sets the undefined variable "
                       f"{dependent.get('varID')!r}")
    if output.compute is not None:
        raise DmlError(f"{source}: variable {output.var_id!r} has both a calculation and a function")

    independents = _children(element, "independentVarRef")
    definition = _child(element, "functionDefn")
    if definition is not None:
        table = _child(definition, "griddedTableDef")
        if table is None:
            reference = _child(definition, "griddedTableRef")
            if reference is None:
                raise DmlError(f"{source}: function {label!r}: only gridded tables are supported")
            table = tables.get(reference.get("gtID"))
            if table is None:
                raise DmlError(f"{source}: function {label!r} refers to the undefined table "
                               f"{reference.get('gtID')!r}")
        bp_ids = [ref.get("bpID") for ref in _children(_child(table, "breakpointRefs"), "bpRef")]
        if len(bp_ids) != len(independents):
            raise DmlError(f"{source}: function {label!r} has {len(independents)} inputs for a "
                           f"{len(bp_ids)}-dimensional table")
        missing = [bp for bp in bp_ids if bp not in breakpoints]
        if missing:
            raise DmlError(f"{source}: function {label!r}: undefined breakpoints {missing}")
        axis_points = [breakpoints[bp] for bp in bp_ids]
        data = tuple(_numbers(_child(table, "dataTable").text))
    else:
        # Simple form: <independentVarPts varID=...> and <dependentVarPts>.
        points = _children(element, "independentVarPts")
        values = _child(element, "dependentVarPts")
        if not points or values is None:
            raise DmlError(f"{source}: function {label!r} has no table")
        independents = points
        axis_points = [tuple(_numbers(p.text)) for p in points]
        data = tuple(_numbers(values.text))

    axes = []
    for reference, points in zip(independents, axis_points):
        interpolate = reference.get("interpolate", reference.get("interpolationType", "linear"))
        if interpolate not in ("linear", "floor", "ceiling", "discrete"):
            raise DmlError(f"{source}: function {label!r}: interpolation {interpolate!r} "
                           "is not supported")
        if list(points) != sorted(points):
            raise DmlError(f"{source}: function {label!r}: breakpoints must increase")
        axes.append(_Axis(reference.get("varID"), points,
                          _optional_float(reference.get("min")), _optional_float(reference.get("max")),
                          reference.get("extrapolate", "neither"), interpolate))
    output.compute = _table_lookup(tuple(axes), data)
    output.depends_on = tuple(axis.var_id for axis in axes)


def load_dml(path) -> DmlModel:
    """Read a DAVE-ML file (see :class:`DmlModel`)."""
    return DmlModel.from_file(path)
