"""Reading a mission file's text into a dict, with every failure a one-line :class:`ProblemError`.

Before parsing: the file is read up to :data:`~.limits.MAX_FILE_BYTES` (a larger file, or
``/dev/zero``, is refused without reading it all), decoded as UTF-8 (a byte-order mark is
allowed), and scanned for the nesting depth of its brackets, since ``tomllib`` parses nested arrays
and inline tables recursively (500 levels raise ``RecursionError``). ``tomllib``'s own errors
become messages: a syntax error with its line, an integer of more than 4300 digits (Python's limit
on converting text to ``int``, a ``ValueError``) with its line.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

from ..errors import ProblemError
from .limits import MAX_DEPTH, MAX_FILE_BYTES, excerpt

#: where to look next while scanning: a bracket, a string opening, a comment, a dot, a key's end
_INTERESTING = re.compile(r"""[\[\]{}#"'.=,\n]""")
_BASIC = re.compile(r'(?:[^"\\\n]|\\.)*"')
_LITERAL = re.compile(r"[^'\n]*'")
_ML_BASIC = re.compile(r'(?:[^"\\]|\\.|"(?!""))*"""', re.DOTALL)
_ML_LITERAL = re.compile(r"(?:[^']|'(?!''))*'''", re.DOTALL)
_LONG_INTEGER = re.compile(r"(?:0[xob])?[0-9A-Fa-f][0-9A-Fa-f_]{4300,}")


def _shown(path: Path) -> str:
    text = str(path)
    return text if len(text) <= 200 else excerpt(text, 200)


def read_bytes(path: Path) -> bytes:
    """The file's bytes, at most :data:`MAX_FILE_BYTES`."""
    try:
        with path.open("rb") as handle:
            raw = handle.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise ProblemError("", f"cannot read mission file {_shown(path)}: {exc.strerror or exc}") from None
    except ValueError as exc:    # an embedded NUL in the path
        raise ProblemError("", f"cannot read mission file {_shown(path)}: {exc}") from None
    if len(raw) > MAX_FILE_BYTES:
        raise ProblemError("", f"{_shown(path)}: larger than {MAX_FILE_BYTES} bytes; a mission file "
                               f"is a few kB")
    return raw


def decode(raw: bytes, path: Path) -> str:
    """UTF-8 text (a leading byte-order mark, which some editors write, is dropped)."""
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ProblemError("", f"cannot read mission file {_shown(path)}: not UTF-8 text ({exc.reason} "
                               f"at byte {exc.start})") from None


def nesting_depth(text: str, limit: int = MAX_DEPTH) -> tuple[int, int] | None:
    """(line, depth) where ``text`` first nests deeper than ``limit``, else ``None``: brackets
    (arrays, inline tables, table headers) and dotted keys (``a.b.c = 1`` nests three tables;
    ``tomllib`` takes time quadratic in their number: 50,000 dots took 70 s). Strings and comments
    are skipped; malformed text ends the scan early (``tomllib`` then reports it)."""
    depth = dots = 0
    pos = 0
    while True:
        match = _INTERESTING.search(text, pos)
        if match is None:
            return None
        char, pos = match.group(), match.end()
        if char == ".":           # a key's dot, or a float's or a time's (one per value)
            dots += 1
            if dots > limit:
                return text.count("\n", 0, pos) + 1, dots + 1
            continue
        if char in "[{":
            depth += 1
            if depth > limit:
                return text.count("\n", 0, pos) + 1, depth
        elif char in "]}":
            depth = max(depth - 1, 0)
        elif char == "#":
            end = text.find("\n", pos)
            if end < 0:
                return None
            pos = end + 1
        elif char in "\"'":
            triple = text.startswith(char * 2, pos)
            pattern = (_ML_BASIC if char == '"' else _ML_LITERAL) if triple else \
                (_BASIC if char == '"' else _LITERAL)
            closed = pattern.match(text, pos + 2 if triple else pos)
            if closed is None:
                return None
            pos = closed.end()
            for _ in range(2 if triple else 0):     # """a"""" is 'a"': two more quotes may close it
                if text.startswith(char, pos):
                    pos += 1
            continue                                # a quoted key may go on: "a"."b"
        dots = 0                                    # =, comma, newline, bracket: a key ends


def parse(text: str, path: Path) -> dict:
    """``tomllib.loads(text)``, its failures as :class:`ProblemError`."""
    deep = nesting_depth(text)
    if deep is not None:
        raise ProblemError("", f"{_shown(path)}: line {deep[0]}: arrays, tables or dotted keys nested "
                               f"more than {MAX_DEPTH} deep (the shipped missions need 2)")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ProblemError("", f"{_shown(path)}: not valid TOML ({_short(str(exc))})") from None
    except ValueError as exc:      # int() of more than sys.get_int_max_str_digits() digits
        if "digits" not in str(exc):
            raise ProblemError("", f"{_shown(path)}: not valid TOML ({_short(str(exc))})") from None
        found = _LONG_INTEGER.search(text)
        where = f"line {text.count(chr(10), 0, found.start()) + 1}: " if found else ""
        raise ProblemError("", f"{_shown(path)}: {where}an integer of more than 4300 digits (Python's "
                               f"limit on reading integers); no quantity needs one") from None
    except RecursionError:
        raise ProblemError("", f"{_shown(path)}: nested too deeply to parse") from None


def _short(message: str, limit: int = 160) -> str:
    message = " ".join(message.split())
    return message if len(message) <= limit else message[:limit] + "..."


def read_mission_file(path: Path) -> dict:
    """The parsed mission file at ``path`` (its size, encoding and nesting checked first)."""
    return parse(decode(read_bytes(path), path), path)
