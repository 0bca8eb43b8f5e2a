"""The session log: what happened in a mission run with an operator, as JSON Lines.

A session log (``session.jsonl``) is written by the operator console (``hri console``) and
by :func:`hri_formal.mission.simulated_session.simulate_session`; ``hri run --replay`` and
``hri fit-trust`` read it. Every line is one JSON object with a ``type`` and four time
stamps: ``wall`` (UTC wall-clock, ISO 8601), ``elapsed`` (seconds since the session began,
monotonic clock), ``step`` (the mission's simulation step) and ``time`` (mission time,
``step * dt`` seconds). Each line is flushed as it is written, so a crash loses nothing
that had happened.

Record types (fields besides the four time stamps):

``session`` (first line)
    ``version`` (1), ``source`` (``"console"`` or ``"simulated"``), ``scenario`` (name),
    ``scenario_file``, ``scenario_sha256`` (of the file's bytes), ``seed``, ``dt``,
    ``robots`` (ids in order), ``initial_trust`` (robot -> trust), ``trust`` (the
    scenario's coefficients A .. C_H), ``operator`` (the scenario's operator block).
``request``
    ``request``: an operator request as JSON (``id``, ``kind``, ``robot``, ``step``,
    ``deadline``, ``details``, ...).
``answer``
    ``answer``: an operator answer as JSON (``request``, ``accept``, ``path``, ``paths``,
    ``step``: the simulation step at which the mission applies it); ``by``: ``"person"``,
    or ``"simulated"``; ``submitted``: ``{"wall", "step"}`` when the person sent it.
``refused``
    A drawn path the console refused: ``request``, ``path``, ``reason``.
``expired``
    ``request``, ``deadline``: a request left unanswered past its deadline (declined).
``trust_report``
    ``robot``, ``trust`` (0..1): the person's own report of their trust in a robot.
``control``
    ``action`` (``pause``, ``resume``, ``step``, ``speed``), ``speed`` for speed changes.
``event``
    ``event``: a mission event as in ``run.json`` (detections, releases, faults, ...).
``decision``
    The trust model's inputs and state after a decision step: ``gamma`` (eq. 4.5),
    ``robots``: robot -> ``{"obstacles": N_O, "goals": N_G, "faults": N_H,
    "p_human": P_H, "trust": T}`` (eqs. 4.3-4.7). This is what ``hri fit-trust`` fits to.
``end``
    ``done_reason``, ``steps``.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import math
import threading
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from hri_formal.core.files import read_text
from hri_formal.errors import SessionLogError

__all__ = [
    "SESSION_VERSION",
    "RECORD_TYPES",
    "SessionWriter",
    "Session",
    "read_session",
    "is_session_log",
    "file_sha256",
]

SESSION_VERSION = 1

#: Required fields of each record type and their JSON types (besides the time stamps).
RECORD_TYPES: dict[str, dict[str, tuple[type, ...]]] = {
    "session": {
        "version": (int,),
        "source": (str,),
        "scenario": (str,),
        "seed": (int,),
        "dt": (int, float),
        "robots": (list,),
        "initial_trust": (dict,),
        "trust": (dict,),
    },
    "request": {"request": (dict,)},
    "answer": {"answer": (dict,), "by": (str,)},
    "refused": {"request": (int,), "reason": (str,)},
    "expired": {"request": (int,), "deadline": (int,)},
    "trust_report": {"robot": (str,), "trust": (int, float)},
    "control": {"action": (str,)},
    "event": {"event": (dict,)},
    "decision": {"robots": (dict,), "gamma": (int, float)},
    "end": {"done_reason": (str,), "steps": (int,)},
}
_STAMPS: dict[str, tuple[type, ...]] = {
    "wall": (str,),
    "elapsed": (int, float),
    "step": (int,),
    "time": (int, float),
}
_DECISION_ROBOT = ("obstacles", "goals", "faults", "p_human", "trust")


def file_sha256(path: str | Path) -> str:
    """Return the SHA-256 of a file's bytes, in hexadecimal."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


