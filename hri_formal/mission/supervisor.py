"""The human supervisor's joint plans for conflicts the protocol could not clear (4.3.1).

A robot that waits or replans on the same conflict more than ``protocol.wait_bound`` /
``protocol.replan_bound`` times goes, with the robots it gives way to (and those they give
way to, at most ``protocol.conflict_limit`` robots), to the supervisor. The supervisor
plans for them jointly with :func:`hri_formal.planning.joint.plan_joint`: a centralized
model of just those robots on the map the team knows, the other robots' cells blocked.
Each moving robot must get ``protocol.supervisor_reach`` free cells along its own plan (or
to its end) and a robot with no move left must come back to its cell; the model is a
local sub-space, grown by ``protocol.supervisor_margins``, and the whole map only for
conflicts of at most ``protocol.supervisor_full_map`` robots.

The operator arbitrates (an ``arbitrate`` request): it accepts the joint plan, or draws
paths for the robots instead; the robots then follow the plan in step as one *group*.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence, Set
from typing import Any, cast

from shapely.geometry import Point

from hri_formal.core.transition import grid_transition_system, local_subsystem
from hri_formal.core.workspace import OBSTACLE, Cell, Workspace, cell_prop
from hri_formal.errors import CheckTimeout, NoPlanError
from hri_formal.ltl.patterns import mission_spec
from hri_formal.mission.exchange import ask, collect, waiting_robots
from hri_formal.mission.human import path_cells
from hri_formal.mission.knowledge import known_map
from hri_formal.mission.messages import OperatorAnswer
from hri_formal.mission.protocol import Decision
from hri_formal.mission.state import MissionState, Pending
from hri_formal.planning.joint import JointPlan, plan_joint

__all__ = [
    "conflict_set",
    "supervise",
    "answer_arbitrate",
    "drawn_plan",
    "joint_plan_of_paths",
    "drawn_cells",
]


def conflict_set(m: MissionState, rid: str, decisions: Mapping[str, Decision]) -> list[str]:
    """Return the robots of a conflict: whom ``rid`` gives way to, and so on.

    At most ``protocol.conflict_limit`` robots, all in robot mode.
    """
    limit = m.scenario.protocol.conflict_limit
    out = [rid]
    frontier = [rid]
    while frontier and len(out) < limit:
        nxt = []
        for r in frontier:
            for o in decisions[r].others:
                if o not in out and m.robots[o].motion.mode == "robot" and len(out) < limit:
                    out.append(o)
                    nxt.append(o)
        frontier = nxt
    return out


def _joint_plan(m: MissionState, ids: list[str]) -> tuple[JointPlan | None, str]:
    """Return the supervisor's joint plan for ``ids`` (or None) and the last failure."""
    p = m.scenario.protocol
    ws = known_map(m)
    others = {m.robots[o].motion.cell for o in m.order if o not in ids}
    blocked_ws = ws.with_obstacles(cells=ws.obstacle_cells | others, polygons=ws.obstacle_polygons)
    specs = {}
    around: list[Cell] = []
    for rid in ids:
        rb = m.robots[rid]
        around.append(rb.motion.cell)
        free_plan = [c for c in rb.plan.cells if c not in others]
        if free_plan:
            target = free_plan[min(len(free_plan), p.supervisor_reach) - 1]
            around.append(target)
            specs[rid] = mission_spec(goals=[cell_prop(target)], obstacles=[OBSTACLE])
        else:
            specs[rid] = mission_spec(final_goals=[cell_prop(rb.motion.cell)], obstacles=[OBSTACLE])
    margins: tuple[int | None, ...] = tuple(p.local_margin + e for e in p.supervisor_margins)
    if len(ids) <= p.supervisor_full_map:
        margins += (None,)
    timeout = min(m.timeout or p.supervisor_timeout, p.supervisor_timeout)
    error = ""
    for margin in margins:
        systems = {}
        for rid in ids:
            full = grid_transition_system(blocked_ws, m.robots[rid].motion.cell)
            systems[rid] = full if margin is None else local_subsystem(full, around, margin)
        try:
            jp = plan_joint(systems, specs, timeout, title=f"mission {m.scenario.name}: supervisor")
            return jp, ""
        except (NoPlanError, ValueError, CheckTimeout) as exc:
            error = str(exc)
    return None, error


def supervise(m: MissionState, ids: list[str]) -> bool:
    """Let the supervisor plan for the robots of a conflict; return True if they got a plan.

    The joint plan (or its absence) goes to the operator as an ``arbitrate`` request; the
    robots get a plan when the operator accepts it or draws paths that fit
    (:func:`answer_arbitrate`). An answer that comes later is applied then; until it comes
    the robots hold still and are not handed to the supervisor again.
    """
    if waiting_robots(m) & set(ids):  # already waiting for the operator's arbitration
        return False
    jp, error = _joint_plan(m, ids)
    plans: dict[str, list[list[int]]] | None = None
    details: dict[str, Any] = {
        "robots": list(ids),
        "joint_plan": None,
        "cells": {r: list(m.robots[r].motion.cell) for r in ids},
    }
    if jp is None:
        m.event(ids[0], "supervisor", robots=ids, outcome="no_plan", reason=error)
        details["reason"] = error
    else:
        last = max(
            (
                max((k for k, c in enumerate(jp.paths[r]) if c != jp.paths[r][-1]), default=-1)
                for r in ids
            ),
            default=-1,
        )
        plans = {r: [list(cast(Cell, c)) for c in jp.paths[r][1 : last + 2]] for r in ids}
        details["joint_plan"] = {r: [list(m.robots[r].motion.cell), *plans[r]] for r in ids}
    note = {
        "plans": plans,
        "makespan": jp.makespan if jp is not None else None,
        "cells": {r: list(m.robots[r].motion.cell) for r in ids},
    }
    pending = ask(m, "arbitrate", tuple(ids), details, note)
    return collect(m).get(pending.request.id, False)


