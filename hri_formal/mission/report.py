"""Independent checks of a mission's record, and its ``run.json`` document.

:func:`check_log` decides the ``result`` of a run from the recorded data alone, not from the
controller's own flags:

- ``all_goals_reached``: every team goal lies on the executed cells of the robot it was
  last assigned to (``assignments``), and every robot's own goals on its own;
- ``spec_satisfied``: the LTL evaluator on each robot's executed cells (a lasso that stays
  in its last cell) for eq. 4.2: ``F g`` of each team goal and ``F G f`` of each final
  goal by the robot assigned to it, each robot's own goals; each robot's own task and
  the scenario's extra ``spec``, conjunct by conjunct (``tasks``, judged as
  :mod:`hri_formal.mission.judge` says: on the prefix, as safety, over the ``horizon``
  loops completed, or on the finished run; ``unknown`` for a liveness conjunct on a
  truncated run), and
  ``G !(obstacle & !risky)`` for every robot: robots never enter a cell an obstacle blocks
  without free passage (under human plans they may cross ``risky`` cells, between
  obstacles; the continuous check below guards those);
- ``collisions``: decision steps where two robots are in one cell or swap cells, plus
  simulation steps where two robots are closer than ``protocol.min_separation``;
- ``obstacle_contacts``: simulation steps where a robot touches a true obstacle;
- ``collision_term``: eq. 4.2's :math:`\\square(\\pi^c_i \\wedge \\pi^o_i \\rightarrow
  \\neg\\pi^u_i)` for every robot, by the LTL evaluator on its recorded ``propositions``
  (``collision_term_steps`` lists the decision steps that break it); part of
  ``spec_satisfied``;
- ``illegal_moves``: pairs of successive decision cells that are not a move of the
  transition system (4-connected, or staying). Under a human path (or the way back from
  one) the cells of successive *simulation* steps must be neighbours (8-connected: a
  continuous path may cut a corner) and only there; part of ``spec_satisfied``.

A run stopped by ``max_steps`` (``truncated``) is a finite prefix: a reach conjunct
``F g`` is satisfied when the prefix visits ``g`` (every continuation satisfies it), but
``F G f`` and an unvisited ``F g`` are undecided, listed in ``unknown``; such a run's
``verdict`` is ``unknown`` (never ``satisfied``) and ``spec_satisfied`` is false. Safety
conjuncts are judged on the prefix. ``verdict`` is ``satisfied``, ``violated`` or
``unknown``; ``hri run`` exits 0, 1 or 3 accordingly.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from itertools import combinations
from typing import Any

import numpy as np

from hri_formal.core.workspace import OBSTACLE, RISKY, Cell
from hri_formal.ltl.ast import And, Finally, Formula, Globally, Not, Prop
from hri_formal.ltl.evaluator import Lasso, evaluate, holds
from hri_formal.ltl.patterns import collision_avoidance
from hri_formal.mission.judge import judge_tasks
from hri_formal.mission.log import MissionLog
from hri_formal.mission.sensing import Obstacle, obstacles_of, touching

__all__ = [
    "check_log",
    "run_json",
    "obstacles_json",
    "decision_cells",
    "arrival_step",
    "illegal_moves",
    "collision_term_steps",
    "VERDICTS",
]

VERDICTS = ("satisfied", "violated", "unknown")
"""The values of ``result["verdict"]``."""

COLLISION_TERM = collision_avoidance("c", "o", "u")
"""Eq. 4.2's collision avoidance term over one robot's recorded propositions."""


def decision_cells(log: MissionLog, rid: str) -> list[Cell]:
    """Return robot ``rid``'s cell at every decision step (step 0 first)."""
    per = log.scenario.protocol.steps_per_move
    return [(x, y) for step, x, y in log.robots[rid].cells if step % per == 0]


def arrival_step(cells: list[Cell], goal: Cell) -> int:
    """Return the decision step from which the robot stays at ``goal`` (``len`` if never).

    This is an agent's cost in the path-finding sense: the last time it arrives at its
    goal and then stays.
    """
    k = len(cells)
    while k > 0 and cells[k - 1] == goal:
        k -= 1
    return k if k < len(cells) else len(cells)


def _modes_at(log: MissionLog, rid: str) -> dict[int, str]:
    """Return the mode in force at every simulation step (from the mode changes)."""
    changes = sorted(
        ((int(step), str(mode)) for step, mode in log.robots[rid].modes), key=lambda c: c[0]
    )  # stable: of two changes at one step the later one holds
    out: dict[int, str] = {}
    mode, i = "robot", 0
    for step, _x, _y in log.robots[rid].cells:
        while i < len(changes) and changes[i][0] <= step:
            mode = changes[i][1]
            i += 1
        out[int(step)] = mode
    return out


