"""The mission's side of the operator channel: asking, collecting answers, deadlines.

A request gets the next id, the current simulation step and a deadline
``step + operator.response_budget``; the operator is asked with a read-only
:class:`~hri_formal.mission.operator.OperatorContext`. :func:`collect` applies the
answers the operator has ready (each through the handler of its request's kind) and
then declines the requests past their deadline, so the mission never waits for a person.
Every settled request is written to the log's ``operator_log``. An answer to a request
that is not in flight (already answered or expired) is ignored.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from hri_formal.mission.knowledge import team_known
from hri_formal.mission.messages import OperatorRequest, RequestKind
from hri_formal.mission.operator import OperatorContext
from hri_formal.mission.state import MissionState, Pending

__all__ = ["context", "ask", "collect", "busy", "waiting_robots"]


def context(m: MissionState) -> OperatorContext:
    """Return what the operator may see now: the workspace and the reported obstacles."""
    reported = tuple(m.truth[i].geometry for i in sorted(team_known(m)))
    return OperatorContext(m.ws, reported, m.step)


def ask(
    m: MissionState,
    kind: RequestKind,
    robots: tuple[str, ...],
    details: Mapping[str, Any],
    note: dict[str, Any] | None = None,
) -> Pending:
    """Pose a request to the operator; return it as it is kept until settled."""
    request = OperatorRequest(
        id=m.next_request,
        kind=kind,
        robot=robots[0],
        step=m.step,
        deadline=m.step + m.scenario.operator.response_budget,
        details=details,
        robots=robots,
    )
    m.next_request += 1
    pending = Pending(request, dict(note or {}))
    m.pending[request.id] = pending
    m.operator.ask(request, context(m))
    return pending


def collect(m: MissionState) -> dict[int, bool]:
    """Apply the answers ready now, then decline the requests past their deadline.

    Returns
    -------
    dict of int to bool
        Per request settled now, whether its answer was put to use.
    """
    settled: dict[int, bool] = {}
    for answer in m.operator.poll(m.step):
        pending = m.pending.pop(answer.request, None)
        if pending is None:
            continue
        m.log.operator_log.append(
            {"request": pending.request.to_json(), "answer": answer.to_json(), "step": m.step}
        )
        settled[answer.request] = m.handlers[pending.request.kind](m, pending, answer)
    for rid in sorted(m.pending):
        pending = m.pending[rid]
        if m.step > pending.request.deadline:
            del m.pending[rid]
            m.log.operator_log.append(
                {"request": pending.request.to_json(), "answer": None, "step": m.step}
            )
            settled[rid] = m.handlers[pending.request.kind](m, pending, None)
    return settled


def busy(m: MissionState) -> bool:
    """Return True when the operator works with a robot or has a request in flight."""
    return m.operator_with is not None or bool(m.pending)


def waiting_robots(m: MissionState) -> set[str]:
    """Return the robots that hold still for an operator's answer (path or arbitrate)."""
    out: set[str] = set()
    for p in m.pending.values():
        if p.request.kind in ("path", "arbitrate"):
            out.update(p.request.robots)
    return out
