"""Collision avoidance in the mission (section 4.3.1): the protocol's verdicts carried out.

:func:`hri_formal.mission.protocol.resolve` says who goes, waits or replans. Here:

- a robot told to replan (head-on), or blocked by a robot that does not leave its cell
  (at once when that robot has nothing left to do, else after ``protocol.patience``
  waits), replans around the robots it gives way to, their next ``protocol.lookahead``
  cells and the settled robots in range; robots that replan are given a second round of
  the protocol with their new plans, so a successful replan costs no extra step;
- a robot that has replanned ``protocol.replan_bound`` times on conflicts, or waited more
  than ``protocol.wait_bound`` steps, goes with its conflict to the supervisor
  (:mod:`.supervisor`); when the supervisor finds no plan it tries again after another
  wait bound;
- a group on a joint plan waits as one, and is dropped when it waits more than
  ``protocol.wait_bound`` steps;
- a robot with nothing left on its plan (no goals left, or parked on its final goal) that
  blocks a robot following a human path gives way (``give_way``): it moves to the nearest
  free cell off that path, and plans its way back to its final goals afterwards;
- a robot on a human path (or on its way back after a release) goes through the same wait
  bound (:func:`unblock_human`): once it has waited more than ``protocol.wait_bound``
  steps, the robots in robot mode that block it give way as idle robots do, whatever they
  were doing (they plan on from the cell they moved to); when none can, it gives the human
  path up (``human_plan_release`` with ``reason: "blocked"``, the operator is told; not a
  fault) and is handed to replanning and the supervisor in robot mode, from its cell when
  its map leaves that cell free, else after going back along the path to the last free
  cell behind it.
"""

from __future__ import annotations

from collections import deque

from hri_formal.core.workspace import Cell
from hri_formal.mission.exchange import waiting_robots
from hri_formal.mission.goals import final_goals, reach_goals, settled
from hri_formal.mission.human_planning import end_human
from hri_formal.mission.knowledge import in_range, known_map
from hri_formal.mission.motion import Move, hold, intents, start_return
from hri_formal.mission.protocol import Decision, resolve
from hri_formal.mission.replanning import dissolve, replan
from hri_formal.mission.state import MissionState, RobotState
from hri_formal.mission.supervisor import conflict_set, supervise

__all__ = ["decide", "unblock_human"]


def _resolve(m: MissionState) -> tuple[dict[str, Decision], dict[str, Move]]:
    groups = list({rb.plan.group for rb in m.robots.values() if len(rb.plan.group) > 1})
    wants, moves = intents(m)
    return resolve(wants, lambda a, b: in_range(m, a, b), groups), moves


def _aside(m: MissionState, rb: RobotState, keep: set[Cell]) -> list[Cell]:
    """Return the shortest way from ``rb``'s cell to a free cell outside ``keep``."""
    ws = known_map(m, rb)
    taken = {o.motion.cell for o in m.robots.values() if o.id != rb.id}
    start = rb.motion.cell
    prev: dict[Cell, Cell | None] = {start: None}
    queue = deque([start])
    while queue:
        c = queue.popleft()
        if c not in keep and c != start:
            path = [c]
            while prev[path[-1]] not in (None, start):
                path.append(prev[path[-1]])  # type: ignore[arg-type]
            return path[::-1]
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            n = (c[0] + dx, c[1] + dy)
            if (
                0 <= n[0] < ws.cols
                and 0 <= n[1] < ws.rows
                and n not in prev
                and n not in ws.obstacles
                and n not in taken
            ):
                prev[n] = c
                queue.append(n)
    return []


def _human_keep(rb: RobotState) -> set[Cell]:
    """Return the cells a robot on a human path (or returning) needs: path, cell, return."""
    mo = rb.motion
    keep = set(mo.human.cells) if mo.human is not None else set()
    return keep | {mo.cell} | ({mo.return_cell} if mo.return_cell is not None else set())


def _step_aside(m: MissionState, rid: str, o: str, keep: set[Cell], **data: object) -> bool:
    """Move robot ``o`` to the nearest free cell outside ``keep`` for ``rid``; True if it can."""
    ro = m.robots[o]
    way = _aside(m, ro, keep)
    if not way:
        return False
    ro.plan.cells = way
    ro.plan.needs_plan = False
    m.event(o, "give_way", to=rid, cell=list(way[-1]), moves=len(way), **data)
    return True


def _make_way(m: MissionState, decisions: dict[str, Decision]) -> bool:
    """Idle robots blocking a robot on a human path move aside; True if one does."""
    moved = False
    for rid in m.order:
        rb, d = m.robots[rid], decisions[rid]
        mo = rb.motion
        if mo.mode not in ("human", "returning") or d.conflict != "blocked" or d.action != "wait":
            continue
        keep = _human_keep(rb)
        for o in d.others:
            ro = m.robots[o]
            if ro.motion.mode != "robot" or ro.plan.cells or ro.plan.group:
                continue
            moved |= _step_aside(m, rid, o, keep)
    return moved


