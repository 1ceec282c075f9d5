"""The bounded argument types of ``ascentopt/cli/_args.py``: every number finite and in its range,
every refusal one short argparse line (exit 2), whatever the text."""

from __future__ import annotations

import argparse
import contextlib
import io

import pytest

from ascentopt.cli import main
from ascentopt.cli._args import integer_between, name_list, number_between, number_list


def refusal(parse, text: str) -> str:
    with pytest.raises(argparse.ArgumentTypeError) as info:
        parse(text)
    return str(info.value)


def test_integer_between():
    runs = integer_between(1, 1_000_000)
    assert runs("12") == 12 and runs(" 7 ") == 7
    assert refusal(runs, "0") == "must be an integer from 1 to 1000000, got 0"
    assert refusal(runs, "1e9") == 'must be an integer from 1 to 1000000, got "1e9"'
    assert refusal(runs, "nan") == 'must be an integer from 1 to 1000000, got "nan"'
    # 5000 digits: int() would refuse with Python's 4300-digit limit; the message stays short
    assert refusal(runs, "9" * 5000) == ('must be an integer from 1 to 1000000, got "' + "9" * 40
                                         + '..." (5000 characters)')
    seed = integer_between(0, 2 ** 64 - 1, "seeds are 64-bit integers")
    assert seed(str(2 ** 64 - 1)) == 2 ** 64 - 1
    assert refusal(seed, str(2 ** 64)) == ("must be an integer from 0 to 18446744073709551615, got "
                                           "18446744073709551616 (seeds are 64-bit integers)")


def test_number_between():
    payload = number_between(0.0, 1e8, "kg")
    assert payload("30") == 30.0
    for text in ("nan", "inf", "-inf", "-1", "1e300", "", "abc"):
        assert refusal(payload, text) == f'must be a number from 0 kg to 1e+08 kg, got "{text}"'
    step = number_between(0.0, 0.1, above=True)
    assert refusal(step, "0") == 'must be a number above 0 and at most 0.1, got "0"'
    assert step("0.1") == 0.1


def test_number_list():
    altitudes = number_list(80.0, 1e5, "km")
    assert altitudes("300, 400,500") == [300.0, 400.0, 500.0]
    assert refusal(altitudes, "300,nan") == 'must be a number from 80 km to 100000 km, got "nan"'
    assert refusal(altitudes, ",") == "give at least one number"
    assert refusal(altitudes, ",".join(["300"] * 1001)) == "give at most 1000 numbers, got 1001"


def test_name_list():
    assert name_list("stage 1, stage 2") == ["stage 1", "stage 2"]
    assert refusal(name_list, "stage [1]").startswith('"stage [1]" contains "["; a name has 1 to 64 characters')


@pytest.mark.parametrize("argv, line", [
    (["montecarlo", "m.toml", "--runs", "9" * 5000], "argument --runs: must be an integer from 1 to 1000000, got"),
    (["montecarlo", "m.toml", "--payload-kg", "nan"], "argument --payload-kg: must be a number from 0 kg to 1e+08 kg"),
    (["montecarlo", "m.toml", "--workers", "100000"], "argument --workers: must be an integer from 1 to 1024"),
    (["solve", "m.toml", "--intervals", "100000"], "argument --intervals: must be an integer from 2 to 2000"),
    (["closed-loop", "m.toml", "--turn-time-error", "inf"], "argument --turn-time-error: must be a number from"),
    (["study", "sensitivities", "m.toml", "--out", "o", "--step", "0"], "argument --step: must be a number from 1e-08"),
    (["study", "payload-map", "m.toml", "--out", "o", "--altitudes", "-5", "--inclinations", "30"],
     "argument --altitudes: must be a number from 80 km"),
])
def test_the_cli_refuses_in_one_argparse_line(argv, line):
    err = io.StringIO()
    with contextlib.redirect_stderr(err), pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    last = err.getvalue().strip().splitlines()[-1]
    assert line in last and len(last) < 200, last
