"""From a scenario to one specification and one plan per robot.

The team specification (eq. 4.2) asks every team goal to be reached by some robot. Here
each team goal is given to one robot (the scenario's ``assignment`` or
:func:`default_assignment`), and each robot then plans alone, all obstacles known, for

.. math::

    \\varphi_i = \\bigwedge_{g \\in Goals_i} \\Diamond g
        \\wedge \\bigwedge_{f \\in Final_i} \\Diamond\\Box f
        \\wedge \\Box \\neg obstacle \\wedge \\psi

where :math:`\\psi` is the scenario's extra ``spec``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import cast

from hri_formal.checker import nusmv
from hri_formal.checker.smv import SmvModel
from hri_formal.core.transition import TransitionSystem, distances, grid_transition_system
from hri_formal.core.workspace import OBSTACLE, Cell
from hri_formal.errors import CheckTimeout, ModelCheckerError, NoPlanError
from hri_formal.ltl.ast import Formula, conj
from hri_formal.ltl.patterns import mission_spec
from hri_formal.planning.single import Plan, build_model, plan
from hri_formal.scenario.model import Goal, Robot, Scenario

__all__ = [
    "default_assignment",
    "assignment_of",
    "robot_goals",
    "robot_spec",
    "robot_system",
    "robot_model",
    "RobotOutcome",
    "TeamPlan",
    "plan_scenario",
]


def _free_distances(scenario: Scenario, start: Cell) -> dict[Cell, int]:
    ws = scenario.workspace
    ts = grid_transition_system(ws, start, scenario.connectivity)
    return cast("dict[Cell, int]", distances(ts, [start], ws.free_cells))


def default_assignment(scenario: Scenario) -> dict[str, tuple[Goal, ...]]:
    """Give each team goal to one robot, balancing the load, nearest first.

    Final goals are placed first, each on the robot with the fewest final goals so far
    (a robot can hold only final goals that overlap), then reach goals, each on the robot
    with the fewest goals so far; ties go to the robot with the shortest obstacle-free
    distance to the goal, then to the robot listed first. Equal loads give equal shares.

    Parameters
    ----------
    scenario : Scenario

    Returns
    -------
    dict of robot id to tuple of Goal
        Team goals only (each robot's own fixed goals are not included).
    """
    dist = {r.id: _free_distances(scenario, r.start) for r in scenario.robots}

    def distance(robot: Robot, g: Goal) -> float:
        return min((dist[robot.id].get(c, math.inf) for c in g.cells), default=math.inf)

    out: dict[str, list[Goal]] = {r.id: [] for r in scenario.robots}
    finals = {r.id: len(r.final_goals) for r in scenario.robots}
    loads = {r.id: len(r.goals) for r in scenario.robots}
    order = {r.id: i for i, r in enumerate(scenario.robots)}
    for g in scenario.final_goals:
        best = min(scenario.robots, key=lambda r: (finals[r.id], distance(r, g), order[r.id]))
        out[best.id].append(g)
        finals[best.id] += 1
    for g in scenario.goals:
        best = min(scenario.robots, key=lambda r: (loads[r.id], distance(r, g), order[r.id]))
        out[best.id].append(g)
        loads[best.id] += 1
    return {k: tuple(v) for k, v in out.items()}


def assignment_of(scenario: Scenario) -> dict[str, tuple[Goal, ...]]:
    """Return the scenario's assignment, or the default one when it gives none."""
    if scenario.assignment is not None:
        return {r.id: tuple(scenario.assignment.get(r.id, ())) for r in scenario.robots}
    return default_assignment(scenario)


def robot_goals(
    scenario: Scenario, robot_id: str, assignment: Mapping[str, tuple[Goal, ...]]
) -> tuple[tuple[Goal, ...], tuple[Goal, ...]]:
    """Return a robot's (reach goals, final goals): its own and the team goals it was given."""
    robot = scenario.robot(robot_id)
    final_props = {g.prop for g in scenario.final_goals}
    given = assignment.get(robot_id, ())
    reach = robot.goals + tuple(g for g in given if g.prop not in final_props)
    final = robot.final_goals + tuple(g for g in given if g.prop in final_props)
    return reach, final


def robot_spec(
    scenario: Scenario, robot_id: str, assignment: Mapping[str, tuple[Goal, ...]]
) -> Formula:
    """Return robot ``robot_id``'s specification :math:`\\varphi_i` (see the module doc)."""
    reach, final = robot_goals(scenario, robot_id, assignment)
    return conj(
        [
            mission_spec(
                goals=[g.prop for g in reach],
                final_goals=[g.prop for g in final],
                obstacles=[OBSTACLE],
            ),
            scenario.robot(robot_id).spec,
            scenario.spec,
        ]
    )


def robot_system(scenario: Scenario, robot_id: str) -> TransitionSystem:
    """Return the grid transition system of a robot (starting in its start cell)."""
    robot = scenario.robot(robot_id)
    return grid_transition_system(scenario.workspace, robot.start, scenario.connectivity)


def robot_model(
    scenario: Scenario, robot_id: str, engine: str = "auto", weight: float = 1.0
) -> SmvModel:
    """Return the NuSMV model a robot's plan comes from."""
    spec = robot_spec(scenario, robot_id, assignment_of(scenario))
    title = f"scenario {scenario.name}, robot {robot_id}"
    return build_model(robot_system(scenario, robot_id), spec, engine, title, weight=weight)


@dataclass(frozen=True)
class RobotOutcome:
    """What planning gave for one robot: a plan, or the reason there is none.

    Attributes
    ----------
    robot : str
    spec : Formula
    plan : Plan or None
    error : str or None
        Why there is no plan.
    status : str
        ``"planned"``, ``"no_plan"``, ``"timeout"`` or ``"error"``.
    model : SmvModel or None
        The model checked (also when no plan was found).
    """

    robot: str
    spec: Formula
    plan: Plan | None
    error: str | None
    status: str
    model: SmvModel | None


@dataclass(frozen=True)
class TeamPlan:
    """Plans of every robot of a scenario.

    Attributes
    ----------
    scenario : Scenario
    assignment : dict of robot id to tuple of Goal
    outcomes : dict of robot id to RobotOutcome
    """

    scenario: Scenario
    assignment: Mapping[str, tuple[Goal, ...]]
    outcomes: Mapping[str, RobotOutcome]

    @property
    def status(self) -> str:
        """``"planned"`` when every robot has a plan, else the first robot's failure status."""
        for o in self.outcomes.values():
            if o.status != "planned":
                return o.status
        return "planned"


def plan_scenario(
    scenario: Scenario,
    engine: str = "auto",
    timeout: float | None = nusmv.DEFAULT_TIMEOUT,
    progress: Callable[[str], None] | None = None,
    weight: float = 1.0,
) -> TeamPlan:
    """Plan for every robot of a scenario independently, all obstacles known.

    Parameters
    ----------
    scenario : Scenario
    engine : {"auto", "ltl", "shortest", "optimal"}
    timeout : float or None
        Time limit of each robot's check, in seconds.
    progress : callable, optional
        Called with a short message before each robot is planned.
    weight : float
        Weight of a loop move in a plan's cost (see :func:`hri_formal.planning.plan`).

    Returns
    -------
    TeamPlan
        Robots without a plan carry the reason; nothing is raised for them.
    """
    assignment = assignment_of(scenario)
    outcomes: dict[str, RobotOutcome] = {}
    for robot in scenario.robots:
        spec = robot_spec(scenario, robot.id, assignment)
        ts = robot_system(scenario, robot.id)
        title = f"scenario {scenario.name}, robot {robot.id}"
        if progress is not None:
            progress(f"planning {robot.id}: {spec}")
        model = None
        try:
            model = build_model(ts, spec, engine, title, weight=weight)
            p = plan(ts, spec, engine, timeout, title, model=model, weight=weight)
            outcomes[robot.id] = RobotOutcome(robot.id, spec, p, None, "planned", model)
        except NoPlanError as exc:
            outcomes[robot.id] = RobotOutcome(robot.id, spec, None, exc.reason, "no_plan", model)
        except CheckTimeout as exc:
            outcomes[robot.id] = RobotOutcome(robot.id, spec, None, str(exc), "timeout", model)
        except ModelCheckerError as exc:
            outcomes[robot.id] = RobotOutcome(robot.id, spec, None, str(exc), "error", model)
    return TeamPlan(scenario, assignment, outcomes)
