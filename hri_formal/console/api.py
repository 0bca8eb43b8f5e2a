"""The bodies the console's HTTP API accepts, validated on the server.

Every POST body is JSON of at most :data:`MAX_BODY` bytes, parsed into one of the models
below (pydantic, strict types, no unknown keys). A body that does not fit raises
:class:`BadRequest`, whose message names the field at fault; the server answers it with a
4xx status and ``{"error": message, "field": name}``.
"""

from __future__ import annotations

import json
import re
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    StrictBool,
    StrictFloat,
    StrictInt,
    StrictStr,
    ValidationError,
    model_validator,
)

__all__ = [
    "MAX_BODY",
    "MAX_POINTS",
    "MAX_SPEED",
    "BadRequest",
    "AnswerBody",
    "TrustBody",
    "ControlBody",
    "parse_body",
]

#: Largest accepted request body, bytes.
MAX_BODY = 64 * 1024
#: Most points in a drawn path.
MAX_POINTS = 200
#: Fastest mission speed (mission seconds per wall-clock second).
MAX_SPEED = 100.0

Number = StrictFloat | StrictInt
Coordinate = Annotated[Number, Field(allow_inf_nan=False)]
Point = Annotated[list[Coordinate], Field(min_length=2, max_length=2)]
Path = Annotated[list[Point], Field(min_length=2, max_length=MAX_POINTS)]
Paths = Annotated[dict[Annotated[str, Field(max_length=64)], Path], Field(max_length=16)]


class BadRequest(ValueError):
    """A request the API refuses.

    Parameters
    ----------
    message : str
    field : str or None
        The field at fault (dotted path, e.g. ``path.3.0``).
    status : int
        HTTP status (400 by default).
    """

    def __init__(self, message: str, field: str | None = None, status: int = 400):
        self.message = message
        self.field = field
        self.status = status
        super().__init__(message)

    def to_json(self) -> dict[str, Any]:
        """Return the JSON body of the error response."""
        return {"error": self.message, "field": self.field}


class _Body(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class AnswerBody(_Body):
    """``POST /api/answer``: ``{"request", "accept"}``, ``{"request", "path"}`` or ``paths``."""

    request: Annotated[StrictInt, Field(ge=0)]
    accept: StrictBool | None = None
    path: Path | None = None
    paths: Paths | None = None

    @model_validator(mode="after")
    def _one_answer(self) -> AnswerBody:
        if self.accept is None and self.path is None and self.paths is None:
            raise ValueError("give 'accept' (true or false), a 'path' or 'paths'")
        if self.accept is False and (self.path is not None or self.paths is not None):
            raise ValueError("a declined answer ('accept': false) carries no path")
        return self

    @property
    def accepted(self) -> bool:
        """Whether the answer accepts (a path or paths imply it)."""
        return self.accept is not False


class TrustBody(_Body):
    """``POST /api/trust``: the person's trust in one robot, in [0, 1]."""

    robot: Annotated[StrictStr, Field(min_length=1, max_length=64)]
    trust: Annotated[Number, Field(ge=0.0, le=1.0, allow_inf_nan=False)]


class ControlBody(_Body):
    """``POST /api/control``: pause, resume, one step, or a new speed."""

    action: Literal["pause", "resume", "step", "speed"]
    speed: Annotated[Number, Field(gt=0.0, le=MAX_SPEED, allow_inf_nan=False)] | None = None

    @model_validator(mode="after")
    def _speed_given(self) -> ControlBody:
        if self.action == "speed" and self.speed is None:
            raise ValueError("the 'speed' action needs a 'speed' (mission seconds per second)")
        if self.action != "speed" and self.speed is not None:
            raise ValueError(f"the {self.action!r} action takes no 'speed'")
        return self


_TAG = re.compile(r"(float|int|bool|str|list|dict|tuple|function-.*|constrained-.*)")


def _field(loc: tuple[Any, ...]) -> str | None:
    """Return the dotted field path of a pydantic error (without union member tags)."""
    parts = [str(p) for p in loc if not (isinstance(p, str) and _TAG.fullmatch(p))]
    return ".".join(parts) or None


def parse_body(raw: bytes, model: type[_Body]) -> Any:
    """Parse and validate a JSON request body.

    Parameters
    ----------
    raw : bytes
        The body, at most :data:`MAX_BODY` bytes (the server enforces it while reading).
    model : type
        One of the body models of this module.

    Returns
    -------
    An instance of ``model``.

    Raises
    ------
    BadRequest
        When the body is too large, not JSON, not an object, or does not fit the model;
        the message names the field.
    """
    if len(raw) > MAX_BODY:
        raise BadRequest(f"the body is larger than {MAX_BODY} bytes", None, 413)
    try:
        data = json.loads(raw.decode("utf-8"), parse_constant=_no_constant)
    except (UnicodeDecodeError, json.JSONDecodeError, ValueError) as exc:
        raise BadRequest(f"the body is not JSON: {exc}") from None
    if not isinstance(data, dict):
        raise BadRequest("the body must be a JSON object")
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        field = _field(tuple(err.get("loc", ())))
        msg = str(err.get("msg", "invalid"))
        msg = msg.removeprefix("Value error, ")
        where = f"{field}: " if field else ""
        raise BadRequest(f"{where}{msg}", field) from None


def _no_constant(name: str) -> float:
    raise ValueError(f"{name} is not a number JSON allows")
