"""Goal bookkeeping: what each robot has left to do, what has been reached, when to stop.

A robot's goals are its own (from the scenario) and its share of the team goals
(:mod:`.assignment`); a goal counts once, for the robot it is assigned to (a visit by
another robot is a ``goal_visited`` event). A robot
drops a goal it cannot reach on its map (``goal_unreachable``): its map holds only
obstacles that are really there, so it cannot reach that goal at all. The mission is done
when every team goal is reached or given up and every robot is *settled* (no goal left to
reach, in its final goals).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from hri_formal.core.workspace import Cell
from hri_formal.mission.knowledge import known_of
from hri_formal.mission.state import MissionState, RobotState
from hri_formal.mission.tasks import task_done, task_target
from hri_formal.scenario.model import Goal

__all__ = [
    "remaining",
    "reach_goals",
    "final_goals",
    "give_up_unreachable",
    "settled",
    "all_done",
    "all_reached",
    "check_goals",
    "planning_cell",
    "next_goal_cell",
    "anticipated_goal",
]


def remaining(m: MissionState, goals: Sequence[Goal]) -> list[Goal]:
    """Return the goals not reached yet."""
    return [g for g in goals if g.prop not in m.reached]


def reach_goals(m: MissionState, rb: RobotState) -> list[Goal]:
    """Return the goals ``rb`` still has to reach (own, then team), minus those given up."""
    goals = remaining(m, list(rb.spec.goals) + rb.goals.team_goals)
    return [g for g in goals if g.prop not in rb.goals.given_up]


def final_goals(m: MissionState, rb: RobotState) -> list[Goal]:
    """Return the final goals ``rb`` must end in, minus those given up."""
    goals = list(rb.spec.final_goals) + rb.goals.team_finals
    return [g for g in goals if g.prop not in rb.goals.given_up]


def give_up_unreachable(m: MissionState, rb: RobotState) -> bool:
    """Drop the goals ``rb`` cannot reach on its map; return True if it dropped any."""
    known = known_of(m, rb)
    dropped = False
    for g in reach_goals(m, rb) + final_goals(m, rb):
        if m.maps.distance(known, rb.motion.cell, g) == math.inf:
            rb.goals.given_up.add(g.prop)
            dropped = True
            m.event(
                rb.id,
                "goal_unreachable",
                goal=g.to_json(),
                reason=f"no path from {list(rb.motion.cell)} on the obstacles it knows",
            )
    return dropped


def settled(m: MissionState, rb: RobotState) -> bool:
    """Return True when ``rb`` has nothing left to do.

    That is: no goal left to reach, in all its final goals, and its own task done
    (:func:`~hri_formal.mission.tasks.task_done`).
    """
    if reach_goals(m, rb) or not task_done(m, rb):
        return False
    return all(rb.motion.cell in g.cells for g in final_goals(m, rb))


def all_done(m: MissionState) -> bool:
    """Return True when nothing is left to do.

    That is: every team goal reached or given up by the robot that has it, and every
    robot settled.
    """
    given_up = {
        g.prop
        for rb in m.robots.values()
        for g in rb.goals.team_goals
        if g.prop in rb.goals.given_up
    }
    assigned = {g.prop for rb in m.robots.values() for g in rb.goals.team_goals}
    given_up |= {g.prop for g in m.scenario.goals if g.prop not in assigned}  # no verified one
    team = [g.prop for g in m.scenario.goals]
    return all(p in m.reached or p in given_up for p in team) and all(
        settled(m, rb) for rb in m.robots.values()
    )


def all_reached(m: MissionState) -> bool:
    """Return True when every goal has been reached and every final goal is held."""
    assigned = {g.prop for rb in m.robots.values() for g in rb.goals.team_goals}
    unassigned = any(g.prop not in assigned and g.prop not in m.reached for g in m.scenario.goals)
    return all_done(m) and not unassigned and not any(rb.goals.given_up for rb in m.robots.values())


def check_goals(m: MissionState, rb: RobotState) -> None:
    """Record the goals ``rb``'s cell reaches now.

    A goal counts for the robot it belongs to (its own goals and the team goals assigned to
    it): ``goal_reached``. A robot passing over a team goal assigned to another robot, or
    to none, only records ``goal_visited``; the assignment changes only by a re-assignment.
    """
    mine = {g.prop for g in list(rb.spec.goals) + rb.goals.team_goals}
    for g in list(rb.spec.goals) + rb.goals.team_goals:
        if g.prop in m.reached or rb.motion.cell not in g.cells:
            continue
        m.reached[g.prop] = rb.id
        rb.counters.goals_reached += 1
        m.log.robots[rb.id].goals_reached.append(g.to_json())
        m.event(rb.id, "goal_reached", goal=g.to_json(), cell=list(rb.motion.cell))
    cells = m.log.robots[rb.id].cells
    per = m.scenario.protocol.steps_per_move
    before = tuple(cells[-per - 1][1:]) if len(cells) > per else None
    for g in m.scenario.goals:
        if g.prop in mine or g.prop in m.reached or rb.motion.cell not in g.cells:
            continue
        if before not in g.cells:  # entered it in this move
            owner = [o.id for o in m.robots.values() if g in o.goals.team_goals]
            m.event(
                rb.id, "goal_visited", goal=g.to_json(), assigned_to=owner[0] if owner else None
            )


def planning_cell(rb: RobotState) -> Cell:
    """Where ``rb`` will next plan from: its cell, or the end of its return or human path."""
    mo = rb.motion
    if mo.mode == "returning" and mo.return_cell is not None:
        return mo.return_cell
    if mo.mode == "human" and mo.human is not None:
        return mo.human.cells[-1]
    return mo.cell


def next_goal_cell(m: MissionState, rb: RobotState) -> tuple[Goal, Cell, int] | None:
    """Return the next goal on ``rb``'s plan, the cell where it reaches it, and the moves.

    A robot with no goal on its plan heads for the next cell where its own task
    advances (:func:`~hri_formal.mission.tasks.task_target`).
    """
    goals = reach_goals(m, rb)
    for i, c in enumerate(rb.plan.cells):
        for g in goals:
            if c in g.cells:
                return g, c, i + 1
    return task_target(m, rb)


def anticipated_goal(m: MissionState, rb: RobotState) -> tuple[Cell, int] | None:
    """Return where and from when a robot about to plan will stay for good, if known.

    That is, for a robot whose only goal left is one final cell: the cell and the
    earliest step it can be there (its distance on its map); else None.
    """
    finals = final_goals(m, rb)
    if reach_goals(m, rb) or len(finals) != 1 or len(finals[0].cells) != 1:
        return None
    (cell,) = finals[0].cells
    eta = m.maps.distance(known_of(m, rb), rb.motion.cell, finals[0])
    return (cell, int(eta)) if 0 < eta < math.inf else None
