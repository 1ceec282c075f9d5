"""JSON-lines checkpoints (ascentopt.checkpoint): the header that names a campaign, records that
survive a torn write, the refusals, and content hashes equal across processes."""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from ascentopt.checkpoint import Checkpoint, CheckpointError, append_line, canonical, content_hash, read_lines

ROOT = Path(__file__).resolve().parents[2]
MISSION = ROOT / "problems" / "thesis_300km.toml"
IDENTITY = {"seed": 3, "mission": "a" * 32, "payload_kg": None}


def test_records_are_read_back_and_a_torn_last_line_is_cut(tmp_path):
    path = tmp_path / "c.jsonl"
    with Checkpoint.open(path, "demo", IDENTITY, resume=False, about={"runs": 3}) as store:
        assert store.records == []
        store.append({"index": 0, "value": 1.5})
        store.append({"index": 1, "value": float("nan")})        # JSON has no NaN: null
    with path.open("a") as stream:                                 # a write cut by a crash
        stream.write('{"index": 2, "val')
    again = Checkpoint.open(path, "demo", IDENTITY, resume=True)
    assert again.records == [{"index": 0, "value": 1.5}, {"index": 1, "value": None}]
    assert again.damaged == 1
    again.append({"index": 2, "value": 2.0})                       # the torn tail is cut first
    again.close()
    lines = path.read_text().splitlines()
    assert len(lines) == 4 and json.loads(lines[-1]) == {"index": 2, "value": 2.0}
    header = json.loads(lines[0])
    assert header["format"] == "ascentopt checkpoint" and header["kind"] == "demo"
    assert header["identity"] == IDENTITY and header["about"]["runs"] == 3


def test_another_campaign_or_a_second_start_is_refused(tmp_path):
    path = tmp_path / "c.jsonl"
    Checkpoint.open(path, "demo", IDENTITY, resume=False).close()
    with pytest.raises(CheckpointError, match=r"holds a demo campaign already \(0 records\): resume it"):
        Checkpoint.open(path, "demo", IDENTITY, resume=False)
    other = {**IDENTITY, "seed": 4, "mission": "b" * 32}
    with pytest.raises(CheckpointError, match=r"another campaign \(the mission differs; seed: 3 in the "
                                              r"checkpoint, 4 now\)"):
        Checkpoint.open(path, "demo", other, resume=True, labels={"mission": "the mission"})
    with pytest.raises(CheckpointError, match="is not an ascentopt other checkpoint"):
        Checkpoint.open(path, "other", IDENTITY, resume=True)
    (tmp_path / "plain.jsonl").write_text('{"index": 0}\n')
    with pytest.raises(CheckpointError, match="not an ascentopt demo checkpoint"):
        Checkpoint.open(tmp_path / "plain.jsonl", "demo", IDENTITY, resume=True)


def test_invalid_records_are_left_out(tmp_path):
    path = tmp_path / "c.jsonl"
    with Checkpoint.open(path, "demo", IDENTITY, resume=False) as store:
        for record in ({"index": 0}, {"index": -1}, {"index": "1"}, {"index": 2}):
            store.append(record)
    with path.open("a") as stream:
        stream.write("[1, 2]\n" + "[" * 100_000 + "\n")            # not a record; nested past the parser
    store = Checkpoint.open(path, "demo", IDENTITY, resume=True,
                            valid=lambda r: isinstance(r.get("index"), int) and r["index"] >= 0)
    assert [r["index"] for r in store.records] == [0, 2] and store.damaged == 4


def test_append_line_is_one_line_per_record(tmp_path):
    path = tmp_path / "points.jsonl"
    append_line(path, {"key": "a", "x": np.float64(1.25)})
    path.write_text(path.read_text() + '{"key": "b"')               # torn
    append_line(path, {"key": "c"})
    values, bad = read_lines(path)
    assert values == [{"key": "a", "x": 1.25}, {"key": "c"}] and bad == 0


def test_content_hash_is_the_same_in_another_process_and_sees_a_change():
    from ascentopt.mission.problem import MissionProblem
    problem = dataclasses.replace(MissionProblem.from_toml(MISSION), source_file=None)
    here = content_hash(problem)
    code = ("import dataclasses; from ascentopt.checkpoint import content_hash; "
            "from ascentopt.mission.problem import MissionProblem; "
            f"print(content_hash(dataclasses.replace(MissionProblem.from_toml({str(MISSION)!r}), source_file=None)))")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    there = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert there.stdout.strip() == here
    stage = problem.vehicle.stages[0]
    heavier = dataclasses.replace(problem, vehicle=dataclasses.replace(
        problem.vehicle, stages=(dataclasses.replace(stage, dry_mass=stage.dry_mass + 1e-9),
                                 *problem.vehicle.stages[1:])))
    assert content_hash(heavier) != here
    assert canonical(0.1) != canonical(float(np.nextafter(0.1, 1.0)))          # floats exactly
    assert canonical(np.arange(3.0)) != canonical(np.arange(3.0) + 1e-12)
