"""Independent checks of a mission's record, and its ``run.json`` document.

:func:`check_log` decides the ``result`` of a run from the recorded data alone, not from the
controller's own flags:

- ``all_goals_reached``: every team goal lies on some robot's executed cells and every
  robot's own goals on its own;
- ``spec_satisfied``: the LTL evaluator on each robot's executed cells (a lasso that stays
  in its last cell) for eq. 4.2: ``F g`` of each goal by some robot, ``F G f`` of each
  final goal by some robot, each robot's own goals and the scenario's extra ``spec``, and
  ``G !(obstacle & !risky)`` for every robot: robots never enter a cell an obstacle blocks
  without free passage (under human plans they may cross ``risky`` cells, between
  obstacles; the continuous check below guards those);
- ``collisions``: decision steps where two robots are in one cell or swap cells, plus
  simulation steps where two robots are closer than ``protocol.min_separation``;
- ``obstacle_contacts``: simulation steps where a robot touches a true obstacle.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from itertools import combinations
from typing import Any

import numpy as np

from hri_formal.core.workspace import OBSTACLE, RISKY, Cell
from hri_formal.ltl.ast import And, Finally, Formula, Globally, Not, Prop
from hri_formal.ltl.evaluator import Lasso, holds
from hri_formal.mission.log import MissionLog
from hri_formal.mission.sensing import Obstacle, obstacles_of, touching

__all__ = ["check_log", "run_json", "obstacles_json", "decision_cells", "arrival_step"]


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


def check_log(log: MissionLog) -> dict[str, Any]:
    """Compute the ``result`` of a run from its record (see the module documentation)."""
    sc = log.scenario
    ws = sc.workspace
    ids = [r.id for r in sc.robots]
    tracks = {rid: decision_cells(log, rid) for rid in ids}
    lassos = {
        rid: Lasso(tuple(ws.labels(c) for c in cells), len(cells) - 1)
        for rid, cells in tracks.items()
    }
    ok = True
    missing: list[Any] = []
    for g in sc.goals:
        if not any(holds(Finally(Prop(g.prop)), lassos[r]) for r in ids):
            ok = False
            missing.append(g.to_json())
    for f in sc.final_goals:
        if not any(holds(Finally(Globally(Prop(f.prop))), lassos[r]) for r in ids):
            ok = False
            missing.append(f.to_json())
    safe: Formula = Globally(Not(And((Prop(OBSTACLE), Not(Prop(RISKY))))))
    spec_ok = ok
    violations: list[str] = []
    for r in sc.robots:
        own = [(g, Finally(Prop(g.prop))) for g in r.goals] + [
            (g, Finally(Globally(Prop(g.prop)))) for g in r.final_goals
        ]
        for goal, formula in own:
            if not holds(formula, lassos[r.id]):
                ok = spec_ok = False
                missing.append(goal.to_json())
        for name, check in (("safety", safe), ("spec", sc.spec)):
            if not holds(check, lassos[r.id]):
                spec_ok = False
                violations.append(f"{r.id} violates {name}: {check}")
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
    return {
        "all_goals_reached": ok,
        "collisions": vertex + swaps + close,
        "vertex_conflicts": vertex,
        "swaps": swaps,
        "too_close_steps": close,
        "min_distance_m": round(min_dist, 4) if math.isfinite(min_dist) else None,
        "obstacle_contacts": contacts,
        "spec_satisfied": spec_ok and vertex + swaps + close == 0 and contacts == 0,
        "missing_goals": missing,
        "violations": violations,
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
        "robots": robots,
        "utilization": log.utilization,
        "events": log.events,
        "assignments": log.assignments,
        "operator_log": log.operator_log,
        "result": result,
        "obstacles": obstacles_json(obstacles_of(sc.workspace)),
        "scenario_data": dict(sc.raw),
    }
