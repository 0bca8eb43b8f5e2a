"""What a viewer sees of a mission after a decision step: an immutable :class:`Snapshot`."""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

from hri_formal.core.workspace import Cell
from hri_formal.mission.messages import OperatorRequest
from hri_formal.mission.state import MissionState

__all__ = ["RobotView", "OperatorView", "Snapshot", "snapshot_of"]


@dataclass(frozen=True)
class RobotView:
    """One robot as a viewer sees it.

    Attributes
    ----------
    id : str
    cell : Cell
    position : (float, float)
        Metres.
    mode : str
        ``robot``, ``human`` or ``returning``.
    plan : tuple of Cell
        The cells of its plan still to go (in robot mode).
    human_path : tuple of (float, float)
        The human path it follows or returns along (empty when none).
    known : tuple of int
        Indices of the true obstacles it knows (see ``hri_formal.mission.sensing``).
    trust : float
    goals_reached : int
    """

    id: str
    cell: Cell
    position: tuple[float, float]
    mode: str
    plan: tuple[Cell, ...]
    human_path: tuple[tuple[float, float], ...]
    known: tuple[int, ...]
    trust: float
    goals_reached: int


@dataclass(frozen=True)
class OperatorView:
    """The operator as a viewer sees it.

    Attributes
    ----------
    workload : float
        The utilization :math:`\\gamma` (eq. 4.5).
    paired : str or None
        The robot it works with.
    pending : tuple of OperatorRequest
        Requests waiting for its answer.
    """

    workload: float
    paired: str | None
    pending: tuple[OperatorRequest, ...]


@dataclass(frozen=True)
class Snapshot:
    """The mission after a decision step.

    Attributes
    ----------
    step, decision : int
        Simulation step and decision step.
    done : bool
    done_reason : str or None
    robots : mapping of robot id to RobotView
    operator : OperatorView
    events : tuple of mapping
        The events of this decision step (read-only copies).
    team_goals, team_goals_reached : int
    """

    step: int
    decision: int
    done: bool
    done_reason: str | None
    robots: Mapping[str, RobotView]
    operator: OperatorView
    events: tuple[Mapping[str, Any], ...]
    team_goals: int
    team_goals_reached: int

    def to_json(self) -> dict[str, Any]:
        """Return the snapshot as plain JSON data."""
        return {
            "step": self.step,
            "decision": self.decision,
            "done": self.done,
            "done_reason": self.done_reason,
            "robots": {
                rid: {
                    "cell": list(r.cell),
                    "position": list(r.position),
                    "mode": r.mode,
                    "plan": [list(c) for c in r.plan],
                    "human_path": [list(p) for p in r.human_path],
                    "known": list(r.known),
                    "trust": r.trust,
                    "goals_reached": r.goals_reached,
                }
                for rid, r in self.robots.items()
            },
            "operator": {
                "workload": self.operator.workload,
                "paired": self.operator.paired,
                "pending": [q.to_json() for q in self.operator.pending],
            },
            "events": [json.loads(json.dumps(dict(e))) for e in self.events],
            "team_goals": self.team_goals,
            "team_goals_reached": self.team_goals_reached,
        }


def snapshot_of(
    m: MissionState, events: list[dict[str, Any]], done: bool, done_reason: str | None
) -> Snapshot:
    """Return the :class:`Snapshot` of a mission state, with the events given."""
    robots = {}
    for rid in m.order:
        rb = m.robots[rid]
        mo = rb.motion
        robots[rid] = RobotView(
            id=rid,
            cell=mo.cell,
            position=(float(mo.pos[0]), float(mo.pos[1])),
            mode=mo.mode,
            plan=tuple(rb.plan.cells),
            human_path=mo.human.points if mo.human is not None else (),
            known=tuple(sorted(rb.knowledge.known)),
            trust=m.trust.trust(rid),
            goals_reached=rb.counters.goals_reached,
        )
    pending = tuple(m.pending[i].request for i in sorted(m.pending))
    return Snapshot(
        step=m.step,
        decision=m.k,
        done=done,
        done_reason=done_reason,
        robots=MappingProxyType(robots),
        operator=OperatorView(m.gamma, m.operator_with, pending),
        events=tuple(MappingProxyType(json.loads(json.dumps(e))) for e in events),
        team_goals=len(m.scenario.goals),
        team_goals_reached=sum(1 for g in m.scenario.goals if g.prop in m.reached),
    )
