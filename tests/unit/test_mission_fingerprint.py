"""The mission fingerprint (ascentopt/mission/fingerprint.py): what a result records of the mission
it was solved for. The same for the same mission however it is written; different for any value."""

from __future__ import annotations

import dataclasses
import re
import shutil
from pathlib import Path

import pytest

from ascentopt.mission.problem import MissionProblem

ROOT = Path(__file__).resolve().parents[2]
PROBLEMS = ROOT / "problems"
TEXT = (PROBLEMS / "thesis_300km.toml").read_text()


def fingerprint(tmp_path: Path, text: str, name: str = "mission.toml") -> str:
    path = tmp_path / name
    path.write_text(text)
    return MissionProblem.from_toml(path).fingerprint


def test_comments_whitespace_order_and_units_do_not_change_it(tmp_path):
    base = fingerprint(tmp_path, TEXT)
    assert re.fullmatch(r"[0-9a-f]{64}", base)
    assert fingerprint(tmp_path, re.sub(r"#[^\n]*", "", TEXT)) == base                    # no comments
    assert fingerprint(tmp_path, TEXT.replace(" = ", "   =   ") + "\n\n\n") == base       # whitespace
    assert fingerprint(tmp_path, TEXT.replace("altitude_km = 300.0", "altitude_m = 300000")) == base
    assert fingerprint(tmp_path, TEXT.replace("altitude_km = 300.0", "altitude_km = 300")) == base
    # the [target] table moved to the end of the file
    target = re.search(r"(?ms)^\[target\]\n.*?(?=^\[)", TEXT).group(0)
    assert fingerprint(tmp_path, TEXT.replace(target, "") + "\n" + target) == base
    # another file name, same content
    assert fingerprint(tmp_path, TEXT, "copy.toml") == base


@pytest.mark.parametrize(("old", "new"), [
    ("altitude_km = 300.0", "altitude_km = 300.001"),
    ("altitude_km = 300.0", "altitude_km = 350.0"),
    ('name = "stage 3 burn"', 'name = "stage 3 Burn"'),      # (a trailing space is no name: limits.NAME_RULE)
    ("gimbal_limit_deg = 6.0", "gimbal_limit_deg = 5.0"),
    ("[target]", "[target]\ninclination_deg = 30.0"),
])
def test_any_value_changes_it(tmp_path, old, new):
    assert old in TEXT
    assert fingerprint(tmp_path, TEXT.replace(old, new, 1)) != fingerprint(tmp_path, TEXT)


def test_the_aerodynamic_table_file_is_part_of_it(tmp_path):
    """A mission naming a .csv aero table: the table's content counts, not only its name."""
    shutil.copy(ROOT / "ascentopt" / "data" / "generic_slender_launcher.csv", tmp_path / "aero.csv")
    text = TEXT.replace('table = "generic_slender_launcher"', 'table = "aero.csv"')
    assert text != TEXT
    before = fingerprint(tmp_path, text)
    lines = (tmp_path / "aero.csv").read_text().splitlines(keepends=True)
    numbers = [k for k, line in enumerate(lines) if line[:1].isdigit()]
    row = lines[numbers[3]].split(",")
    row[-1] = f"{float(row[-1]) * 1.01:.6g}\n"
    lines[numbers[3]] = ",".join(row)
    (tmp_path / "aero.csv").write_text("".join(lines))
    assert fingerprint(tmp_path, text) != before


def test_a_variant_made_with_replace_keeps_it():
    problem = MissionProblem.from_toml(PROBLEMS / "thesis_300km.toml")
    variant = dataclasses.replace(problem, description="planar variant")
    assert variant.fingerprint == problem.fingerprint
    assert problem == dataclasses.replace(problem, fingerprint="")   # not part of equality
