"""Names, sizes, file reading and "did you mean" of the mission loader (``mission/limits.py``,
``mission/source.py``, ``mission/_reader.py``).

Each test breaks one thing in a shipped mission and checks the one-line message: the key path,
the rule, and at most a short excerpt of the bad value. The numbers come from the shipped files
(``problems/thesis_300km.toml``: Hsiao 2010 Table 3.2; ``problems/delta_iii.toml``: Betts 2010
Example 6.15) and from the bounds the module docstrings state.
"""

from __future__ import annotations

import copy
import time
from pathlib import Path

import numpy as np
import pytest

from ascentopt.errors import ProblemError
from ascentopt.mission.limits import NAME_RULE, excerpt, name_problem
from ascentopt.mission.problem import MissionProblem
from tests.unit.test_problem_validation import drop, loads, mission, put, rejects

REPO = Path(__file__).resolve().parents[2]
THESIS = REPO / "problems" / "thesis_300km.toml"


def from_text(tmp_path, text: str | bytes) -> MissionProblem:
    path = tmp_path / "mission.toml"
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return MissionProblem.from_toml(path)


def file_error(tmp_path, text: str | bytes) -> str:
    with pytest.raises(ProblemError) as info:
        from_text(tmp_path, text)
    message = str(info.value)
    assert "\n" not in message and len(message) < 400, message[:500]
    return message


# -- the one name rule ------------------------------------------------------------------------------

def test_the_rule_is_stated_once_and_names_every_character_class():
    assert NAME_RULE == ("1 to 64 characters: ASCII letters, digits, spaces and - _ . + / ( ), "
                         "not starting or ending with a space")


@pytest.mark.parametrize("name", ["a", "9", "stage 1", "stage-1_b", "S1 (solid)", "core+strap/ons", "v1.2",
                                  "x" * 64, "solids (ground-lit)", "6 solids + core"])
def test_names_the_rule_accepts(name):
    assert name_problem(name) is None


@pytest.mark.parametrize("name, problem", [
    ("stage [1]", 'contains "["'),            # the Monte Carlo's "thrust[<element>]" keys
    ("stage 1]", 'contains "]"'),
    ("a,b", 'contains ","'),                  # the CLI's "--elements a,b" lists
    ("a:b", 'contains ":"'),                  # the NLP's "sensitivity[<kind>:<element>]" offsets
    ('say "x"', "contains a double quote"),
    ("{x}", 'contains "{"'),
    ("", "is empty"),
    (" lead", "starts or ends with a space"),
    ("trail ", "starts or ends with a space"),
    ("x" * 65, "is 65 characters long"),
    ("tab\there", "contains the character U+0009"),
    ("new\nline", "contains the character U+000A"),
    ("nul\x00", "contains the character U+0000"),
    ("caf\u00e9", 'contains "\u00e9"'),
    ("\u202eevil", "contains the character U+202E"),     # right-to-left override
])
def test_names_the_rule_refuses(name, problem):
    assert name_problem(name) == problem


@pytest.mark.parametrize("path", ["vehicle.stages[0].name", "phases[2].name"])
def test_the_rule_applies_to_stages_and_phases(path):
    rejects(put(mission(), path, "stage [1]"), path,
            f'"stage [1]" contains "["; a name has {NAME_RULE}')


def test_the_rule_applies_to_boosters_and_jettisonables():
    rejects(put(mission("delta_iii"), "vehicle.boosters[1].name", "solids, air-lit"), "vehicle.boosters[1].name",
            '"solids, air-lit" contains ","')
    rejects(put(mission(), "vehicle.jettisonables", [{"name": " fairing", "mass_kg": 10.0}]),
            "vehicle.jettisonables[0].name", '" fairing" starts or ends with a space')


def _renamed(node, old: str, new: str):
    """``node`` with every string ``old`` (a name and its references) replaced by ``new``."""
    if isinstance(node, dict):
        return {k: _renamed(v, old, new) for k, v in node.items()}
    if isinstance(node, list):
        return [_renamed(v, old, new) for v in node]
    return new if node == old else node