def unblock_human(m: MissionState, rb: RobotState, decisions: dict[str, Decision]) -> str:
    """Hand a robot on a human path (or returning) that waited too long on to the others.

    Called once ``rb`` has waited more than ``protocol.wait_bound`` decision steps. First
    the robots it gives way to that are in robot mode, not on a joint plan, not waiting for
    the operator and not moving in this step, move aside off its path (``give_way`` with
    ``reason: "wait_bound"``); they plan on from there. When none can, ``rb`` gives the
    human path up: in human mode it is released (``human_plan_release`` with
    ``reason: "blocked"`` and the robots it waited for; the operator is told, and it is not
    a fault); then, in a cell its map leaves free, it is in robot mode there and plans
    (and goes to the supervisor when it still cannot move); in a cell its map blocks (the
    gap of a human path) it first goes back along the path to the last free cell behind
    it (returning mode). A robot returning in a blocked cell keeps waiting.

    Returns
    -------
    str
        ``"give_way"`` (robots moved aside), ``"robot"`` (now in robot mode),
        ``"returning"`` (going back) or ``"wait"`` (nothing could be done).
    """
    mo = rb.motion
    decision = decisions[rb.id]
    keep = _human_keep(rb)
    waiting = waiting_robots(m)
    moved = False
    for o in decision.others:
        ro = m.robots[o]
        if ro.motion.mode != "robot" or ro.plan.group or o in waiting:
            continue
        if decisions[o].action == "go":
            continue  # its move in this step is under way: it is asked again if need be
        moved |= _step_aside(m, rb.id, o, keep, reason="wait_bound")
    if moved:
        rb.counters.waits = 0
        return "give_way"
    free = mo.cell not in known_map(m, rb).obstacles
    if mo.mode == "human":
        end_human(
            m,
            rb,
            "human_plan_release",
            reason="blocked",
            others=list(decision.others),
            waits=rb.counters.waits,
            cell=list(mo.cell),
        )
        if not free:
            start_return(m, rb)
            rb.counters.waits = 0
            return "returning"
    elif not free:
        return "wait"
    else:
        m.event(
            rb.id, "return_end", reason="blocked", others=list(decision.others), cell=list(mo.cell)
        )
    mo.human, mo.return_cell = None, None
    m.set_mode(rb, "robot")
    rb.plan.cells, rb.plan.needs_plan, rb.plan.around_others = [], True, True
    return "robot"


def decide(m: MissionState) -> dict[str, Move]:
    """Run the collision protocol; return the move of every robot (see the module doc)."""
    p = m.scenario.protocol
    decisions, moves = _resolve(m)
    if _make_way(m, decisions):
        decisions, moves = _resolve(m)
    replanned = False
    for rid in m.order:
        rb = m.robots[rid]
        d = decisions[rid]
        if d.action in ("go", "stay") or rb.motion.mode != "robot" or rb.plan.group:
            continue
        blocker_idle = all(
            settled(m, m.robots[o]) or not m.robots[o].plan.cells for o in d.others
        )
        waited = rb.counters.waits + 1
        if d.action == "replan" or (
            d.conflict == "blocked" and (blocker_idle or waited >= p.patience)
        ):
            if rb.counters.replans_on_conflict >= p.replan_bound:
                # a replanning loop: the supervisor takes over
                involved = conflict_set(m, rid, decisions)
                if len(involved) > 1 and not any(m.robots[o].plan.group for o in involved):
                    if supervise(m, involved):
                        replanned = True
                        continue
            rb.counters.replans_on_conflict += 1
            blocked: set[Cell] = set()
            for o in d.others:
                ro = m.robots[o]
                blocked.add(ro.motion.cell)
                blocked.update(ro.plan.cells[: p.lookahead])
            for o in m.order:  # robots that will not move again, within range
                if o != rid and in_range(m, rid, o) and settled(m, m.robots[o]):
                    blocked.add(m.robots[o].motion.cell)
            blocked.discard(rb.motion.cell)
            goals = {c for g in reach_goals(m, rb) + final_goals(m, rb) for c in g.cells}
            reason = f"{d.conflict} with {', '.join(d.others)}"
            replanned |= replan(m, rb, reason, frozenset(blocked - goals), wary=d.others)
    if replanned:
        decisions, moves = _resolve(m)
    out: dict[str, Move] = {}
    for rid in m.order:
        rb = m.robots[rid]
        d = decisions[rid]
        m.log.robots[rid].propositions.append(
            [m.step, d.communication, d.observation, d.control]
        )
        if d.action in ("go", "stay"):
            rb.counters.waits = 0 if d.action == "go" else rb.counters.waits
            # a robot on a human path whose next stretch stays in its cell still follows it
            follows = d.action == "stay" and rb.motion.mode in ("human", "returning")
            out[rid] = moves[rid] if d.action == "go" or follows else hold(m, rb)
            continue
        rb.counters.waits += 1
        out[rid] = hold(m, rb)
        m.event(rid, "wait", conflict=d.conflict, others=list(d.others))
        if rb.plan.group and rb.counters.waits > p.wait_bound:
            dissolve(m, rb.plan.group)  # a joint plan stuck behind another robot is dropped
            continue
        if rb.motion.mode in ("human", "returning"):
            if rb.counters.waits > p.wait_bound:
                unblock_human(m, rb, decisions)
            continue
        if rb.plan.group:
            continue  # a robot on a joint plan waits with its group
        if rb.counters.waits > p.wait_bound or rb.counters.replans_on_conflict > p.replan_bound:
            involved = conflict_set(m, rid, decisions)
            if len(involved) > 1 and not any(m.robots[o].plan.group for o in involved):
                if supervise(m, involved):
                    for o in involved:
                        out[o] = hold(m, m.robots[o])
                else:
                    rb.counters.waits = 0  # try again after another wait bound
    return out
