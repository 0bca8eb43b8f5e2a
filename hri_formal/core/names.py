"""The one rule for the names users give: robot ids and region names.

A name is used as a file name (``<robot>.smv``), as a NuSMV identifier (a region becomes a
``DEFINE``; a robot's variables are ``<robot>#x``), as an LTL proposition, and inside the
team propositions ``<robot>_<label>`` of the contract checks. One rule makes it valid in
all of these places:

- ASCII letters, digits and ``_``, starting with a letter; at most :data:`MAX_NAME_LENGTH`
  characters (so no control character, no line break, no path separator);
- not a NuSMV reserved word (``next``, ``init``, ``case``, ``MODULE``, ``X``, ``A``, ...) nor
  an LTL keyword (``X``, ``F``, ``G``, ``U``, ``true``, ``false``);
- not a name the model generator uses itself: ``x``, ``y``, ``t``, ``state``, the built-in
  labels ``obstacle`` and ``risky``, the cell labels ``x<col>y<row>``, the state values
  ``c<col>_<row>``, ``s<n>``, ``s_...``, and every name starting with ``hri_`` or
  ``visited_``.

:func:`name_problem` says what is wrong with a name (or returns None); the scenario loader
calls it on every robot id and region name.
"""

from __future__ import annotations

import re

__all__ = [
    "MAX_NAME_LENGTH",
    "NUSMV_RESERVED",
    "GENERATOR_NAMES",
    "NAME_RULE",
    "name_problem",
    "is_valid_name",
    "key_path",
]

#: Longest robot id or region name.
MAX_NAME_LENGTH = 40

#: Reserved words of NuSMV 2.5.4 (user manual, section 2.3.1), with a few of later versions.
NUSMV_RESERVED = frozenset(
    """
    MODULE DEFINE MDEFINE CONSTANTS VAR IVAR FROZENVAR INIT TRANS INVAR SPEC CTLSPEC LTLSPEC
    PSLSPEC COMPUTE NAME INVARSPEC FAIRNESS JUSTICE COMPASSION ISA ASSIGN CONSTRAINT SIMPWFF
    CTLWFF LTLWFF PSLWFF COMPWFF IN MIN MAX MIRROR PRED PREDICATES process array of boolean
    integer real word word1 bool signed unsigned extend resize sizeof uwconst swconst EX AX EF
    AF EG AG E F O G H X Y Z A U S V T BU EBF ABF EBG ABG case esac mod next init union in
    xor xnor self TRUE FALSE count abs max min toint floor typeof FUN ITYPE frozen
    """.split()
)

_LTL_KEYWORDS = frozenset({"X", "F", "G", "U", "true", "false", "TRUE", "FALSE"})

#: Names the model generator declares itself (exact names).
GENERATOR_NAMES = frozenset({"x", "y", "t", "state"})
_BUILTIN_LABELS = frozenset({"obstacle", "risky"})
_GENERATOR_PATTERNS = (
    (re.compile(r"hri_.*"), "names starting with 'hri_' are the model generator's"),
    (re.compile(r"visited_.*"), "names starting with 'visited_' are the model generator's"),
    (re.compile(r"x[0-9]+y[0-9]+"), "it clashes with a built-in label (x<column>y<row>)"),
    (re.compile(r"c[0-9]+_[0-9]+"), "it is the form of a state value (c<column>_<row>)"),
    (re.compile(r"s[0-9]+|s_.*"), "it is the form of a state value (s<n>, s_<name>)"),
)
_PATTERN = re.compile(r"[A-Za-z][A-Za-z0-9_]*")

#: The rule in words, for messages and documentation.
NAME_RULE = (
    f"ASCII letters, digits and '_', starting with a letter, at most {MAX_NAME_LENGTH} "
    "characters, not a NuSMV or LTL keyword nor a name of the model generator"
)


def name_problem(name: object) -> str | None:
    """Return what is wrong with a robot id or region name, or None when it is valid.

    Parameters
    ----------
    name : object
        The name as read (anything: a non-string is reported too).

    Returns
    -------
    str or None

    Examples
    --------
    >>> name_problem("dock") is None
    True
    >>> name_problem("next")
    "'next' is a NuSMV reserved word"
    """
    if not isinstance(name, str):
        return f"a name is a string, got {type(name).__name__}"
    if not name:
        return "the name is empty"
    if len(name) > MAX_NAME_LENGTH:
        return f"the name has {len(name)} characters, at most {MAX_NAME_LENGTH} are allowed"
    if not _PATTERN.fullmatch(name):
        bad = next((ch for ch in name if not (ch.isascii() and (ch.isalnum() or ch == "_"))), None)
        if bad is not None:
            return (
                f"{name!r} has the character {bad!r}: only ASCII letters, digits and '_' "
                "are allowed"
            )
        return f"{name!r} must start with a letter"
    if name in _LTL_KEYWORDS:
        return f"{name!r} is an LTL keyword"
    if name in NUSMV_RESERVED:
        return f"{name!r} is a NuSMV reserved word"
    if name in _BUILTIN_LABELS:
        return f"{name!r} clashes with a built-in label"
    if name in GENERATOR_NAMES:
        return f"{name!r} is a name the model generator uses (x, y, t, state)"
    for pattern, why in _GENERATOR_PATTERNS:
        if pattern.fullmatch(name):
            return f"{name!r} is not allowed: {why}"
    return None


def is_valid_name(name: object) -> bool:
    """Return True when :func:`name_problem` finds nothing wrong with ``name``."""
    return name_problem(name) is None


def key_path(prefix: str, key: object) -> str:
    """Return the key path ``prefix.key`` for messages, ``prefix[...]`` for an odd key.

    A key that is long, not printable or not a plain word is shown as a short excerpt in
    brackets, so a message never carries a huge or multi-line key.
    """
    text = str(key)
    if len(text) <= MAX_NAME_LENGTH and re.fullmatch(r"[A-Za-z0-9_]+", text):
        return f"{prefix}.{text}" if prefix else text
    shown = repr(text) if len(text) <= MAX_NAME_LENGTH else repr(text[:MAX_NAME_LENGTH]) + "..."
    return f"{prefix}[{shown}]"
