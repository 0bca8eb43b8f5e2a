"""The state of a mission, in small typed records split by concern.

One :class:`RobotState` per robot gathers its records: :class:`Motion` (pose, mode and
the human path it follows), :class:`PlanState` (its plan and why it has one),
:class:`GoalState` (the team goals assigned to it and those it gave up),
:class:`Knowledge` (the obstacles it knows), :class:`HumanChannel` (what it has asked the
operator), :class:`Counters` (the totals trust and the protocol count) and, for a robot
with its own LTL task, :class:`TaskState` (how far the task has got).
:class:`MissionState` holds the robots and the mission-wide state (time, trust, the
operator's pairing, requests in flight, the log), and the values derived from the
scenario that never change (the true obstacles, the LQR law, the cached maps).

The mission's behaviour lives in the modules named by what they do (``knowledge``,
``goals``, ``assignment``, ``replanning``, ``human_planning``, ``supervisor``,
``conflicts``, ``motion``); they take a :class:`MissionState`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hri_formal.core.workspace import Cell, Workspace
from hri_formal.ltl.ast import Formula
from hri_formal.mission.human import HumanPath
from hri_formal.mission.kinematics import LqrLaw
from hri_formal.mission.log import MissionLog
from hri_formal.mission.maps import KnownMaps
from hri_formal.mission.messages import OperatorAnswer, OperatorRequest
from hri_formal.mission.operator import Operator
from hri_formal.mission.sensing import Obstacle, ObstacleIndex
from hri_formal.mission.trust import TrustModel
from hri_formal.scenario.model import Goal, Robot, Scenario

__all__ = [
    "Motion",
    "PlanState",
    "GoalState",
    "Knowledge",
    "HumanChannel",
    "Counters",
    "TaskState",
    "RobotState",
    "Pending",
    "MissionState",
    "NOTIFIED",
]

NOTIFIED = frozenset(
    {
        "human_plan_start",
        "human_plan_end",
        "human_plan_release",
        "fault",
        "reassignment",
        "supervisor",
    }
)
"""Event types the operator is told of (:meth:`Operator.notify`)."""


@dataclass
class Motion:
    """Where a robot is and how it moves.

    Attributes
    ----------
    pos : ndarray, shape (2,)
        Position in metres.
    cell : Cell
        Its cell in the abstraction (on a human path: the last cell it was in).
    mode : str
        ``robot`` (its own plan), ``human`` (a human path) or ``returning`` (back along a
        released human path to ``return_cell``).
    human : HumanPath or None
        The human path it follows or returns along.
    human_s : float
        Arc length reached along ``human``, metres.
    return_cell : Cell or None
        Where it goes back to after a release (the cell it started the path from, or the
        last free one behind it).
    return_s : float
        Arc length of ``return_cell`` along ``human``.
    """

    pos: np.ndarray
    cell: Cell
    mode: str = "robot"
    human: HumanPath | None = None
    human_s: float = 0.0
    return_cell: Cell | None = None
    return_s: float = 0.0


@dataclass
class PlanState:
    """A robot's plan in the grid and why it has it.

    Attributes
    ----------
    cells : list of Cell
        The cells still to go, one per decision step (a repeated cell is a wait).
    needs_plan : bool
        Whether it must plan again (new goals, end of a human path, a dissolved group).
    no_plan_reason : str or None
        Why its last planning failed (reported once).
    around_others : bool
        Whether its plan was made around the other robots' plans.
    retry_at : int
        The decision step from which a robot without a plan tries again.
    group : frozenset of str
        The robots of the supervisor's joint plan it follows (empty when none).
    loop : list of Cell
        For a robot with an LTL task: one repetition of its plan's loop (the cells from
        the loop's first cell on), appended to ``cells`` each time it comes round; empty
        when the plan ends staying in its last cell.
    loop_left : int or None
        Cells of ``cells`` to go until the robot next arrives at the loop's first cell
        (None: no loop is being followed).
    loop_since : int or None
        The decision step at which the repetition under way began (None before the loop).
    parked : bool
        Whether its task plan ends staying in its last cell for ever.
    """

    cells: list[Cell] = field(default_factory=list)
    needs_plan: bool = True
    no_plan_reason: str | None = None
    around_others: bool = True
    retry_at: int = 0
    group: frozenset[str] = frozenset()
    loop: list[Cell] = field(default_factory=list)
    loop_left: int | None = None
    loop_since: int | None = None
    parked: bool = False


@dataclass
class GoalState:
    """The team goals a robot has been assigned, and the goals it gave up.

    Attributes
    ----------
    team_goals, team_finals : list of Goal
        Its share of the team goals and final goals (its own goals are in its spec).
    given_up : set of str
        Propositions of goals it found it cannot reach on its map.
    """

    team_goals: list[Goal] = field(default_factory=list)
    team_finals: list[Goal] = field(default_factory=list)
    given_up: set[str] = field(default_factory=set)


@dataclass
class Knowledge:
    """What a robot knows of the map.

    Attributes
    ----------
    known : set of int
        Indices of the true obstacles it has sensed or heard of.
    """

    known: set[int] = field(default_factory=set)
    _key: tuple[int, int, frozenset[int]] | None = field(
        default=None, init=False, repr=False, compare=False
    )

    @property
    def key(self) -> frozenset[int]:
        """The known obstacles as a value (the key of its map in :class:`KnownMaps`).

        Kept while ``known`` is the same set object of the same size (what a robot knows
        only grows: sensing adds to the set, sharing replaces it by a union).
        """
        cached = self._key
        if cached is None or cached[0] != id(self.known) or cached[1] != len(self.known):
            cached = (id(self.known), len(self.known), frozenset(self.known))
            self._key = cached
        return cached[2]


@dataclass
class HumanChannel:
    """What a robot has asked of the operator.

    Attributes
    ----------
    tried : set of tuple
        ``(goal, cell, team's known obstacles, clearance)`` for which it has already
        considered a human path (it asks again only when one of them changes).
    """

    tried: set[tuple[Any, ...]] = field(default_factory=set)


@dataclass
class Counters:
    """Totals trust and the protocol count.

    Attributes
    ----------
    obstacles_detected, goals_reached, faults : int
        :math:`N_O`, :math:`N_G`, :math:`N_H` of eqs. 4.4 and 4.7.
    waits : int
        Consecutive decision steps it has waited.
    replans_on_conflict : int
        Replans made to get out of conflicts since the supervisor last planned for it.
    """

    obstacles_detected: int = 0
    goals_reached: int = 0
    faults: int = 0
    waits: int = 0
    replans_on_conflict: int = 0


@dataclass
class TaskState:
    """A robot's own LTL task and how far it has got (:mod:`.tasks`).

    Attributes
    ----------
    formula : Formula
        The task tracked along the run (the robot's ``spec`` and the scenario's, less the
        invariants ``G p``, which every plan keeps afresh).
    states : frozenset of str
        The states of its automaton (:func:`~hri_formal.planning.single.task_automaton`)
        that may read the robot's current decision cell: the progress so far.
    read : int
        Decision cells read so far (the current cell is decision cell ``read``).
    loops : int
        Repetitions of a plan's loop completed (``loop_completed`` events).
    """

    formula: Formula
    states: frozenset[str]
    read: int = 0
    loops: int = 0


@dataclass
class RobotState:
    """Every record of one robot."""

    spec: Robot
    motion: Motion
    plan: PlanState = field(default_factory=PlanState)
    goals: GoalState = field(default_factory=GoalState)
    knowledge: Knowledge = field(default_factory=Knowledge)
    human: HumanChannel = field(default_factory=HumanChannel)
    counters: Counters = field(default_factory=Counters)
    task: TaskState | None = None

    @property
    def id(self) -> str:
        """The robot's id."""
        return self.spec.id


@dataclass
class Pending:
    """A request to the operator in flight, with what the mission needs to apply its answer.

    Attributes
    ----------
    request : OperatorRequest
    note : dict
        Plain data of the mission's own (e.g. the goal's proposition), not shown to the
        operator.
    """

    request: OperatorRequest
    note: dict[str, Any] = field(default_factory=dict)


Handler = Callable[["MissionState", Pending, "OperatorAnswer | None"], bool]


@dataclass
class MissionState:
    """The whole state of a mission.

    Attributes
    ----------
    scenario : Scenario
    seed : int
    timeout : float or None
        Time limit of each model-checker call, seconds.
    operator : Operator
    robots : dict of robot id to RobotState
    order : list of str
        Robot ids in the scenario's order.
    by_priority : list of str
        Robot ids, highest priority first (ties: id).
    trust : TrustModel
    gamma : float
        The operator's utilization :math:`\\gamma` (eq. 4.5).
    operator_with : str or None
        The robot the operator works with (on a human path).
    reached : dict of str to str
        Goal proposition -> the robot that reached it.
    step, k : int
        Simulation step and decision step.
    faulted : list of str
        Robots released in this step (their goals are re-assigned after the trust update).
    pending : dict of int to Pending
        Requests to the operator in flight, by id.
    next_request : int
        The id of the next request.
    log : MissionLog
    truth : tuple of Obstacle
        The true obstacles (:func:`~hri_formal.mission.sensing.obstacles_of`).
    law : LqrLaw
        The robots' control law.
    handlers : dict of str to callable
        How to apply an answer, per request kind (set by the mission loop).
    fast : bool
        Whether the motion is simulated only as far as the discrete record needs
        (:func:`hri_formal.mission.motion.move`).
    ranges : dict
        Who can communicate with whom at the current simulation step (a cache of
        :func:`hri_formal.mission.knowledge.in_range`).
    index : ObstacleIndex
        Range queries over ``truth`` (derived).
    maps : KnownMaps
        The maps of known obstacles, cached by value (derived).
    """

    scenario: Scenario
    seed: int
    timeout: float | None
    operator: Operator
    robots: dict[str, RobotState]
    trust: TrustModel
    log: MissionLog
    truth: tuple[Obstacle, ...]
    law: LqrLaw
    gamma: float = 0.0
    operator_with: str | None = None
    reached: dict[str, str] = field(default_factory=dict)
    step: int = 0
    k: int = 0
    faulted: list[str] = field(default_factory=list)
    pending: dict[int, Pending] = field(default_factory=dict)
    next_request: int = 0
    handlers: dict[str, Handler] = field(default_factory=dict)
    fast: bool = False
    ranges: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)
    order: list[str] = field(init=False)
    by_priority: list[str] = field(init=False)
    index: ObstacleIndex = field(init=False)
    maps: KnownMaps = field(init=False)

    def __post_init__(self) -> None:
        self.order = list(self.robots)
        self.by_priority = sorted(self.order, key=lambda r: (-self.robots[r].spec.priority, r))
        self.index = ObstacleIndex(self.truth)
        self.maps = KnownMaps(self.scenario.workspace, self.truth)

    @property
    def ws(self) -> Workspace:
        """The true workspace."""
        return self.scenario.workspace

    def event(self, robot: str | None, kind: str, **data: Any) -> None:
        """Record an event of this step (and tell the operator of those in :data:`NOTIFIED`)."""
        entry: dict[str, Any] = {"step": self.step, "decision": self.k, "robot": robot}
        entry["type"] = kind
        entry.update(data)
        self.log.events.append(entry)
        if kind in NOTIFIED:
            self.operator.notify(kind, self.step, dict(entry))

    def set_mode(self, rb: RobotState, mode: str) -> None:
        """Set a robot's mode, logging it when it changes (and the first time)."""
        if rb.motion.mode != mode or not self.log.robots[rb.id].modes:
            rb.motion.mode = mode
            self.log.robots[rb.id].modes.append([self.step, mode])
