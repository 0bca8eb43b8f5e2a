"""The human planning switch (thesis section 4.4): asking the operator for a path.

When the operator is free, a robot trusted at least ``operator.consent_threshold`` whose
next goal the operator could reach in ``operator.min_gain`` fewer moves through a gap
between obstacles asks for a human plan. The robot estimates such a path itself, with the
operator's planner (:func:`~hri_formal.mission.human.plan_human_path`, clearance
``operator.clearance * P_H`` from the obstacles the team has reported); it counts only if it
crosses a ``risky`` cell of the robot's map. Of the robots that ask, the most trusted
(then the higher priority, then the first listed) gets a ``consent`` request; once the
operator consents, a ``path`` request; the robot holds still until the path comes
(:mod:`.exchange`) and then follows it (``human_plan_start``). A robot considers the same
goal from the same cell with the same reported obstacles and clearance only once.

The operator plans once per request: obstacles sensed later do not change the path, which
is what makes it risky. A robot that comes within ``operator.release_distance`` of a true
obstacle drops the path (:func:`release`): a fault (eq. 4.7).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from shapely.geometry import Point

from hri_formal.core.workspace import Cell
from hri_formal.mission.exchange import ask, busy, collect
from hri_formal.mission.goals import next_goal_cell
from hri_formal.mission.human import human_path, plan_human_path
from hri_formal.mission.knowledge import known_map, sense, team_known
from hri_formal.mission.messages import OperatorAnswer
from hri_formal.mission.state import MissionState, Pending, RobotState
from hri_formal.mission.trust import human_performance

__all__ = [
    "p_human",
    "consider_human",
    "answer_consent",
    "answer_path",
    "end_human",
    "release",
]


def p_human(m: MissionState, rid: str) -> float:
    """Return the operator's performance :math:`P_H` for robot ``rid`` now (eq. 4.6)."""
    cache = m.ranges.setdefault("sensed", {})
    if cache.get("step") != m.step:  # every robot's count at once, once per step
        robots = [m.robots[r] for r in m.order]
        points = np.array([r.motion.pos for r in robots], dtype=float).reshape(-1, 2)
        reach = np.array([r.spec.sensor_range for r in robots], dtype=float)
        counts = m.index.counts_within(points, reach)
        cache.clear()
        cache.update(step=m.step, counts=dict(zip(m.order, counts.tolist(), strict=True)))
    return human_performance(m.gamma, m.operator_with == rid, int(cache["counts"][rid]))


def consider_human(m: MissionState) -> None:
    """Find the robot that asks for a human plan now, if any, and ask for consent."""
    if busy(m):
        return
    op = m.scenario.operator
    candidates = []
    reported = team_known(m)
    for rid in m.order:
        rb = m.robots[rid]
        trust = m.trust.trust(rid)
        if rb.motion.mode != "robot" or trust < op.consent_threshold or not rb.plan.cells:
            continue
        target = next_goal_cell(m, rb)
        if target is None:
            continue
        goal, cell, robot_moves = target
        clearance = op.clearance * p_human(m, rid)
        key = (goal.prop, rb.motion.cell, reported, round(clearance, 3))
        if key in rb.human.tried:
            continue
        rb.human.tried.add(key)
        known = [m.truth[i].geometry for i in sorted(reported)]
        start = (float(rb.motion.pos[0]), float(rb.motion.pos[1]))
        path = plan_human_path(m.ws, known, start, m.ws.center(cell), clearance)
        if path is None:
            continue
        risky = [c for c in path.cells if c in known_map(m, rb).risky]
        if not risky:
            continue  # only paths through gaps between obstacles (section 4.4)
        human_moves = math.ceil(path.length / m.ws.cell_size - 1e-9)
        if robot_moves - human_moves >= op.min_gain:
            candidates.append(
                (trust, rb.spec.priority, rid, goal, cell, robot_moves)
                + (clearance, human_moves, risky)
            )
    if not candidates:
        return
    candidates.sort(key=lambda c: (-c[0], -c[1], m.order.index(c[2])))
    trust, _, rid, goal, cell, robot_moves, clearance, human_moves, risky = candidates[0]
    ask(
        m,
        "consent",
        (rid,),
        {
            "trust": trust,
            "goal": goal.to_json(),
            "goal_cell": list(cell),
            "robot_moves": robot_moves,
            "human_moves": human_moves,
            "risky_cells": [list(c) for c in risky],
        },
        {
            "goal": goal.prop,
            "goal_json": goal.to_json(),
            "cell": list(cell),
            "trust": trust,
            "clearance": clearance,
        },
    )
    collect(m)