def illegal_moves(log: MissionLog, rid: str) -> list[dict[str, Any]]:
    """Return the recorded moves of ``rid`` that the transition system does not have.

    Between two decision steps in robot mode the decision cells must be equal or share a
    side. While a human path is followed (mode ``human`` or ``returning`` at either end)
    every pair of successive simulation-step cells must be equal or touch (sides or
    corners), and every cell must be one the operator's path crosses (the ``cells`` of
    its ``human_plan_start`` event, the risky gap cells included) or the cell it started
    from. Each entry is ``{"robot", "step", "from", "to"}`` (``step`` the later one).
    """
    per = log.scenario.protocol.steps_per_move
    modes = _modes_at(log, rid)
    cells = log.robots[rid].cells
    human = ("human", "returning")
    starts = sorted(
        (int(e["step"]), {tuple(c) for c in e.get("cells", ())})
        for e in log.events
        if e["type"] == "human_plan_start" and e.get("robot") == rid
    )
    where = {int(step): (x, y) for step, x, y in cells}
    out: list[dict[str, Any]] = []
    last: tuple[int, Cell] | None = None
    for (s0, x0, y0), (s1, x1, y1) in zip(cells, cells[1:], strict=False):
        on_path = modes.get(s0) in human or modes.get(s1) in human
        if on_path and max(abs(x1 - x0), abs(y1 - y0)) > 1:
            out.append({"robot": rid, "step": s1, "from": [x0, y0], "to": [x1, y1]})
        elif modes.get(s1) in human and starts:
            begun = [(s, c) for s, c in starts if s <= s1]
            if begun:  # off the cells the operator's path crosses
                s_start, allowed = begun[-1]
                if (x1, y1) not in allowed and (x1, y1) != where.get(s_start):
                    out.append({"robot": rid, "step": s1, "from": [x0, y0], "to": [x1, y1]})
        if s0 % per == 0:
            last = (s0, (x0, y0))
        if s1 % per == 0 and last is not None:
            (sa, (xa, ya)) = last
            span_human = any(modes.get(t) in human for t in range(sa, s1 + 1))
            if not span_human and abs(x1 - xa) + abs(y1 - ya) > 1:
                out.append({"robot": rid, "step": s1, "from": [xa, ya], "to": [x1, y1]})
    return out


def collision_term_steps(log: MissionLog, rid: str) -> list[int]:
    """Return the decision steps at which ``rid``'s ``c & o -> !u`` fails.

    The term is evaluated with the LTL evaluator on the word of the recorded
    ``[step, c, o, u]`` (a lasso that repeats the last record); these are the positions
    where its body is false.
    """
    rows = log.robots[rid].propositions
    if not rows:
        return []
    word = tuple(
        frozenset(p for p, v in zip(("c", "o", "u"), row[1:], strict=True) if v) for row in rows
    )
    lasso = Lasso(word, len(word) - 1)
    assert isinstance(COLLISION_TERM, Globally)
    body = evaluate(COLLISION_TERM.arg, lasso)
    return [int(rows[k][0]) for k in range(len(rows)) if not body[k]]


def _reached_in_prefix(goal_prop: str, lasso: Lasso) -> bool:
    return any(goal_prop in labels for labels in lasso.states)


