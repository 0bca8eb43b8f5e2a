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
  free cell off that path, and plans its way back to its final goals afterwards.
"""

from __future__ import annotations

from collections import deque

from hri_formal.core.workspace import Cell
from hri_formal.mission.goals import final_goals, reach_goals, settled
from hri_formal.mission.knowledge import in_range, known_map
from hri_formal.mission.motion import Move, hold, intents
from hri_formal.mission.protocol import Decision, resolve
from hri_formal.mission.replanning import dissolve, replan
from hri_formal.mission.state import MissionState, RobotState
from hri_formal.mission.supervisor import conflict_set, supervise

__all__ = ["decide"]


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


def _make_way(m: MissionState, decisions: dict[str, Decision]) -> bool:
    """Idle robots blocking a robot on a human path move aside; True if one does."""
    moved = False
    for rid in m.order:
        rb, d = m.robots[rid], decisions[rid]
        mo = rb.motion
        if mo.mode not in ("human", "returning") or d.conflict != "blocked" or d.action != "wait":
            continue
        keep = set(mo.human.cells) if mo.human is not None else set()
        keep |= {mo.cell} | ({mo.return_cell} if mo.return_cell is not None else set())
        for o in d.others:
            ro = m.robots[o]
            if ro.motion.mode != "robot" or ro.plan.cells or ro.plan.group:
                continue
            way = _aside(m, ro, keep)
            if way:
                ro.plan.cells = way
                ro.plan.needs_plan = False
                m.event(o, "give_way", to=rid, cell=list(way[-1]), moves=len(way))
                moved = True
    return moved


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
        blocker_idle = all(settled(m, m.robots[o]) or not m.robots[o].plan.cells for o in d.others)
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
        m.log.robots[rid].propositions.append([m.step, d.communication, d.observation, d.control])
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
        if rb.motion.mode != "robot" or rb.plan.group:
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