def test_a_name_the_rule_accepts_keys_the_monte_carlo_inputs():
    # every character the rule admits survives the Monte Carlo's "thrust[<element>]" keys
    from ascentopt.verification.dispersions import draw_inputs, perturbation_from_inputs
    odd = "core (1.0)/x+y-z_w"
    data = _renamed(mission("delta_iii"), "core", odd)
    data["dispersions"] = {"thrust": {"distribution": "normal", "sigma": 0.01}}
    problem = loads(data)
    inputs = draw_inputs(problem, np.random.default_rng(0))
    assert f"thrust[{odd}]" in inputs
    assert set(perturbation_from_inputs(problem, inputs).thrust) == {e.name for e in problem.vehicle.elements}


# -- excerpts: a bad value is quoted short ------------------------------------------------------------

def test_excerpt_cuts_long_values_and_escapes_unprintable_ones():
    assert excerpt("x" * 2_000_000) == '"' + "x" * 40 + '..." (2000000 characters)'
    assert excerpt("a\x00b\"c") == '"a\\x00b\\"c"'
    assert excerpt("short") == '"short"'


def test_a_name_of_2_000_000_characters_gives_a_short_message():
    error = rejects(put(mission(), "phases[0].name", "x" * 2_000_000), "phases[0].name",
                    '"' + "x" * 40 + '..." (2000000 characters) is longer than 4096 characters')
    assert len(str(error)) < 200


def test_bad_values_are_quoted_short_everywhere():
    long = "y" * 3000
    short = '"' + "y" * 40 + '..." (3000 characters)'
    rejects(put(mission(), "phases[0].name", long), "phases[0].name", f"{short} is 3000 characters long")
    rejects(put(mission(), "phases[0].burning", [long]), "phases[0].burning", f"{short} is not a stage or booster")
    rejects(put(mission(), "phases[0].jettison", [long]), "phases[0].jettison", f"{short} is not part of the vehicle")
    rejects(put(mission(), "target.kind", long), "target.kind", f"{short} is not one of")
    rejects(put(mission(), "environment.earth", long), "environment.earth", f"{short} is not one of")


def test_a_long_key_is_cut_in_the_key_path():
    data = mission()
    data["target"]["k" * 65] = 1.0
    rejects(data, 'target."' + "k" * 40 + '..." (65 characters)', "is a key of 65 characters; keys have at most 64")


def test_a_key_that_is_not_bare_is_quoted_in_the_key_path():
    rejects(put(mission(), "target", {**mission()["target"], "a b": 1}), 'target."a b"', "unknown key")


def test_an_aerodynamic_table_path_is_cut_in_its_message():
    path = "/nonexistent/" + "z" * 300 + ".csv"
    error = rejects(put(mission(), "vehicle.aerodynamics.table", path), "vehicle.aerodynamics",
                    "aerodynamic table /nonexistent/zzz")
    assert len(str(error)) < 300 and "zzz.csv" in str(error)


def test_huge_integers_are_shown_by_their_size():
    rejects(put(mission("delta_iii"), "vehicle.boosters[0].count", 16 ** 4000), "vehicle.boosters[0].count",
            "must be at most 64, got an integer of about 4817 digits")


# -- sizes -----------------------------------------------------------------------------------------

def test_strings_have_bounds():
    rejects(put(mission(), "name", "n" * 257), "name", '"' + "n" * 40 + '..." (257 characters) is longer than 256')
    rejects(put(mission(), "description", "d" * 4097), "description",
            '"' + "d" * 40 + '..." (4097 characters) is longer than 4096 characters')
    rejects(put(mission(), "description", "bell\x07"), "description",
            '"bell\\x07" contains the control character U+0007')
    rejects(put(mission(), "vehicle.aerodynamics.table", "a\x00b.csv"), "vehicle.aerodynamics.table",
            '"a\\x00b.csv" contains the control character U+0000')
    # a description may run over lines and hold tabs
    assert loads(put(mission(), "description", "two\nlines\tand a tab")).description == "two\nlines\tand a tab"


def test_arrays_and_tables_have_bounds():
    rejects(put(mission(), "phases[0].burning", ["stage 1"] * 1001), "phases[0].burning",
            "has 1001 entries, more than 1000")
    rejects(put(mission(), "phases[0].burning", ["stage 1"] * 33), "phases[0].burning",
            "has 33 entries, more than 32")
    stages = mission()["vehicle"]["stages"]
    rejects(put(mission(), "vehicle.stages", [copy.deepcopy(stages[0]) for _ in range(33)]), "vehicle.stages",
            "has 33 entries, more than 32")
    phases = mission()["phases"]
    rejects(put(mission(), "phases", [copy.deepcopy(phases[0]) for _ in range(65)]), "phases",
            "has 65 entries, more than 64")
    data = mission()
    data["target"].update({f"k{i}": 1 for i in range(1001)})
    rejects(data, "target", f"has {len(data['target'])} keys, more than 1000")


