"""The optimum to fly, read back from the files ``ascentopt solve --out`` and ``ascentopt verify
--out`` wrote, and checked against the mission before anything is flown.

:func:`read_saved_optimum` reads ``result.json`` (or an ``attitude_history.json`` given in its
place) and the attitude history beside it: ``attitude_history.json`` (written by ``verify
--out``), else ``trajectory.csv`` (written by ``solve --out``), else the record inside result.json.
Every field is validated (:mod:`ascentopt.readback`: type, finiteness, range, the key path in the
message), and the files must agree with each other and with the mission:

- the result is of this mission: its name, and its mission fingerprint
  (:attr:`MissionProblem.fingerprint`) when it records one;
- the history has the mission's phases, by name, in order;
- the history ends where the result's insertion is (time, altitude, speed, mass): a trajectory cut
  short, or one left from another solve, is refused;
- the payload is a mass this vehicle can carry and the one the trajectory lifted off with.

A file that breaks a rule raises :class:`ascentopt.readback.ResultFileError` whose message starts
with the file's path; a result that is not an optimum raises :class:`NotAnOptimum`.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..readback import Fields, ResultFileError, excerpt, load_json
from ..results import AscentResult, Insertion, make_insertion
from ..simulate.autopilot import AttitudeHistory, HistoryPhase

if TYPE_CHECKING:
    from ..mission.problem import MissionProblem

__all__ = ["SavedOptimum", "NotAnOptimum", "ResultFileError", "read_saved_optimum", "read_attitude_history",
           "read_trajectory_csv", "HISTORY_FORMAT", "MAX_CSV_BYTES"]

#: ``format`` of an attitude_history.json
HISTORY_FORMAT = "ascentopt attitude history"
#: a trajectory.csv larger than this is not one of ascentopt's (a few hundred kB for any mission)
MAX_CSV_BYTES = 100 * 2**20
#: how closely the end of the history must reproduce the result's insertion (the CSV holds ten
#: significant digits: 1e-3 m of a radius of 7e6 m)
END_TIME_TOLERANCE = 1e-3          # s
END_ALTITUDE_TOLERANCE = 1.0       # m
END_SPEED_TOLERANCE = 1e-2         # m/s
END_MASS_TOLERANCE = 1e-3          # kg

_CSV_COLUMNS = ("time", "pitch", "yaw", "pitch_rate", "yaw_rate", "throttle", "x", "y", "z",
                "vx", "vy", "vz", "mass")


class NotAnOptimum(Exception):
    """The result file records a solve that did not succeed: nothing to fly (exit status 1)."""


@dataclass(frozen=True)
class SavedOptimum:
    """An optimum read back: the attitude history to fly (with its reference trajectory), the
    NLP's insertion (None for an attitude history given alone: its end is the reference), the
    launch azimuth it flew (rad, or None), and where it came from."""

    history: AttitudeHistory
    reference: Insertion | None
    launch_azimuth: float | None
    source: str


def read_saved_optimum(path: str | Path, problem: MissionProblem) -> SavedOptimum:
    """The optimum in ``path`` (a result.json or an attitude_history.json) for ``problem``,
    validated (see the module docstring)."""
    path = Path(path)
    data = _in_file(path, load_json, path)
    if isinstance(data, dict) and str(data.get("format", "")).startswith(HISTORY_FORMAT):
        history = _in_file(path, _history_of, data, problem)
        return SavedOptimum(history, None, None, str(path))
    if not isinstance(data, dict) or "success" not in data:
        raise ResultFileError(str(path), "not an ascentopt result.json (no \"success\" key)")
    report = _in_file(path, _Report, data, problem)
    beside = [path.parent / "attitude_history.json", path.parent / "trajectory.csv"]
    if beside[0].is_file():
        history = read_attitude_history(beside[0], problem)
        saved = history.payload_mass
        if saved is not None and abs(saved - report.payload) > 1e-6 * max(1.0, report.payload):
            raise ResultFileError(str(beside[0]), f"payload_mass_kg is {saved:g} kg, {path} says "
                                                  f"{report.payload:g} kg: the history is of another result")
        source = beside[0]
    elif beside[1].is_file():
        history = read_trajectory_csv(beside[1], problem, report.payload)
        source = beside[1]
    elif report.record is not None:
        history, source = AttitudeHistory.from_result(report.record), path
    else:
        raise FileNotFoundError(f"no attitude_history.json or trajectory.csv beside {path}")
    _check_end(history, report.insertion, problem, str(source), str(path))
    _check_liftoff(history, report.payload, problem, str(source), str(path))
    return SavedOptimum(history, report.insertion, report.launch_azimuth, str(source))


# -- result.json ------------------------------------------------------------------------------------

class _Report:
    """The keys of a result.json that verify reads, validated, and checked against its record."""

    def __init__(self, data: dict, problem: MissionProblem):
        f = Fields(data)
        success = f.boolean("success")
        name = f.string("problem", None, null=True, max_length=1000)
        if name is not None and name != problem.name:
            raise ResultFileError("problem", f"is the result of {excerpt(name)}, not of {problem.name!r}")
        fingerprint = f.string("mission_fingerprint", None, null=True, max_length=200)
        _check_fingerprint(fingerprint, problem, name)
        message = f.string("message", "", max_length=100_000)
        record = None
        if f.has("record"):
            record = AscentResult.from_record(f.get("record"))
            _agree("success", success, "record.success", record.success)
            _agree("mission_fingerprint", fingerprint or "", "record.mission_fingerprint", record.mission_fingerprint)
        if not success:
            raise NotAnOptimum(f"the result is not an optimum: {excerpt(message) if len(message) > 200 else message}")
        dry = problem.vehicle.liftoff_mass - problem.vehicle.payload_mass
        self.payload = f.number("payload_kg", minimum=0.0)
        if self.payload > dry:
            raise ResultFileError("payload_kg", f"{self.payload:g} kg is more than the vehicle's own mass "
                                                f"({dry:g} kg at lift-off without payload): no launcher lifts that")
        azimuth = f.number("launch_azimuth_deg", None, optional=True, minimum=-360.0, maximum=360.0)
        self.launch_azimuth = None if azimuth is None else math.radians(azimuth)
        insertion = f.table("insertion")
        assert insertion is not None
        self.insertion = _insertion(insertion)
        if record is not None:
            _agree("payload_kg", self.payload, "record.payload_mass", record.payload_mass)
            _agree("launch_azimuth_deg", self.launch_azimuth, "record.launch_azimuth", record.launch_azimuth)
            if record.insertion is None:
                raise ResultFileError("record.insertion", "is null in a successful result")
            for key, mine, theirs in (("time_s", self.insertion.time, record.insertion.time),
                                      ("altitude_km", self.insertion.altitude, record.insertion.altitude),
                                      ("speed_m_s", self.insertion.speed, record.insertion.speed),
                                      ("mass_kg", self.insertion.mass, record.insertion.mass)):
                _agree(f"insertion.{key}", mine, f"record.insertion ({key})", theirs)
        self.record = record


def _check_fingerprint(fingerprint: str | None, problem: MissionProblem, solved_for: str | None = None) -> None:
    """The file's mission fingerprint, when it records one, is the mission's."""
    if fingerprint and problem.fingerprint and fingerprint != problem.fingerprint:
        theirs = f"mission {excerpt(solved_for)} " if solved_for else "a mission "
        where = f" in {problem.source_file}" if problem.source_file else ""
        raise ResultFileError("mission_fingerprint", f"solved for {theirs}(fingerprint {fingerprint[:12]}), not for "
                                                     f"the mission given, {problem.name!r}{where} (fingerprint "
                                                     f"{problem.fingerprint[:12]}): a value differs; verify it "
                                                     f"against the mission it was solved for, or solve this one")


def _agree(key: str, mine, other_key: str, theirs) -> None:
    """A report key and its record field are the same value (the record is written with it)."""
    if isinstance(mine, float) and isinstance(theirs, float):
        same = (math.isnan(mine) and math.isnan(theirs)) or abs(mine - theirs) <= 1e-9 * max(1.0, abs(theirs))
    else:
        same = mine == theirs
    if not same:
        raise ResultFileError(key, f"is {excerpt(mine)}, but {other_key} is {excerpt(theirs)}: the file was "
                                   f"edited (the two are written together)")


def _insertion(t: Fields) -> Insertion:
    """The ``insertion`` table of a result.json (report units) in SI."""
    deg = math.radians
    return Insertion(
        time=t.number("time_s", positive=True), altitude=1e3 * t.number("altitude_km", minimum=-1e3, maximum=1e6),
        speed=t.number("speed_m_s", positive=True, maximum=1e5),
        flight_path_angle=deg(t.number("flight_path_angle_deg", minimum=-90.0, maximum=90.0)),
        semi_major_axis=t.number("a_m"), eccentricity=t.number("e", minimum=0.0),
        inclination=deg(t.number("inclination_deg", minimum=0.0, maximum=180.0)),
        raan=deg(t.number("raan_deg", minimum=-360.0, maximum=360.0)),
        argument_of_perigee=deg(t.number("argp_deg", minimum=-360.0, maximum=360.0)),
        true_anomaly=deg(t.number("true_anomaly_deg", minimum=-360.0, maximum=360.0)),
        perigee_altitude=1e3 * t.number("perigee_altitude_km"), apogee_altitude=1e3 * t.number("apogee_altitude_km"),
        mass=t.number("mass_kg", positive=True))


# -- attitude_history.json ----------------------------------------------------------------------------

def read_attitude_history(path: str | Path, problem: MissionProblem) -> AttitudeHistory:
    """An attitude_history.json, validated, with the mission's phases."""
    path = Path(path)
    data = _in_file(path, load_json, path)
    return _in_file(path, _history_of, data, problem)


