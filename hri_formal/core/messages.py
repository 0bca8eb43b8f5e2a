"""Short, bounded renderings of user values for error messages.

A message never echoes a user value in full: a huge list, a long string or a deep
structure is shown as an excerpt of at most :data:`EXCERPT_CHARS` characters, and a whole
message is capped at :data:`MESSAGE_CHARS` characters (well under 2 kB).
"""

from __future__ import annotations

import reprlib
from typing import Any

__all__ = ["excerpt", "clip", "EXCERPT_CHARS", "MESSAGE_CHARS"]

#: Most characters of a value shown in a message.
EXCERPT_CHARS = 80
#: Most bytes (UTF-8) of a whole message.
MESSAGE_CHARS = 1000

_REPR = reprlib.Repr()
_REPR.maxlevel = 3
_REPR.maxlist = _REPR.maxtuple = _REPR.maxset = _REPR.maxfrozenset = 6
_REPR.maxdict = 4
_REPR.maxstring = EXCERPT_CHARS
_REPR.maxother = EXCERPT_CHARS
_REPR.maxlong = 40


def excerpt(value: Any, limit: int = EXCERPT_CHARS) -> str:
    """Return a ``repr``-like text of ``value`` of at most ``limit`` characters.

    Parameters
    ----------
    value : Any
        Any value read from a user file or flag.
    limit : int
        Most characters returned.

    Returns
    -------
    str
        ``repr(value)`` when short; otherwise a shortened form (``[1, 2, ...]``,
        ``'abc...'``) followed by its full size, e.g. ``(list of 10000 items)``.

    Examples
    --------
    >>> excerpt([1, 2])
    '[1, 2]'
    >>> excerpt("x" * 500, 20)
    "'xxxxxxxx...' (500 characters)"
    """
    text = _REPR.repr(value)
    size = ""
    if isinstance(value, str) and len(value) > _REPR.maxstring:
        size = f" ({len(value)} characters)"
    elif isinstance(value, (list, tuple, dict, set, frozenset)) and len(value) > _REPR.maxlist:
        size = f" ({type(value).__name__} of {len(value)} items)"
    room = max(limit - len(size), 12)
    if len(text) > room:
        text = text[: room - 3] + "..."
    return text + size


def clip(message: str, limit: int = MESSAGE_CHARS) -> str:
    """Return ``message`` cut to at most ``limit`` bytes of UTF-8 (marked where it was cut)."""
    data = message.encode("utf-8", "replace")
    if len(data) <= limit:
        return message
    kept = data[: limit - 40].decode("utf-8", "ignore")
    return f"{kept}... [{len(message) - len(kept)} more characters]"