def check_log(log: MissionLog) -> dict[str, Any]:
    """Compute the ``result`` of a run from its record (see the module documentation)."""
    sc = log.scenario
    ws = sc.workspace
    ids = [r.id for r in sc.robots]
    truncated = log.done_reason == "max_steps"
    tracks = {rid: decision_cells(log, rid) for rid in ids}
    lassos = {
        rid: Lasso(tuple(ws.labels(c) for c in cells), len(cells) - 1)
        for rid, cells in tracks.items()
    }
    ok = True
    missing: list[Any] = []
    unknown: list[str] = []

    def live(formula: Formula, prop: str, rids: list[str], reach: bool) -> bool | None:
        """Judge a liveness conjunct for some robot of ``rids``: True, False or None."""
        if truncated:
            if reach and any(_reached_in_prefix(prop, lassos[r]) for r in rids):
                return True
            unknown.append(f"{formula} ({', '.join(rids)})")
            return None
        return any(holds(formula, lassos[r]) for r in rids)

    owner: dict[str, str] = {}  # a team goal counts for the robot it was last assigned to
    for record in log.assignments:
        for rid, goals in record["goals"].items():
            for g in goals:
                owner[json.dumps(g)] = rid
    for g, formula, reach in [(g, Finally(Prop(g.prop)), True) for g in sc.goals] + [
        (f, Finally(Globally(Prop(f.prop))), False) for f in sc.final_goals
    ]:
        rid = owner.get(json.dumps(g.to_json()))
        if rid is None or live(formula, g.prop, [rid], reach) is not True:
            ok = False
            missing.append(g.to_json())
    safe: Formula = Globally(Not(And((Prop(OBSTACLE), Not(Prop(RISKY))))))
    tasks = judge_tasks(log, tracks, truncated)
    spec_ok = True
    violations: list[str] = []
    term_steps: dict[str, list[int]] = {}
    moves_bad: list[dict[str, Any]] = []
    for r in sc.robots:
        own = [(g, Finally(Prop(g.prop)), True) for g in r.goals] + [
            (g, Finally(Globally(Prop(g.prop))), False) for g in r.final_goals
        ]
        for goal, formula, reach in own:
            if live(formula, goal.prop, [r.id], reach) is not True:
                ok = False
                missing.append(goal.to_json())
        if not holds(safe, lassos[r.id]):
            spec_ok = False
            violations.append(f"{r.id} violates safety: {safe}")
        for row in tasks.get(r.id, []):
            if row["verdict"] == "violated":
                spec_ok = False
                violations.append(f"{r.id} violates spec: {row['conjunct']} ({row['detail']})")
            elif row["verdict"] == "unknown":
                unknown.append(f"{row['conjunct']} ({r.id})")
        term_steps[r.id] = collision_term_steps(log, r.id)
        if term_steps[r.id]:
            spec_ok = False
            violations.append(
                f"{r.id} violates {COLLISION_TERM} at decision steps {term_steps[r.id]}"
            )
        bad = illegal_moves(log, r.id)
        if bad:
            spec_ok = False
            moves_bad.extend(bad)
            violations.append(f"{r.id} makes {len(bad)} move(s) the transition system lacks")
    vertex = swaps = 0
    n = min(len(t) for t in tracks.values()) if tracks else 0
    for k in range(n):
        cells = [tracks[r][k] for r in ids]
        vertex += len(cells) - len(set(cells))
        if k + 1 < n:
            for a, b in combinations(ids, 2):
                ta, tb = tracks[a], tracks[b]
                if ta[k] != ta[k + 1] and ta[k + 1] == tb[k] and tb[k + 1] == ta[k]:
                    swaps += 1
    traj = {rid: np.array([row[1:] for row in log.robots[rid].trajectory]) for rid in ids}
    close = 0
    min_dist = math.inf
    m = min(len(t) for t in traj.values()) if traj else 0
    for a, b in combinations(ids, 2):
        d = np.linalg.norm(traj[a][:m] - traj[b][:m], axis=1)
        if len(d):
            min_dist = min(min_dist, float(d.min()))
            close += int((d < sc.protocol.min_separation - 1e-9).sum())
    truth = obstacles_of(ws)
    contacts = 0
    for rid in ids:
        if len(traj[rid]):
            contacts += int(touching(truth, traj[rid][:, 0], traj[rid][:, 1]).sum())
    safe_ok = spec_ok and vertex + swaps + close == 0 and contacts == 0
    if not safe_ok or (ok is False and not unknown):
        verdict = "violated"
    elif unknown:
        verdict = "unknown"
    else:
        verdict = "satisfied"
    return {
        "all_goals_reached": ok,
        "collisions": vertex + swaps + close,
        "vertex_conflicts": vertex,
        "swaps": swaps,
        "too_close_steps": close,
        "min_distance_m": round(min_dist, 4) if math.isfinite(min_dist) else None,
        "obstacle_contacts": contacts,
        "collision_term": {rid: not steps for rid, steps in term_steps.items()},
        "collision_term_steps": {rid: s for rid, s in term_steps.items() if s},
        "illegal_moves": moves_bad,
        "truncated": truncated,
        "unknown": unknown,
        "verdict": verdict,
        "spec_satisfied": verdict == "satisfied",
        "missing_goals": missing,
        "violations": violations,
        "tasks": tasks,
    }


def obstacles_json(obstacles: Sequence[Obstacle]) -> list[dict[str, Any]]:
    """Return the true obstacles as JSON: ``index``, ``cell`` or ``polygon``, ``cells``."""
    out = []
    for o in obstacles:
        entry: dict[str, Any] = {"index": o.index}
        if o.cell is not None:
            entry["cell"] = list(o.cell)
        else:
            coords = list(o.geometry.exterior.coords)[:-1]
            entry["polygon"] = [[round(x, 6), round(y, 6)] for x, y in coords]
        entry["cells"] = [list(c) for c in sorted(o.cells)]
        out.append(entry)
    return out


def run_json(log: MissionLog, result: dict[str, Any]) -> dict[str, Any]:
    """Return the ``run.json`` document of a mission run.

    Besides the record of the run, it holds what its figures need, so they can be drawn
    from ``run.json`` alone: ``obstacles`` (the true obstacles, numbered as the
    ``obstacle_detected`` events name them) and ``scenario_data`` (the scenario as read).
    """
    sc = log.scenario
    robots = {}
    for r in sc.robots:
        rl = log.robots[r.id]
        robots[r.id] = {
            "cells": rl.cells,
            "trajectory": [[t, round(x, 4), round(y, 4)] for t, x, y in rl.trajectory],
            "goals_reached": rl.goals_reached,
            "trust": rl.trust,
            "propositions": rl.propositions,
            "modes": rl.modes,
        }
    return {
        "scenario": sc.name,
        "seed": log.seed,
        "dt": sc.dt,
        "steps": log.steps,
        "decisions": log.decisions,
        "steps_per_move": sc.protocol.steps_per_move,
        "finished": log.finished,
        "done_reason": log.done_reason,
        "robots": robots,
        "utilization": log.utilization,
        "events": log.events,
        "assignments": log.assignments,
        "operator_log": log.operator_log,
        "result": result,
        "obstacles": obstacles_json(obstacles_of(sc.workspace)),
        "scenario_data": dict(sc.raw),
    }
