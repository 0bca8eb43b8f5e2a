"""Planning in the mission: who (re)plans, around whom, and with which specification.

A robot in robot mode (re)plans with the model checker when it has no plan for its
remaining goals, when a known obstacle now lies on its plan (Lemma 1: every plan ends by
reaching its goals or by discovering an obstacle), or when it must give way. It plans over
a local sub-space around its cell, its goals and the obstacles it knows (the full map when
that fails), with :func:`hri_formal.planning.single.plan`, around the plans of the robots
within range (a timed model: it may wait for a robot to pass rather than go round it).

Robots plan in priority order; one that finds no plan around the others plans alone, and
the robots its plan runs into plan again around it (they give way). When several robots
plan in one step and some find no plan around the others, the step's planning is tried in
other orders (``protocol.planning_rounds``) and the round with the fewest such robots is
kept.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Hashable
from typing import Any, cast

from hri_formal.core.reservations import Reservations, from_paths, violations
from hri_formal.core.transition import TransitionSystem, local_subsystem
from hri_formal.core.workspace import OBSTACLE, Cell, cell_prop
from hri_formal.errors import NoPlanError
from hri_formal.ltl.ast import Formula, Globally, Not, Prop, conj
from hri_formal.ltl.patterns import mission_spec, reach_avoid_parts
from hri_formal.mission.goals import (
    anticipated_goal,
    final_goals,
    give_up_unreachable,
    reach_goals,
    settled,
)
from hri_formal.mission.improve import improve_plans
from hri_formal.mission.knowledge import in_range, known_map, known_of
from hri_formal.mission.state import MissionState, PlanState, RobotState
from hri_formal.mission.tasks import (
    follow_lasso,
    heading,
    task_cells,
    task_parts,
    task_progress,
)
from hri_formal.planning.single import plan

__all__ = [
    "spec_for",
    "reservations_for",
    "replan",
    "plan_round",
    "crossed_by",
    "dissolve",
    "plan_blocked",
]


def spec_for(m: MissionState, rb: RobotState, blocked: frozenset[Cell] = frozenset()) -> Formula:
    """Return eq. 4.2 for ``rb``'s goals left, avoiding ``blocked`` cells, with the invariants.

    The invariants ``G p`` of the robot's and the scenario's ``spec``; the rest of them,
    the robot's task, is carried on from its progress (:mod:`.tasks`).
    """
    extra = [Not(Prop(cell_prop(c))) for c in sorted(blocked) if m.ws.contains(c)]
    return conj(
        [
            mission_spec(
                goals=[g.prop for g in reach_goals(m, rb)],
                final_goals=[g.prop for g in final_goals(m, rb)],
                obstacles=[OBSTACLE],
            ),
            *[Globally(e) for e in extra],
            task_parts(m.scenario, rb.spec)[0],
        ]
    )


def reservations_for(
    m: MissionState, rb: RobotState, wary: tuple[str, ...] = ()
) -> tuple[Reservations, Reservations]:
    """Return the cells and moves the robots within ``rb``'s range have claimed.

    A robot in robot mode with a plan claims its plan step by step and then its last
    cell for ever (it stays there until it plans again); one that has no plan claims its
    cell for ever; one that is about to plan in this step (it will plan around ``rb``)
    claims only, if its one goal left is a final cell, that cell from the earliest step
    it can get there. A robot on a human path or returning claims its cell for
    ``protocol.lookahead + 2`` steps. The robots in ``wary`` (those ``rb`` is in conflict
    with) may be running late: their plans are also claimed one step later.

    Returns
    -------
    (Reservations, Reservations)
        The claims with, and without, the goals of the robots about to plan.
    """
    paths: list[list[Cell]] = []
    parked: list[bool] = []
    arriving: dict[Hashable, int] = {}
    for oid in m.order:
        o = m.robots[oid]
        if oid == rb.id or not in_range(m, rb.id, oid):
            continue
        if o.motion.mode != "robot":
            paths.append([o.motion.cell] * (m.scenario.protocol.lookahead + 2))
            parked.append(False)
            continue
        if o.plan.needs_plan:
            goal = anticipated_goal(m, o)
            if goal is not None and goal[0] != rb.motion.cell:
                cell, eta = goal
                arriving[cell] = min(arriving.get(cell, eta), eta)
            continue
        path = [o.motion.cell, *o.plan.cells]
        paths.append(path)
        parked.append(True)
        if oid in wary:  # the same plan one step late
            paths.append([o.motion.cell, *path])
            parked.append(True)
    plain = from_paths(paths, parked)
    return (from_paths(paths, parked, arriving) if arriving else plain), plain


def replan(
    m: MissionState,
    rb: RobotState,
    reason: str,
    blocked: frozenset[Cell] = frozenset(),
    wary: tuple[str, ...] = (),
    give_way: bool = False,
) -> bool:
    """Plan ``rb``'s remaining goals on its map, around the plans of the robots in range.

    First with the other robots' plans as reservations (:func:`reservations_for`), so
    that ``rb`` waits for a robot to pass rather than going round it; if no such plan
    exists, with the ``blocked`` cells avoided for ever instead (the other robots are
    then left to the collision protocol). On failure with ``blocked`` cells (a
    conflict), the old plan is kept. A robot that has reached its goals stays put,
    unless it is to ``give_way`` (to a robot whose plan runs through its cell).

    Returns
    -------
    bool
        Whether ``rb`` has a plan it made now (or stays put, settled).
    """
    ps = rb.plan
    if ps.group:
        dissolve(m, ps.group)
    if not give_way and not reach_goals(m, rb) and settled(m, rb):
        ps.cells, ps.needs_plan, ps.around_others = [], False, True
        return True
    known = known_of(m, rb)
    full = m.maps.grid(known, rb.motion.cell)
    around = [c for g in reach_goals(m, rb) + final_goals(m, rb) for c in g.cells]
    around += [c for i in rb.knowledge.known for c in m.truth[i].cells]
    around += task_cells(m, rb)
    local = local_subsystem(full, around, m.scenario.protocol.local_margin)
    systems = [local, full] if local is not full else [full]
    res, plain = reservations_for(m, rb, wary)
    spec = spec_for(m, rb)
    attempts: list[tuple[TransitionSystem, Formula, Reservations | None]] = []
    task = task_progress(m, rb) if rb.task is not None else None
    if res and reach_avoid_parts(spec) is not None and task is None:
        attempts += [(ts, spec, res) for ts in systems]
        if plain != res:  # without the goals of the robots yet to plan
            attempts.append((full, spec, plain))
    spec_blocked = spec_for(m, rb, blocked)
    ahead = heading(m, rb) if task is not None else None
    if ahead is not None:  # a task robot keeps its order: the region it was heading for first
        attempts += [(ts, conj([spec_blocked, ahead]), None) for ts in systems]
    attempts += [(ts, spec_blocked, None) for ts in systems]
    error: str | None = None
    for ts, f, r in attempts:
        try:
            p = plan(
                ts,
                f,
                "auto",
                m.timeout,
                title=f"mission {m.scenario.name}, {rb.id}",
                reservations=r,
                task=task,
                as_data=True,
            )
        except NoPlanError as exc:
            if r is None:  # the reason without reservations is the one to report
                error = exc.reason
            continue
        cells = [cast(Cell, c) for c in p.path]
        if task is not None:  # the prefix, then the loop for as long as the task goes on
            follow_lasso(m, rb, cells, p.loop_start)
        elif p.loop_start + 1 < len(cells):  # an LTL loop: go round it once, then replan
            ps.cells = cells[1:]
        else:
            ps.cells = cells[1 : p.loop_start + 1] if p.loop_start > 0 else []
        ps.needs_plan = False
        ps.no_plan_reason = None
        ps.around_others = r is not None or not res
        m.event(
            rb.id,
            "replan",
            reason=reason,
            moves=p.moves,
            engine=p.engine,
            cells=ts.graph.number_of_nodes(),
            plan=[list(c) for c in ps.cells],
        )
        return True
    if blocked:
        m.event(rb.id, "no_plan", reason=f"{reason}: {error}", kept_plan=True)
        return False
    if give_up_unreachable(m, rb):
        return replan(m, rb, reason, give_way=give_way)
    ps.cells, ps.needs_plan = [], False
    ps.retry_at = m.k + m.scenario.protocol.retry_after
    if ps.no_plan_reason != error:
        m.event(rb.id, "no_plan", reason=error)
    ps.no_plan_reason = error
    return False


def plan_round(m: MissionState) -> None:
    """(Re)plan the robots that need it, in priority order (see the module documentation).

    Each plans around the plans of the robots in range (those that planned before it
    in this step too). A robot that finds no plan around the others plans without them;
    the robots in range whose plans its new plan crosses (a settled robot sitting on it
    included) then plan again around it, each at most once per step: they give way.
    When at least two robots planned around the others, their joint plan is then
    improved within ``protocol.improve_queries`` model-checker queries
    (:func:`hri_formal.mission.improve.improve_plans`).
    """
    order = list(m.by_priority)
    before = _planning_state(m)
    n_events = len(m.log.events)
    best: tuple[int, dict[str, tuple[Any, ...]], list[dict[str, Any]], int] | None = None
    for attempt in range(m.scenario.protocol.planning_rounds):
        if attempt:
            _restore_planning_state(m, before)
            del m.log.events[n_events:]
        planned, alone = _plan_in_order(m, order)
        if best is None or len(alone) < best[0]:
            around = sum(1 for r in planned if m.robots[r].plan.around_others)
            best = (len(alone), _planning_state(m), m.log.events[n_events:], around)
        if not alone or len(planned) < 2:
            break
        order = [r for r in order if r in alone] + [r for r in order if r not in alone]
    assert best is not None
    _restore_planning_state(m, best[1])
    m.log.events[n_events:] = best[2]
    if best[3] >= 2:  # robots planned around each other: improve their joint plan
        improve_plans(m)


def _planning_state(m: MissionState) -> dict[str, tuple[Any, ...]]:
    """Return what planning changes of every robot (to try another planning order)."""
    return {
        rid: (dataclasses.replace(rb.plan, cells=list(rb.plan.cells)), set(rb.goals.given_up))
        for rid, rb in m.robots.items()
    }


def _restore_planning_state(m: MissionState, state: dict[str, tuple[Any, ...]]) -> None:
    for rid, (ps, given_up) in state.items():
        rb = m.robots[rid]
        rb.plan = dataclasses.replace(cast(PlanState, ps), cells=list(ps.cells))
        rb.goals.given_up = set(given_up)


def _plan_in_order(m: MissionState, order: list[str]) -> tuple[list[str], list[str]]:
    """Plan the robots that need it in ``order``.

    Returns the robots planned, and those of them that planned alone (without the
    others' plans).
    """
    queue = [(rid, "") for rid in order]
    gave_way: set[str] = set()
    planned: list[str] = []
    alone: list[str] = []
    while queue:
        rid, why = queue.pop(0)
        rb = m.robots[rid]
        if rb.motion.mode != "robot":
            continue
        stuck = not rb.plan.cells and not settled(m, rb) and m.k >= rb.plan.retry_at
        blocked = plan_blocked(m, rb)
        if why:
            reason = why
        elif rb.plan.needs_plan or blocked or stuck:
            reason = "obstacle on the plan" if blocked else "new goals"
        else:
            continue
        planned.append(rid)
        if not replan(m, rb, reason, give_way=bool(why)) or rb.plan.around_others:
            continue
        alone.append(rid)
        for oid in crossed_by(m, rb):
            if oid not in gave_way:
                gave_way.add(oid)
                queue.append((oid, f"giving way to {rid}"))
    return planned, alone


def crossed_by(m: MissionState, rb: RobotState) -> list[str]:
    """Return the robots in range that ``rb``'s plan runs into, step by step.

    That is, into their plans, or their cells if they have none.
    """
    mine = from_paths([[rb.motion.cell, *rb.plan.cells]])
    out = []
    for oid in m.order:
        o = m.robots[oid]
        if oid == rb.id or o.motion.mode != "robot" or o.plan.group or not in_range(m, rb.id, oid):
            continue
        if violations([o.motion.cell, *o.plan.cells], mine):
            out.append(oid)
    return out


def dissolve(m: MissionState, group: frozenset[str]) -> None:
    """End a joint plan: its robots plan on their own again."""
    for rid in group:
        m.robots[rid].plan.group = frozenset()
        m.robots[rid].plan.needs_plan = True


def plan_blocked(m: MissionState, rb: RobotState) -> bool:
    """Return True when an obstacle ``rb`` knows lies on its plan."""
    ws = known_map(m, rb)
    return any(c in ws.obstacles for c in rb.plan.cells)
