"""What a mission file may hold: the one rule for names, the size bounds, and short excerpts of
bad values for messages.

Names that are used as keys -- stages, booster groups, jettisonables and phases: the Monte Carlo
keys its inputs ``thrust[<element>]``, the optimizer its variables ``sensitivity[<kind>:<element>]``,
the CLI takes lists ``--elements a,b``, the CSV and the plots print them -- follow :data:`NAME_RULE`,
checked by :func:`name_problem` at load time. A message quotes at most :data:`EXCERPT` characters of
a bad value (:func:`excerpt`), so that a 2,000,000-character name gives a one-line error.
"""

from __future__ import annotations

import re
from typing import Any

#: the rule every name follows, as messages state it
NAME_RULE = ("1 to 64 characters: ASCII letters, digits, spaces and - _ . + / ( ), "
             "not starting or ending with a space")
MAX_NAME_LENGTH = 64
_NAME = re.compile(r"[A-Za-z0-9 _.+/()-]+")

#: largest mission file read, bytes (the shipped missions are 3 to 6 kB)
MAX_FILE_BYTES = 1_000_000
#: deepest nesting of tables and arrays (the format needs 4: vehicle.stages[0].engine)
MAX_DEPTH = 10
#: most entries in any array, most keys in any table
MAX_ITEMS = 1000
#: longest key of any table (the format's longest is 29 characters)
MAX_KEY_LENGTH = 64
#: longest plain string value (a kind, a model, a mission name); texts and paths may be longer
MAX_STRING = 256
#: longest text (``description``) or file path (an aerodynamic table)
MAX_TEXT = 4096
#: most stages, booster groups or jettisonables of a vehicle (each is a set of NLP parameters)
MAX_ELEMENTS = 32
#: most phases of a mission (each is a block of the NLP)
MAX_PHASES = 64
#: the most mesh intervals per phase (``[solver] intervals_per_phase``, ``solve --intervals``)
MAX_INTERVALS_PER_PHASE = 2000

#: characters of a bad value a message quotes
EXCERPT = 40


def name_problem(value: str) -> str | None:
    """What is wrong with ``value`` as a name (``None``: it follows :data:`NAME_RULE`)."""
    if not value:
        return "is empty"
    if len(value) > MAX_NAME_LENGTH:
        return f"is {len(value)} characters long"
    bad = next((c for c in value if not _NAME.fullmatch(c)), None)
    if bad is not None:
        return f"contains {_char(bad)}"
    if value != value.strip(" "):
        return "starts or ends with a space"
    return None


def _char(c: str) -> str:
    if c == '"':
        return "a double quote"
    if c.isprintable() and c != " ":
        return f'"{c}"'
    return f"the character U+{ord(c):04X}"


def excerpt(value: Any, limit: int = EXCERPT) -> str:
    """``value`` quoted for a message: at most ``limit`` characters, unprintable ones escaped,
    and the full length when cut (``"xxxx..." (2000000 characters)``)."""
    text = value if isinstance(value, str) else repr(value)
    shown = "".join(c if c.isprintable() and c not in '"\\' else _escape(c) for c in text[:limit])
    if len(text) > limit:
        return f'"{shown}..." ({len(text)} characters)'
    return f'"{shown}"'


def _escape(c: str) -> str:
    if c in '"\\':
        return "\\" + c
    code = ord(c)
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}" if code < 0x10000 else f"\\U{code:08x}"


_BARE_KEY = re.compile(rf"[A-Za-z0-9_-]{{1,{EXCERPT}}}")


def key_text(key: str) -> str:
    """A table key as a key path shows it: bare when TOML would write it bare, else quoted and cut."""
    return key if _BARE_KEY.fullmatch(key) else excerpt(key)


def quoting_short(message: str, value: str | None, limit: int = 80) -> str:
    """``message`` (another module's, which quotes ``value`` in full) with ``value`` cut to its
    first and last characters, ``limit`` in all, when it is longer (a path keeps its file name)."""
    if value is None or len(value) <= limit:
        return message
    head = limit // 2
    return message.replace(value, f"{value[:head]}...{value[-(limit - head - 3):]}")


def show_int(value: int) -> str:
    """An integer for a message: in full up to 20 digits, else its size (``str()`` of an integer of
    more than 4300 digits raises ``ValueError``; TOML hexadecimal integers can be that long)."""
    if abs(value) < 10 ** 20:
        return str(value)
    return f"an integer of about {int(value.bit_length() * 0.30103) + 1} digits"


def size_problem(data: Any) -> tuple[str, str] | None:
    """(key path, rule) of the first part of a parsed mission that exceeds the size bounds:
    nesting deeper than :data:`MAX_DEPTH`, more than :data:`MAX_ITEMS` entries, a key longer than
    :data:`MAX_KEY_LENGTH`, a string longer than :data:`MAX_TEXT`. Iterative, in document order,
    so that a value nested thousands deep (dotted keys nest without brackets) is no recursion."""
    stack: list[tuple[Any, str, int]] = [(data, "", 0)]
    while stack:
        node, path, depth = stack.pop()
        if isinstance(node, (dict, list)):
            if depth >= MAX_DEPTH:
                return path, f"nests tables or arrays deeper than {MAX_DEPTH} levels"
            if len(node) > MAX_ITEMS:
                what = "keys" if isinstance(node, dict) else "entries"
                return path, f"has {len(node)} {what}, more than {MAX_ITEMS}"
            children: list[tuple[Any, str, int]] = []
            if isinstance(node, dict):
                for key, value in node.items():
                    child = f"{path}.{key_text(key)}" if path else key_text(key)
                    if len(key) > MAX_KEY_LENGTH:
                        return child, (f"is a key of {len(key)} characters; keys have at most "
                                       f"{MAX_KEY_LENGTH}")
                    children.append((value, child, depth + 1))
            else:
                children = [(value, f"{path}[{i}]", depth + 1) for i, value in enumerate(node)]
            stack.extend(reversed(children))
        elif isinstance(node, str) and len(node) > MAX_TEXT:
            return path, f"{excerpt(node)} is longer than {MAX_TEXT} characters"
    return None