def test_nesting_depth_is_bounded_without_recursion():
    deep: object = 1.0
    for _ in range(20):
        deep = [deep]
    rejects(put(mission(), "target.altitude_km", deep), "target.altitude_km" + "[0]" * 8,
            "nests tables or arrays deeper than 10 levels")
    chain: dict = {}
    node = chain
    for _ in range(50_000):            # what a dotted key a.a.a... = 1 parses into
        node["a"] = {}
        node = node["a"]
    data = mission()
    data["x"] = chain
    with pytest.raises(ProblemError, match="nests tables or arrays deeper than 10 levels"):
        loads(data)


# -- the file: size, encoding, nesting before parsing, tomllib's errors --------------------------------------

def test_a_file_above_1_mb_is_not_read(tmp_path):
    message = file_error(tmp_path, THESIS.read_text().replace('name = "stage 1 burn"',
                                                              'name = "' + "x" * 2_000_000 + '"'))
    assert message.endswith("larger than 1000000 bytes; a mission file is a few kB")


def test_dev_zero_is_not_read_to_the_end():
    with pytest.raises(ProblemError, match="/dev/zero: larger than 1000000 bytes"):
        MissionProblem.from_toml("/dev/zero")


def test_a_byte_order_mark_is_allowed(tmp_path):
    problem = from_text(tmp_path, b"\xef\xbb\xbf" + THESIS.read_bytes())
    assert problem.vehicle.liftoff_mass == MissionProblem.from_toml(THESIS).vehicle.liftoff_mass


def test_utf16_and_invalid_bytes_are_not_utf8(tmp_path):
    assert "not UTF-8 text" in file_error(tmp_path, THESIS.read_text().encode("utf-16"))
    assert "not UTF-8 text (invalid start byte at byte 10)" in file_error(tmp_path, b'name = "ab\xff"\n')


@pytest.mark.parametrize("value", ["[" * 500 + "]" * 500, "{a=" * 500 + "1" + "}" * 500, "[" * 11 + "]" * 11])
def test_nesting_is_bounded_before_parsing(tmp_path, value):
    text = THESIS.read_text().replace("payload_mass_kg = 30.0", "payload_mass_kg = " + value)
    assert file_error(tmp_path, text).endswith(
        "line 29: arrays, tables or dotted keys nested more than 10 deep (the shipped missions need 2)")


def test_a_deep_dotted_key_is_refused_before_tomllib_spends_minutes_on_it(tmp_path):
    # tomllib took 70 s (and about 10 GB) for this 100 kB line
    begun = time.perf_counter()
    message = file_error(tmp_path, "a" + ".a" * 50_000 + " = 1\n" + THESIS.read_text())
    assert "line 1: arrays, tables or dotted keys nested more than 10 deep" in message
    assert time.perf_counter() - begun < 10.0


def test_brackets_and_dots_inside_strings_and_comments_do_not_count(tmp_path):
    odd = '"""[[[[[[[[[[[[ a.b.c.d.e.f.g.h.i.j.k.l """  # [[[[[[[[[[[[ a.b.c.d.e.f.g.h.i.j.k'
    text = THESIS.read_text().replace('description = "', f'description = {odd}\nx_description = "')
    with pytest.raises(ProblemError, match=r"^x_description: unknown key"):
        from_text(tmp_path, text)


def test_an_integer_of_more_than_4300_digits(tmp_path):
    text = THESIS.read_text().replace("payload_mass_kg = 30.0", "payload_mass_kg = " + "9" * 5000)
    assert file_error(tmp_path, text).endswith(
        "line 29: an integer of more than 4300 digits (Python's limit on reading integers); no quantity needs one")
    # a hexadecimal one is read (no decimal conversion), and is too large for a float
    text = THESIS.read_text().replace("payload_mass_kg = 30.0", "payload_mass_kg = 0x" + "f" * 20000)
    assert file_error(tmp_path, text) == \
        "vehicle.payload_mass_kg: must be a finite number, got an integer too large for a float"


def test_other_toml_errors_keep_their_line(tmp_path):
    assert "not valid TOML (Invalid date or datetime (at line 1, column 8))" in \
        file_error(tmp_path, "name = 1979-02-30\n")
    assert "not valid TOML (Cannot overwrite a value" in file_error(tmp_path, "name = 'a'\nname = 'b'\n")


