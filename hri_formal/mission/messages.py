"""The plain-data messages between the mission and its operator (JSON round trip).

:class:`OperatorRequest` is what the mission asks, :class:`OperatorAnswer` what the
operator answers; both carry the simulation step they belong to, so they can be logged
(``run.json``'s ``operator_log``) and replayed. The kinds of request and their ``details``
are described in :mod:`hri_formal.mission.operator`.
"""

from __future__ import annotations

import contextlib
import json
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Literal

__all__ = ["REQUEST_KINDS", "RequestKind", "Point", "OperatorRequest", "OperatorAnswer"]

RequestKind = Literal["consent", "path", "arbitrate"]
REQUEST_KINDS: tuple[str, ...] = ("consent", "path", "arbitrate")

Point = tuple[float, float]
"""A point in metres."""


def _plain(value: Any) -> Any:
    """Return ``value`` as plain JSON data (tuples become lists), checked serialisable."""
    return json.loads(json.dumps(value))


def _frozen(value: Any) -> Any:
    if isinstance(value, Mapping):
        return MappingProxyType({k: _frozen(v) for k, v in value.items()})
    if isinstance(value, list | tuple):
        return tuple(_frozen(v) for v in value)
    return value


def _thawed(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {k: _thawed(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_thawed(v) for v in value]
    return value


def _points(value: Any, what: str) -> tuple[Point, ...]:
    try:
        if any(len(p) != 2 for p in value):
            raise ValueError
        return tuple((float(p[0]), float(p[1])) for p in value)
    except (TypeError, ValueError, KeyError):
        raise ValueError(f"{what} must be a list of [x, y] points, got {value!r}") from None


@contextlib.contextmanager
def _malformed(what: str) -> Iterator[None]:
    """Turn a missing key or a wrong type into a ValueError naming it."""
    try:
        yield
    except KeyError as exc:
        raise ValueError(f"an {what} needs the key {exc.args[0]!r}") from None
    except (TypeError, AttributeError) as exc:
        raise ValueError(f"malformed {what}: {exc}") from None


@dataclass(frozen=True)
class OperatorRequest:
    """What the mission asks of the operator.

    Attributes
    ----------
    id : int
        Increasing within a mission (0, 1, ...).
    kind : {"consent", "path", "arbitrate"}
    robot : str
        The robot concerned (for ``arbitrate``, the first of ``robots``).
    step : int
        The simulation step at which it was asked.
    deadline : int
        The simulation step after which an unanswered request counts as declined.
    details : mapping
        Plain JSON data; its keys depend on ``kind`` (see the module documentation).
    robots : tuple of str
        Every robot concerned (one for ``consent`` and ``path``).
    """

    id: int
    kind: RequestKind
    robot: str
    step: int
    deadline: int
    details: Mapping[str, Any] = field(default_factory=dict)
    robots: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.kind not in REQUEST_KINDS:
            raise ValueError(f"request kind must be one of {REQUEST_KINDS}, got {self.kind!r}")
        if self.deadline < self.step:
            raise ValueError(f"deadline {self.deadline} is before the step {self.step} asked")
        object.__setattr__(self, "details", _frozen(_plain(_thawed(self.details))))
        object.__setattr__(self, "robots", tuple(self.robots) or (self.robot,))

    def to_json(self) -> dict[str, Any]:
        """Return the request as plain JSON data."""
        return {
            "id": self.id,
            "kind": self.kind,
            "robot": self.robot,
            "robots": list(self.robots),
            "step": self.step,
            "deadline": self.deadline,
            "details": _thawed(self.details),
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> OperatorRequest:
        """Return the request of :meth:`to_json`'s data.

        Raises
        ------
        ValueError
            When a key is missing or a value has the wrong type.
        """
        with _malformed("operator request"):
            return cls(
                id=int(data["id"]),
                kind=data["kind"],
                robot=str(data["robot"]),
                step=int(data["step"]),
                deadline=int(data["deadline"]),
                details=dict(data.get("details") or {}),
                robots=tuple(str(r) for r in data.get("robots") or ()),
            )


@dataclass(frozen=True)
class OperatorAnswer:
    """The operator's answer to one request.

    Attributes
    ----------
    request : int
        The :attr:`OperatorRequest.id` answered.
    accept : bool
        Consent given, a path drawn, or the supervisor's joint plan accepted (or ``paths``
        given instead). False declines.
    path : tuple of (float, float)
        For ``path`` requests: waypoints in metres, from the robot's position to the goal.
    paths : mapping of robot id to tuple of (float, float)
        For ``arbitrate``: drawn paths that replace the supervisor's joint plan.
    step : int
        The simulation step at which the answer is applied.
    """

    request: int
    accept: bool
    step: int
    path: tuple[Point, ...] = ()
    paths: Mapping[str, tuple[Point, ...]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "path", _points(self.path, "path"))
        paths = {str(r): _points(p, f"paths[{r}]") for r, p in dict(self.paths).items()}
        object.__setattr__(self, "paths", MappingProxyType(paths))

    def to_json(self) -> dict[str, Any]:
        """Return the answer as plain JSON data."""
        return {
            "request": self.request,
            "accept": self.accept,
            "step": self.step,
            "path": [list(p) for p in self.path],
            "paths": {r: [list(p) for p in pts] for r, pts in self.paths.items()},
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> OperatorAnswer:
        """Return the answer of :meth:`to_json`'s data.

        Raises
        ------
        ValueError
            When a key is missing or a value has the wrong type.
        """
        with _malformed("operator answer"):
            if not isinstance(data["accept"], bool):
                raise ValueError(f"'accept' must be true or false, got {data['accept']!r}")
            return cls(
                request=int(data["request"]),
                accept=data["accept"],
                step=int(data["step"]),
                path=tuple(data.get("path") or ()),
                paths=dict(data.get("paths") or {}),
            )