def _history_of(data, problem: MissionProblem) -> AttitudeHistory:
    f = Fields(data)
    kind = f.string("format", max_length=200)
    if not kind.startswith(HISTORY_FORMAT):
        raise ResultFileError("format", f"is {excerpt(kind)}, not {HISTORY_FORMAT!r}")
    _check_fingerprint(f.string("mission_fingerprint", None, null=True, max_length=200), problem)
    payload = f.number("payload_mass_kg", None, optional=True, minimum=0.0)
    phases = []
    for p in f.tables("phases", min_count=1):
        time = p.array("time_s", ndim=1, min_length=2)
        n = time.size
        if np.any(np.diff(time) < 0):
            raise ResultFileError(p.child("time_s"), "must not decrease")

        def series(key: str, optional: bool = False, rows: int | None = None, p: Fields = p, n: int = n):
            return _series(p, key, n, optional, rows)

        throttle = series("throttle", optional=True)
        if throttle is not None and (np.any(throttle < 0) or np.any(throttle > 1 + 1e-9)):
            raise ResultFileError(p.child("throttle"), "must lie between 0 and 1")
        mass = series("mass_kg", optional=True)
        if mass is not None and np.any(mass <= 0):
            raise ResultFileError(p.child("mass_kg"), "must be positive")
        phases.append(HistoryPhase(time, series("pitch_rad"), series("yaw_rad"), series("pitch_rate_rad_s", True),
                                   series("yaw_rate_rad_s", True), throttle, series("position_m", rows=3),
                                   series("velocity_m_s", rows=3), p.string("name", "", max_length=1000), mass))
    history = AttitudeHistory(phases, payload, f.string("source", "", max_length=10_000))
    _check_phases(history, problem, "phases")
    return history


