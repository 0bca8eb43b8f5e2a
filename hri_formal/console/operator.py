"""The operator whose answers come from a person at the console (over the HTTP API).

:class:`ConsoleOperator` implements :class:`hri_formal.mission.operator.Operator`. The
mission asks (:meth:`ask`); the request is open until the person answers through
``POST /api/answer`` (:meth:`submit`, which checks the answer and refuses it with a reason)
or until its deadline passes, after which it counts as declined (the mission's rule;
:meth:`expire` takes it off the open list and logs it).

Answers do not reach the mission the moment they arrive: the runner calls
:meth:`release` between two mission steps, and the answers released then are what
:meth:`poll` returns during the next step, stamped with the step at which the mission
takes them. So the step an answer applies at is decided by the mission thread alone, and a
replay that delivers each recorded answer at its recorded step reproduces the run.
"""

from __future__ import annotations

import datetime as _dt
import threading
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from hri_formal.console.api import AnswerBody, BadRequest
from hri_formal.console.paths import check_drawn_path
from hri_formal.mission.operator import (
    Operator,
    OperatorAnswer,
    OperatorContext,
    OperatorRequest,
)
from hri_formal.mission.session import SessionWriter
from hri_formal.mission.supervisor import joint_plan_of_paths

__all__ = ["ConsoleOperator"]


def _now() -> str:
    return (
        _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="milliseconds").replace("+00:00", "Z")
    )


@dataclass(frozen=True)
class _Submitted:
    request: int
    accept: bool
    path: tuple[tuple[float, float], ...]
    paths: Mapping[str, tuple[tuple[float, float], ...]]
    step: int
    wall: str
    deadline: int