def _target(m: MissionState, rb: RobotState, note: dict[str, Any]) -> tuple[Cell, int] | None:
    """Return the goal cell and moves of a request if the robot still heads there."""
    if rb.motion.mode != "robot" or rb.plan.group:
        return None
    target = next_goal_cell(m, rb)
    if target is None or target[0].prop != note["goal"] or list(target[1]) != note["cell"]:
        return None
    return target[1], target[2]


def answer_consent(m: MissionState, pending: Pending, answer: OperatorAnswer | None) -> bool:
    """Apply a consent answer: on consent, ask for the path (from where the robot is now)."""
    rb = m.robots[pending.request.robot]
    note = pending.note
    if answer is None or not answer.accept or _target(m, rb, note) is None:
        return False
    cell = tuple(note["cell"])
    ask(
        m,
        "path",
        (rb.id,),
        {
            "start": [float(rb.motion.pos[0]), float(rb.motion.pos[1])],
            "goal": list(m.ws.center((cell[0], cell[1]))),
            "goal_cell": list(cell),
            "clearance": note["clearance"],
        },
        dict(note),
    )
    collect(m)
    return True


def answer_path(m: MissionState, pending: Pending, answer: OperatorAnswer | None) -> bool:
    """Apply a path answer: the robot follows the path if it fits (``human_plan_start``).

    The path must start within half a cell of the robot and end in the goal cell;
    otherwise it is not used (``operator_path_rejected``).
    """
    rb = m.robots[pending.request.robot]
    note = pending.note
    if answer is None or not answer.accept:
        return False
    target = _target(m, rb, note)
    why = _path_fault(m, rb, answer, note)
    if target is None or why:
        m.event(rb.id, "operator_path_rejected", request=pending.request.id, reason=why or "stale")
        return False
    _, robot_moves = target
    path = human_path(m.ws, answer.path, float(note["clearance"]))
    mo = rb.motion
    mo.human, mo.human_s = path, 0.0
    mo.return_cell = mo.cell
    m.operator_with = rb.id
    m.set_mode(rb, "human")
    m.event(
        rb.id,
        "human_plan_start",
        goal=note["goal_json"],
        trust=round(float(note["trust"]), 4),
        length_m=round(path.length, 3),
        robot_moves=robot_moves,
        clearance=round(path.clearance, 4),
        cells=[list(c) for c in path.cells],
    )
    return True


def _path_fault(
    m: MissionState, rb: RobotState, answer: OperatorAnswer, note: dict[str, Any]
) -> str | None:
    pts = answer.path
    if len(pts) < 2:
        return "a path needs at least two points"
    if math.dist(pts[0], (float(rb.motion.pos[0]), float(rb.motion.pos[1]))) > 0.5 * m.ws.cell_size:
        return f"the path starts at {list(pts[0])}, not at the robot"
    if not all(m.ws.bounds.covers(Point(p)) for p in pts):
        return "the path leaves the workspace"
    if list(m.ws.cell_at(pts[-1])) != list(note["cell"]):
        return f"the path ends in {list(m.ws.cell_at(pts[-1]))}, not in the goal cell"
    return None


def end_human(m: MissionState, rb: RobotState, kind: str, **data: Any) -> None:
    """End the operator's work with ``rb`` (``human_plan_end`` or ``human_plan_release``)."""
    if m.operator_with == rb.id:
        m.operator_with = None
    m.event(rb.id, kind, **data)


def release(m: MissionState, rb: RobotState, distance: float, here: Cell) -> None:
    """Drop a human plan: the robot came too close to a true obstacle (section 4.4)."""
    rb.counters.faults += 1
    sense(m, rb)
    end_human(m, rb, "human_plan_release", distance=round(distance, 4), cell=list(here))
    m.event(rb.id, "fault", faults=rb.counters.faults, cell=list(here))