def _series(p: Fields, key: str, n: int, optional: bool, rows: int | None) -> np.ndarray | None:
    """One series of a history phase: ``n`` points (3 x n with ``rows``), finite; None when
    ``optional`` and absent or null."""
    if optional and p.get(key, None) is None:
        return None
    value = p.array(key, ndim=1 if rows is None else 2, rows=rows)
    if value.shape[-1] != n:
        raise ResultFileError(p.child(key), f"has {value.shape[-1]} points, time_s has {n}")
    return value


# -- trajectory.csv ------------------------------------------------------------------------------------

def read_trajectory_csv(path: str | Path, problem: MissionProblem,
                        payload_mass: float | None = None) -> AttitudeHistory:
    """The attitude history in a trajectory.csv of ``ascentopt solve`` (one row per NLP point, a
    phase column, then "name [unit]" columns; angles in deg), every row and value validated."""
    path = Path(path)
    try:
        size = path.stat().st_size
        if size > MAX_CSV_BYTES:
            raise ResultFileError(str(path), f"is {size / 2**20:.0f} MB, more than any trajectory.csv of "
                                             f"ascentopt ({MAX_CSV_BYTES / 2**20:.0f} MB)")
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ResultFileError(str(path), f"not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    except OSError as exc:
        raise ResultFileError(str(path), f"cannot be read ({exc.strerror or exc})") from None
    return _in_file(path, _history_of_csv, text, problem, payload_mass)


def _history_of_csv(text: str, problem: MissionProblem, payload_mass: float | None) -> AttitudeHistory:
    if not text:
        raise ResultFileError("", "is empty")
    if not text.endswith("\n"):
        raise ResultFileError(f"line {text.count(chr(10)) + 1}", "ends mid-row (no line end after the last row): "
                                                                  "the file was cut short")
    try:
        rows = list(csv.reader(io.StringIO(text, newline="")))
    except csv.Error as exc:
        raise ResultFileError("", f"not a CSV file ({exc})") from None
    header = [h.split(" [")[0] for h in rows[0]]
    column = {name: k for k, name in enumerate(header)}
    missing = [n for n in ("phase", *_CSV_COLUMNS) if n not in column]
    if missing:
        raise ResultFileError("header", f"not a trajectory.csv of ascentopt: no column {', '.join(missing)}")
    order: list[str] = []
    grouped: dict[str, list[list[float]]] = {}
    for line, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise ResultFileError(f"line {line}", f"has {len(row)} fields, the header {len(header)} "
                                                  f"(the file was cut short or edited)")
        name = row[column["phase"]]
        if name not in grouped:
            order.append(name)
            grouped[name] = []
        elif name != order[-1]:
            raise ResultFileError(f"line {line}", f"phase {excerpt(name)} appears again after {excerpt(order[-1])}")
        values = []
        for key in _CSV_COLUMNS:
            cell = row[column[key]]
            try:
                value = float(cell)
            except ValueError:
                value = math.nan
            if not math.isfinite(value):
                raise ResultFileError(f"line {line}, column {rows[0][column[key]]!r}",
                                      f"{excerpt(cell)} is not a finite number")
            values.append(value)
        grouped[name].append(values)
    if not order:
        raise ResultFileError("", "has a header and no rows")
    phases = []
    for name in order:
        v = np.array(grouped[name]).T
        if v.shape[1] < 2:
            raise ResultFileError(f"phase {excerpt(name)}", "has fewer than 2 rows")
        if np.any(np.diff(v[0]) < 0):
            raise ResultFileError(f"phase {excerpt(name)}", "time must not decrease")
        if np.any(v[5] < 0) or np.any(v[5] > 1 + 1e-9):
            raise ResultFileError(f"phase {excerpt(name)}", "throttle must lie between 0 and 1")
        if np.any(v[12] <= 0):
            raise ResultFileError(f"phase {excerpt(name)}", "mass must be positive")
        rad = np.radians
        phases.append(HistoryPhase(v[0], rad(v[1]), rad(v[2]), rad(v[3]), rad(v[4]), v[5], v[6:9], v[9:12], name,
                                   v[12]))
    history = AttitudeHistory(phases, payload_mass)
    _check_phases(history, problem, "phase column")
    return history


# -- agreement with the mission and the result ------------------------------------------------------------

def _check_phases(history: AttitudeHistory, problem: MissionProblem, where: str) -> None:
    names = [p.name for p in history.phases]
    wanted = [p.name for p in problem.phases]
    if len(names) != len(wanted):
        raise ResultFileError(where, f"{len(names)} phases, the mission {problem.name!r} has {len(wanted)}")
    for k, (name, mission) in enumerate(zip(names, wanted)):
        if name and name != mission:
            raise ResultFileError(where, f"phase {k + 1} is {excerpt(name)}, the mission's is {mission!r}")


def _check_end(history: AttitudeHistory, insertion: Insertion, problem: MissionProblem, source: str,
               result: str) -> None:
    final = history.final_state()
    if final is None:
        raise ResultFileError(source, "the attitude history has no reference trajectory")
    end = make_insertion(problem.earth, history.end_time(len(history) - 1), final)
    off = (abs(end.time - insertion.time) > END_TIME_TOLERANCE
           or abs(end.altitude - insertion.altitude) > END_ALTITUDE_TOLERANCE
           or abs(end.speed - insertion.speed) > END_SPEED_TOLERANCE
           or (math.isfinite(end.mass) and abs(end.mass - insertion.mass) > END_MASS_TOLERANCE))
    if off:
        raise ResultFileError(source, f"ends at t = {end.time:.3f} s, altitude {end.altitude / 1e3:.3f} km, speed "
                                      f"{end.speed:.3f} m/s, mass {end.mass:.3f} kg, but the insertion in {result} is "
                                      f"at t = {insertion.time:.3f} s, {insertion.altitude / 1e3:.3f} km, "
                                      f"{insertion.speed:.3f} m/s, {insertion.mass:.3f} kg: the trajectory was cut "
                                      f"short or is left from another solve"
                                      + (" (remove it to fly trajectory.csv)" if source.endswith(".json") else ""))


def _check_liftoff(history: AttitudeHistory, payload: float, problem: MissionProblem, source: str,
                   result: str) -> None:
    first = history.phases[0]
    if first.mass is None:
        return
    vehicle = problem.vehicle
    expected = vehicle.liftoff_mass - vehicle.payload_mass + payload
    if abs(first.mass[0] - expected) > 1e-6 * vehicle.liftoff_mass + END_MASS_TOLERANCE:
        carried = first.mass[0] - vehicle.liftoff_mass + vehicle.payload_mass
        raise ResultFileError(f"{result}: payload_kg", f"is {payload:g} kg, but the trajectory in {source} lifts off "
                                                      f"at {first.mass[0]:.3f} kg, the vehicle with a payload of "
                                                      f"{carried:.3f} kg")


def _in_file(path: Path, reader, *args):
    """``reader(*args)`` with a :class:`ResultFileError` located in ``path``."""
    try:
        return reader(*args)
    except ResultFileError as exc:
        if exc.path.startswith(str(path)):
            raise
        raise ResultFileError(f"{path}: {exc.path}" if exc.path else str(path), exc.rule) from None

