"""The record of a mission run, turned into ``run.json`` by :mod:`hri_formal.mission.report`."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from hri_formal.scenario.model import Scenario

__all__ = ["MissionLog", "RobotLog"]


@dataclass
class RobotLog:
    """What was recorded of one robot.

    Attributes
    ----------
    cells : list of [step, x, y]
        The cell the robot is in at every simulation step.
    trajectory : list of [time, x, y]
        Its position in metres at every simulation step.
    trust : list of [step, trust]
        Trust at every decision step.
    goals_reached : list of goal JSON values
        In the order reached.
    propositions : list of [step, c, o, u]
        :math:`\\pi^c`, :math:`\\pi^o`, :math:`\\pi^u` at every decision step.
    modes : list of [step, mode]
        ``robot``, ``human``, ``returning`` or ``done`` whenever it changes.
    """

    cells: list[list[int]] = field(default_factory=list)
    trajectory: list[list[float]] = field(default_factory=list)
    trust: list[list[float]] = field(default_factory=list)
    goals_reached: list[Any] = field(default_factory=list)
    propositions: list[list[Any]] = field(default_factory=list)
    modes: list[list[Any]] = field(default_factory=list)


@dataclass
class MissionLog:
    """The record of a mission run.

    Attributes
    ----------
    scenario : Scenario
    steps : int
        Simulation steps run.
    decisions : int
        Decision steps run.
    robots : dict of robot id to RobotLog
    events : list of dict
        ``{"step", "decision", "robot", "type", ...}``.
    assignments : list of dict
        ``{"step", "reason", "goals": {robot: [goal, ...]}, "verified", "obligations"}``.
    utilization : list of [step, gamma]
    operator_log : list of dict
        Every exchange with the operator, in the order settled: ``{"request", "answer",
        "step"}`` (:class:`~hri_formal.mission.operator.OperatorRequest` and
        :class:`~hri_formal.mission.operator.OperatorAnswer` as JSON; ``answer`` is None
        for a request that ran past its deadline, ``step`` the simulation step it was
        settled).
    finished : bool
        Whether every goal was reached before ``max_steps``.
    done_reason : str or None
        Why the run ended (:attr:`hri_formal.mission.Mission.done_reason`): ``max_steps``
        marks a truncated run, whose liveness conjuncts the result check leaves unknown.
    seconds : float
        Wall time (not written to ``run.json``, which depends only on the inputs).
    seed : int
        The seed the run used.
    """

    scenario: Scenario
    steps: int = 0
    decisions: int = 0
    robots: dict[str, RobotLog] = field(default_factory=dict)
    events: list[dict[str, Any]] = field(default_factory=list)
    assignments: list[dict[str, Any]] = field(default_factory=list)
    utilization: list[list[float]] = field(default_factory=list)
    operator_log: list[dict[str, Any]] = field(default_factory=list)
    finished: bool = False
    done_reason: str | None = None
    seconds: float = 0.0
    seed: int = 0