class SessionWriter:
    """Write a session log line by line, flushed per line; safe to use from several threads.

    Parameters
    ----------
    path : str or Path
        The log file, created.
    header : mapping
        The ``session`` record's fields (see the module docstring), written first.
    dt : float
        Seconds of mission time per simulation step.

    Raises
    ------
    FileExistsError
        When ``path`` exists: a session log is never overwritten.
    """

    def __init__(self, path: str | Path, header: Mapping[str, Any], dt: float):
        self.path = Path(path)
        self.dt = float(dt)
        self._lock = threading.Lock()
        self._t0 = time.monotonic()
        self._fh: IO[str] | None = self.path.open("x", encoding="utf-8")
        self.write("session", 0, version=SESSION_VERSION, **dict(header))

    def write(self, kind: str, step: int, **data: Any) -> dict[str, Any]:
        """Append one record of type ``kind`` at simulation step ``step`` and return it."""
        if kind not in RECORD_TYPES:
            raise ValueError(f"unknown session record type {kind!r}")
        now = _dt.datetime.now(_dt.timezone.utc)
        record: dict[str, Any] = {
            "type": kind,
            "wall": now.isoformat(timespec="milliseconds").replace("+00:00", "Z"),
            "elapsed": round(time.monotonic() - self._t0, 4),
            "step": int(step),
            "time": round(int(step) * self.dt, 6),
        }
        record.update(data)
        line = json.dumps(record, separators=(",", ":"), allow_nan=False)
        with self._lock:
            if self._fh is None:
                raise ValueError(f"{self.path}: the session log is closed")
            self._fh.write(line + "\n")
            self._fh.flush()
        return record

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` was called."""
        return self._fh is None

    def close(self) -> None:
        """Close the file (further writes raise)."""
        with self._lock:
            if self._fh is not None:
                self._fh.close()
                self._fh = None


@dataclass(frozen=True)
class Session:
    """A session log read back.

    Attributes
    ----------
    path : Path
    header : dict
        The ``session`` record.
    records : tuple of dict
        Every record after the header, in file order.
    lines : tuple of int
        The line number of each record (from 1).
    """

    path: Path
    header: dict[str, Any]
    records: tuple[dict[str, Any], ...]
    lines: tuple[int, ...] = ()

    def of_type(self, kind: str) -> list[dict[str, Any]]:
        """Return the records of one type, in order."""
        return [r for r in self.records if r["type"] == kind]

    @property
    def robots(self) -> list[str]:
        """Robot ids, in the scenario's order."""
        return [str(r) for r in self.header["robots"]]


def _check_fields(
    record: Mapping[str, Any],
    fields: Mapping[str, tuple[type, ...]],
    where: tuple[Path, int],
    prefix: str = "",
) -> None:
    for key, types in fields.items():
        if key not in record:
            raise SessionLogError(f"missing '{prefix}{key}'", *where, key=prefix + key)
        value = record[key]
        ok = isinstance(value, types) and not (isinstance(value, bool) and bool not in types)
        if not ok:
            names = " or ".join(t.__name__ for t in types)
            raise SessionLogError(
                f"{prefix}{key} must be {names}, got {value!r}", *where, key=prefix + key
            )
        if isinstance(value, float) and not math.isfinite(value):
            raise SessionLogError(f"{prefix}{key} is not finite", *where, key=prefix + key)


def _check_record(record: dict[str, Any], where: tuple[Path, int], robots: list[str]) -> None:
    _check_fields(record, _STAMPS, where)
    kind = record["type"]
    _check_fields(record, RECORD_TYPES[kind], where)
    if kind == "trust_report":
        if record["robot"] not in robots:
            raise SessionLogError(f"unknown robot {record['robot']!r}", *where, key="robot")
        if not 0.0 <= float(record["trust"]) <= 1.0:
            raise SessionLogError(
                f"trust must lie in [0, 1], got {record['trust']}", *where, key="trust"
            )
    elif kind == "decision":
        for rid, values in record["robots"].items():
            if rid not in robots:
                raise SessionLogError(f"unknown robot {rid!r}", *where, key=f"robots.{rid}")
            if not isinstance(values, dict):
                raise SessionLogError("must be an object", *where, key=f"robots.{rid}")
            fields = {k: (int, float) for k in _DECISION_ROBOT}
            _check_fields(values, fields, where, prefix=f"robots.{rid}.")


def is_session_log(text: str) -> bool:
    """Return True when ``text`` starts with a session log's ``session`` header line."""
    first = text.lstrip().split("\n", 1)[0]
    try:
        record = json.loads(first)
    except json.JSONDecodeError:
        return False
    return isinstance(record, dict) and record.get("type") == "session"


def read_session(path: str | Path) -> Session:
    """Read and check a session log.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    Session

    Raises
    ------
    ScenarioError
        When the file cannot be read (missing, too large, not UTF-8 text).
    SessionLogError
        When a line is not a JSON object, the first record is not a
        ``session`` header of a known version, or a record lacks a field or has one of the
        wrong type; the message names the file, the line and the field.
    """
    p = Path(path)
    text = read_text(p, "session log")  # bounded, strict UTF-8, byte offsets in errors
    header: dict[str, Any] | None = None
    records: list[dict[str, Any]] = []
    lines: list[int] = []
    robots: list[str] = []
    for number, line in enumerate(text.splitlines(), start=1):
        where = (p, number)
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except json.JSONDecodeError as exc:
            raise SessionLogError(f"not JSON: {exc.msg}", *where) from None
        if not isinstance(record, dict):
            raise SessionLogError("a record must be a JSON object", *where)
        kind = record.get("type")
        if kind not in RECORD_TYPES:
            raise SessionLogError(f"unknown record type {kind!r}", *where, key="type")
        if header is None:
            if kind != "session":
                raise SessionLogError("the first record must be the 'session' header", *where)
            _check_record(record, where, robots)
            if record["version"] != SESSION_VERSION:
                raise SessionLogError(
                    f"unsupported version {record['version']} (this is {SESSION_VERSION})",
                    *where,
                    key="version",
                )
            robots = [str(r) for r in record["robots"]]
            header = record
            continue
        if kind == "session":
            raise SessionLogError("a second 'session' header", *where, key="type")
        _check_record(record, where, robots)
        records.append(record)
        lines.append(number)
    if header is None:
        raise SessionLogError("empty session log (no 'session' header)", p, None)
    return Session(p, header, tuple(records), tuple(lines))