class ConsoleOperator(Operator):
    """An operator answered by a person through the console.

    Parameters
    ----------
    session : SessionWriter or None
        Where requests, answers, refusals and expiries are logged as they happen.
    """

    def __init__(self, session: SessionWriter | None = None):
        self.session = session
        self._lock = threading.Lock()
        self._open: dict[int, tuple[OperatorRequest, OperatorContext]] = {}
        self._closed: dict[int, str] = {}  # request id -> why it is no longer open
        self._queued: list[_Submitted] = []
        self._released: list[_Submitted] = []
        self.notifications: list[tuple[str, int, dict[str, Any]]] = []

    # -- the mission's side -----------------------------------------------------------------
    def ask(self, request: OperatorRequest, context: OperatorContext) -> None:
        """Open a request for the person (logged as a ``request`` record)."""
        with self._lock:
            self._open[request.id] = (request, context)
        if self.session is not None:
            self.session.write("request", request.step, request=request.to_json())

    def poll(self, step: int) -> list[OperatorAnswer]:
        """Return the released answers, stamped with ``step`` (each logged as an ``answer``)."""
        with self._lock:
            ready, self._released = self._released, []
        out: list[OperatorAnswer] = []
        for s in ready:
            if step > s.deadline:  # sent in time but reached the mission too late: declined
                if self.session is not None:
                    self.session.write("expired", step, request=s.request, deadline=s.deadline)
                continue
            answer = OperatorAnswer(s.request, s.accept, step, s.path, dict(s.paths))
            out.append(answer)
            if self.session is not None:
                self.session.write(
                    "answer",
                    step,
                    answer=answer.to_json(),
                    by="person",
                    submitted={"wall": s.wall, "step": s.step},
                )
        return out

    def notify(self, kind: str, step: int, data: Mapping[str, Any]) -> None:
        """Keep the notification (the view shows events from the mission's log)."""
        with self._lock:
            self.notifications.append((kind, step, dict(data)))

    # -- the runner's side ------------------------------------------------------------------
    def release(self) -> None:
        """Make the answers submitted so far visible to the mission's next polls."""
        with self._lock:
            self._released.extend(self._queued)
            self._queued = []

    def expire(self, step: int) -> list[int]:
        """Close the open requests whose deadline is before ``step``; return their ids."""
        with self._lock:
            gone = {
                rid: req.deadline for rid, (req, _) in self._open.items() if step > req.deadline
            }
            for rid in gone:
                del self._open[rid]
                self._closed[rid] = "expired"
        if self.session is not None:
            for rid, deadline in gone.items():
                self.session.write("expired", step, request=rid, deadline=deadline)
        return list(gone)

    def open_requests(self) -> list[OperatorRequest]:
        """Return the open requests, oldest first."""
        with self._lock:
            return [req for _, (req, _) in sorted(self._open.items())]

    # -- the person's side ------------------------------------------------------------------
    def submit(self, body: AnswerBody, step: int) -> OperatorRequest:
        """Check an answer from the API and queue it for the mission.

        Parameters
        ----------
        body : AnswerBody
        step : int
            The mission's simulation step now.

        Returns
        -------
        OperatorRequest
            The request answered.

        Raises
        ------
        BadRequest
            404 for an unknown request, 409 for one no longer open (answered, or past its
            deadline), 400 for an answer that does not fit the request's kind, 422 for a
            drawn path the server refuses (the message says why; logged as ``refused``).
        """
        with self._lock:
            entry = self._open.get(body.request)
            closed = self._closed.get(body.request)
        if entry is None:
            if closed is not None:
                raise BadRequest(f"request {body.request} is {closed}", "request", 409)
            raise BadRequest(f"no request {body.request}", "request", 404)
        request, context = entry
        if step > request.deadline:
            raise BadRequest(
                f"request {body.request} expired at step {request.deadline} (now {step}); "
                "it counts as declined",
                "request",
                409,
            )
        path: tuple[tuple[float, float], ...] = ()
        paths: dict[str, tuple[tuple[float, float], ...]] = {}
        if request.kind == "consent":
            if body.path is not None or body.paths is not None:
                raise BadRequest("a consent request takes only 'accept'", "path")
            if body.accept is None:
                raise BadRequest("a consent request needs 'accept' (true or false)", "accept")
        elif request.kind == "path":
            if body.paths is not None:
                raise BadRequest("a path request takes a 'path', not 'paths'", "paths")
            if body.accepted:
                if body.path is None:
                    raise BadRequest("accepting a path request needs the 'path'", "path")
                path = tuple((float(x), float(y)) for x, y in body.path)
                reason = check_drawn_path(
                    context.workspace, context.reported, request.details, path
                )
                if reason is not None:
                    if self.session is not None:
                        self.session.write(
                            "refused",
                            step,
                            request=request.id,
                            path=[list(p) for p in path],
                            reason=reason,
                        )
                    raise BadRequest(reason, "path", 422)
        else:  # arbitrate
            if body.path is not None:
                raise BadRequest("an arbitration takes 'paths' (robot -> path)", "path")
            if body.paths is not None:
                paths = self._check_paths(request, context, body.paths, step)
        with self._lock:
            if body.request not in self._open:  # answered meanwhile by another request
                raise BadRequest(f"request {body.request} is answered", "request", 409)
            del self._open[body.request]
            self._closed[body.request] = "answered"
            self._queued.append(
                _Submitted(request.id, body.accepted, path, paths, step, _now(), request.deadline)
            )
        return request

    def _check_paths(
        self,
        request: OperatorRequest,
        context: OperatorContext,
        drawn: Mapping[str, Any],
        step: int,
    ) -> dict[str, tuple[tuple[float, float], ...]]:
        """Check paths drawn for an arbitration as the mission will (a joint plan)."""
        for rid in drawn:
            if rid not in request.robots:
                raise BadRequest(
                    f"robot {rid!r} is not in this conflict ({', '.join(request.robots)})",
                    f"paths.{rid}",
                )
        paths = {rid: tuple((float(x), float(y)) for x, y in pts) for rid, pts in drawn.items()}
        cells = request.details.get("cells") or {}
        starts = {r: (int(cells[r][0]), int(cells[r][1])) for r in request.robots if r in cells}
        if len(starts) != len(request.robots):
            raise BadRequest("this request does not say where its robots are", "paths", 409)
        ws = context.workspace
        blocked = ws.with_obstacles(cells=[], polygons=list(context.reported)).obstacles
        plans, why = joint_plan_of_paths(ws, blocked, starts, request.robots, paths)
        if plans is None:
            if self.session is not None:
                self.session.write(
                    "refused",
                    step,
                    request=request.id,
                    reason=why,
                    paths={r: [list(p) for p in pts] for r, pts in paths.items()},
                )
            raise BadRequest(why, "paths", 422)
        return paths