def answer_arbitrate(m: MissionState, pending: Pending, answer: OperatorAnswer | None) -> bool:
    """Apply an arbitration: the joint plan accepted, or the operator's drawn paths.

    Not applied (``operator_plan_rejected``) when a robot has moved or left robot mode
    since the request, or when drawn paths do not make a valid joint plan
    (:func:`drawn_plan`).
    """
    ids = list(pending.request.robots)
    note = pending.note
    if answer is None or not answer.accept:
        return False
    stale = [
        r
        for r in ids
        if list(m.robots[r].motion.cell) != note["cells"][r]
        or m.robots[r].motion.mode != "robot"
        or m.robots[r].plan.group
    ]
    plans: dict[str, list[Cell]] | None = None
    outcome = "planned"
    why = f"{', '.join(stale)} moved on" if stale else ""
    if not stale and answer.paths:
        plans, why = drawn_plan(m, ids, answer.paths)
        outcome = "operator_paths"
    elif not stale and note["plans"] is not None:
        plans = {r: [(c[0], c[1]) for c in note["plans"][r]] for r in ids}
    elif not stale:
        why = "no joint plan to accept"
    if plans is None:
        m.event(ids[0], "operator_plan_rejected", request=pending.request.id, reason=why)
        return False
    for rid in ids:
        rb = m.robots[rid]
        rb.plan.cells = list(plans[rid])
        rb.plan.needs_plan = False
        rb.counters.waits = rb.counters.replans_on_conflict = 0
        rb.plan.group = frozenset(ids)
    makespan = note["makespan"] if outcome == "planned" else len(plans[ids[0]])
    m.event(
        ids[0],
        "supervisor",
        robots=ids,
        outcome=outcome,
        makespan=makespan,
        plans={rid: [list(c) for c in plans[rid]] for rid in ids},
    )
    return True


def drawn_cells(ws: Workspace, points: Sequence[tuple[float, float]]) -> list[Cell]:
    """Return the cells a drawn path visits, one per step; a repeated point is a wait."""
    cells = [ws.cell_at(points[0])]
    for a, b in zip(points, points[1:], strict=False):
        if a == b:
            cells.append(cells[-1])
        else:
            cells.extend(c for c in path_cells(ws, [a, b])[1:])
    return cells


def drawn_plan(
    m: MissionState, ids: Sequence[str], paths: Mapping[str, Sequence[tuple[float, float]]]
) -> tuple[dict[str, list[Cell]] | None, str]:
    """Turn paths drawn for the robots of a conflict into a joint plan in the grid.

    Each path becomes the cells it crosses, one per step (:func:`drawn_cells`: a point
    drawn twice in a row is a wait); it must start in its robot's cell, move between side
    neighbours and stay off the obstacles the team knows. The plans are followed in step
    (a robot that arrives first waits at its end): no two robots may share a cell at one
    step or swap cells.

    Returns
    -------
    (dict or None, str)
        The plans (the cells after the robot's own, all of one length), or None and why.
    """
    blocked = known_map(m).obstacles
    starts = {rid: m.robots[rid].motion.cell for rid in ids}
    return joint_plan_of_paths(m.ws, blocked, starts, ids, paths)


def joint_plan_of_paths(
    ws: Workspace,
    blocked: Set[Cell],
    starts: Mapping[str, Cell],
    ids: Sequence[str],
    paths: Mapping[str, Sequence[tuple[float, float]]],
) -> tuple[dict[str, list[Cell]] | None, str]:
    """Check drawn paths against a map and the robots' cells (see :func:`drawn_plan`).

    Parameters
    ----------
    ws : Workspace
    blocked : set of Cell
        The obstacle cells of the team's map.
    starts : mapping of robot id to Cell
        Each robot's cell now.
    ids : sequence of str
        The robots of the conflict.
    paths : mapping of robot id to points
        The drawn paths, metres.
    """
    tracks: dict[str, list[Cell]] = {}
    for rid in ids:
        pts = paths.get(rid)
        if not pts or len(pts) < 2:
            return None, f"no path drawn for {rid}"
        if not all(ws.bounds.covers(Point(p)) for p in pts):
            return None, f"{rid}'s path leaves the workspace"
        cells = drawn_cells(ws, pts)
        here = starts[rid]
        if cells[0] != here:
            return None, f"{rid}'s path starts in {list(cells[0])}, not in its cell {list(here)}"
        for a, b in zip(cells, cells[1:], strict=False):
            if abs(a[0] - b[0]) + abs(a[1] - b[1]) > 1:
                return None, f"{rid}'s path goes from {list(a)} to {list(b)} in one move"
        hit = [c for c in cells if c in blocked]
        if hit:
            return None, f"{rid}'s path enters the obstacle cell {list(hit[0])}"
        tracks[rid] = cells
    n = max(len(t) for t in tracks.values())
    for t in tracks.values():
        t.extend([t[-1]] * (n - len(t)))
    for k in range(n):
        cells_k = [tracks[r][k] for r in ids]
        if len(set(cells_k)) != len(cells_k):
            return None, f"two robots in one cell at step {k}"
        if k + 1 < n:
            for i, ra in enumerate(ids):
                for rb in ids[i + 1 :]:
                    ta, tb = tracks[ra], tracks[rb]
                    if ta[k + 1] == tb[k] and tb[k + 1] == ta[k] and ta[k] != ta[k + 1]:
                        return None, f"{ra} and {rb} swap cells at step {k}"
    return {r: tracks[r][1:] for r in ids}, ""