def test_a_long_or_null_path_is_one_short_line():
    with pytest.raises(ProblemError, match=r"^cannot read mission file a.*: embedded null byte$"):
        MissionProblem.from_toml("a\x00b.toml")
    with pytest.raises(ProblemError) as info:
        MissionProblem.from_toml("p" * 5000 + ".toml")
    assert len(str(info.value)) < 300 and "(5005 characters)" in str(info.value)


# -- "did you mean": only a key of the same meaning and unit dimension ------------------------------------------

def _delta_with_limits(**limits) -> dict:
    return put(mission("delta_iii"), "path_limits", {"max_pitch_rate_deg_s": 5.0, **limits})


def test_an_angle_key_never_suggests_an_angular_rate():
    # the case: max_yaw_rate_deg once suggested max_pitch_rate_deg_s (another meaning and unit)
    error = rejects(_delta_with_limits(max_yaw_rate_deg=5.0), "path_limits.max_yaw_rate_deg",
                    "unknown key (deg is a unit of angle, but max_yaw_rate is an angular rate: its units are "
                    "deg_s and rad_s)")
    assert "did you mean" not in str(error) and "pitch" not in str(error)
    data = put(mission("delta_iii"), "path_limits", {"max_yaw_rate_deg_s": 5.0, "max_pitch_rate_deg": 5.0})
    error = rejects(data, "path_limits.max_pitch_rate_deg",
                    "unknown key (deg is a unit of angle, but max_pitch_rate is an angular rate")
    assert "did you mean" not in str(error)


@pytest.mark.parametrize("key, hint", [
    ("max_pitch_rat_deg_s", 'did you mean "max_pitch_rate_deg_s"?'),    # a close spelling, the same unit
    ("max_pitch_rate_degs", 'did you mean "max_pitch_rate_deg_s"?'),    # the same letters
    ("max_alpha_dg", 'did you mean "max_alpha_deg"?'),
    ("max_alpha_rad", None),                                             # max_alpha in rad: known, no hint
    ("max_yaw_rat_rad_s", 'did you mean "max_yaw_rate_rad_s"?'),
])
def test_close_spellings_of_the_same_dimension_are_suggested(key, hint):
    data = _delta_with_limits()
    data["path_limits"][key] = 1.0
    if hint is None:
        assert loads(data).path.max_alpha == pytest.approx(1.0)
        return
    rejects(data, f"path_limits.{key}", f"unknown key ({hint})")


@pytest.mark.parametrize("key", ["max_altitude_km",            # not min_altitude: the opposite
                                 "max_pitch_acceleration_g",   # not max_axial_acceleration_g
                                 "max_roll_rate_deg_s"])       # not max_pitch_rate_deg_s
def test_no_suggestion_of_another_meaning(key):
    data = _delta_with_limits(max_yaw_rate_deg_s=5.0)
    data["path_limits"][key] = 1.0
    error = rejects(data, f"path_limits.{key}", "unknown key")
    assert str(error) == f"path_limits.{key}: unknown key"


def test_a_quantity_without_its_unit_or_with_a_unit_when_dimensionless():
    rejects(put(drop(mission(), "target.altitude_km"), "target.altitude", 300.0), "target.altitude_m",
            "is required (write altitude_m or altitude_km)")
    rejects(put(mission(), "target.altitude", 300.0), "target.altitude",
            "unknown key (altitude is a length: write altitude_m or altitude_km)")
    rejects(put(mission("delta_iii"), "target.eccentricity_deg", 0.5), "target.eccentricity_deg",
            "unknown key (deg is a unit of angle, but eccentricity is dimensionless: write it without a unit suffix)")


def test_a_missing_quantity_points_at_the_key_written_in_another_dimension():
    data = drop(mission(), "target.altitude_km")
    rejects(put(data, "target.altitude_kg", 300.0), "target.altitude_m",
            'is required (write altitude_m or altitude_km); found unknown key "altitude_kg", but kg is a unit of '
            "mass, not of length")


def test_a_swapped_pair_of_letters_is_a_close_spelling():
    rejects(put(mission(), "vehicle.stages[0].engine.ips_s", 1.0), "vehicle.stages[0].engine.ips_s",
            'unknown key (did you mean "isp_s"?)')
