"""A mission's state as plain JSON data, and back (save and resume, rewind).

:func:`state_data` writes every record of a :class:`~.state.MissionState` and its log;
:func:`state_from_data` rebuilds them around a scenario. Floats go through JSON exactly
(Python writes the shortest text that reads back to the same float), so a resumed
mission continues exactly as the original would have. Caches (maps, grid systems, goal
distances) are not saved: they are rebuilt on demand, with the same values.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hri_formal.mission.human import HumanPath
from hri_formal.mission.kinematics import LqrLaw
from hri_formal.mission.log import MissionLog, RobotLog
from hri_formal.mission.messages import OperatorRequest
from hri_formal.mission.operator import Operator
from hri_formal.mission.sensing import Obstacle
from hri_formal.mission.state import (
    Counters,
    GoalState,
    HumanChannel,
    Knowledge,
    MissionState,
    Motion,
    Pending,
    PlanState,
    RobotState,
    TaskState,
)
from hri_formal.mission.tasks import task_parts
from hri_formal.mission.trust import TrustModel, TrustState
from hri_formal.scenario.model import Goal, Scenario

__all__ = ["state_data", "state_from_data"]

_LOG_FIELDS = ("cells", "trajectory", "trust", "goals_reached", "propositions", "modes")


def _cell(value: Any) -> tuple[int, int]:
    return (int(value[0]), int(value[1]))


def _goals_by_prop(sc: Scenario) -> dict[str, Goal]:
    goals = [*sc.goals, *sc.final_goals]
    for r in sc.robots:
        goals += [*r.goals, *r.final_goals]
    for gs in (sc.assignment or {}).values():
        goals += list(gs)
    return {g.prop: g for g in goals}


def _robot_data(rb: RobotState) -> dict[str, Any]:
    mo, ps = rb.motion, rb.plan
    human = None
    if mo.human is not None:
        human = {
            "points": [list(p) for p in mo.human.points],
            "length": mo.human.length,
            "clearance": mo.human.clearance,
            "cells": [list(c) for c in mo.human.cells],
        }
    return {
        "motion": {
            "pos": [float(mo.pos[0]), float(mo.pos[1])],
            "cell": list(mo.cell),
            "mode": mo.mode,
            "human": human,
            "human_s": mo.human_s,
            "return_cell": list(mo.return_cell) if mo.return_cell is not None else None,
            "return_s": mo.return_s,
        },
        "plan": {
            "cells": [list(c) for c in ps.cells],
            "needs_plan": ps.needs_plan,
            "no_plan_reason": ps.no_plan_reason,
            "around_others": ps.around_others,
            "retry_at": ps.retry_at,
            "group": sorted(ps.group),
            "loop": [list(c) for c in ps.loop],
            "loop_left": ps.loop_left,
            "loop_since": ps.loop_since,
            "parked": ps.parked,
        },
        "task": None
        if rb.task is None
        else {
            "formula": str(rb.task.formula),
            "states": sorted(rb.task.states),
            "read": rb.task.read,
            "loops": rb.task.loops,
        },
        "goals": {
            "team_goals": [g.prop for g in rb.goals.team_goals],
            "team_finals": [g.prop for g in rb.goals.team_finals],
            "given_up": sorted(rb.goals.given_up),
        },
        "known": sorted(rb.knowledge.known),
        "tried": sorted(
            [prop, list(cell), sorted(seen), clearance]
            for prop, cell, seen, clearance in rb.human.tried
        ),
        "counters": vars(rb.counters).copy(),
    }


def _robot_from(
    spec: Any, d: dict[str, Any], goals: dict[str, Goal], sc: Scenario
) -> RobotState:
    mo, ps = d["motion"], d["plan"]
    h = mo["human"]
    human = (
        HumanPath(
            tuple((float(x), float(y)) for x, y in h["points"]),
            float(h["length"]),
            float(h["clearance"]),
            tuple(_cell(c) for c in h["cells"]),
        )
        if h is not None
        else None
    )
    return RobotState(
        spec=spec,
        motion=Motion(
            pos=np.array(mo["pos"], dtype=float),
            cell=_cell(mo["cell"]),
            mode=mo["mode"],
            human=human,
            human_s=float(mo["human_s"]),
            return_cell=_cell(mo["return_cell"]) if mo["return_cell"] is not None else None,
            return_s=float(mo["return_s"]),
        ),
        plan=PlanState(
            cells=[_cell(c) for c in ps["cells"]],
            needs_plan=ps["needs_plan"],
            no_plan_reason=ps["no_plan_reason"],
            around_others=ps["around_others"],
            retry_at=ps["retry_at"],
            group=frozenset(ps["group"]),
            loop=[_cell(c) for c in ps.get("loop", [])],  # absent from snapshots before tasks
            loop_left=ps.get("loop_left"),
            loop_since=ps.get("loop_since"),
            parked=ps.get("parked", False),
        ),
        task=None
        if d.get("task") is None
        else TaskState(
            task_parts(sc, spec)[1],
            frozenset(d["task"]["states"]),
            int(d["task"]["read"]),
            int(d["task"]["loops"]),
        ),
        goals=GoalState(
            team_goals=[goals[p] for p in d["goals"]["team_goals"]],
            team_finals=[goals[p] for p in d["goals"]["team_finals"]],
            given_up=set(d["goals"]["given_up"]),
        ),
        knowledge=Knowledge(set(d["known"])),
        human=HumanChannel({(t[0], _cell(t[1]), frozenset(t[2]), t[3]) for t in d["tried"]}),
        counters=Counters(**d["counters"]),
    )


def state_data(m: MissionState) -> dict[str, Any]:
    """Return the state of a mission (without its scenario) as plain JSON data."""
    log = m.log
    return {
        "seed": m.seed,
        "timeout": m.timeout,
        "gamma": m.gamma,
        "operator_with": m.operator_with,
        "reached": dict(m.reached),
        "step": m.step,
        "k": m.k,
        "faulted": list(m.faulted),
        "next_request": m.next_request,
        "pending": [
            {"request": m.pending[i].request.to_json(), "note": m.pending[i].note}
            for i in sorted(m.pending)
        ],
        "trust": {rid: vars(s).copy() for rid, s in m.trust.states.items()},
        "robots": {rid: _robot_data(m.robots[rid]) for rid in m.order},
        "log": {
            "steps": log.steps,
            "decisions": log.decisions,
            "robots": {
                rid: {f: getattr(rl, f) for f in _LOG_FIELDS} for rid, rl in log.robots.items()
            },
            "events": log.events,
            "assignments": log.assignments,
            "utilization": log.utilization,
            "operator_log": log.operator_log,
            "finished": log.finished,
            "done_reason": log.done_reason,
            "seconds": log.seconds,
            "seed": log.seed,
        },
    }


def state_from_data(
    data: dict[str, Any],
    scenario: Scenario,
    operator: Operator,
    truth: tuple[Obstacle, ...],
    law: LqrLaw,
) -> MissionState:
    """Rebuild a :class:`MissionState` from :func:`state_data`'s data.

    Raises
    ------
    KeyError, ValueError, TypeError
        When the data is not such a state.
    """
    goals = _goals_by_prop(scenario)
    specs = {r.id: r for r in scenario.robots}
    if list(data["robots"]) != list(specs):
        raise ValueError(
            f"the snapshot's robots {list(data['robots'])} are not the scenario's {list(specs)}"
        )
    robots = {rid: _robot_from(specs[rid], d, goals, scenario) for rid, d in data["robots"].items()}
    trust = TrustModel(scenario.trust, {r.id: r.initial_trust for r in scenario.robots})
    for rid, s in data["trust"].items():
        trust.states[rid] = TrustState(**s)
    ld = data["log"]
    log = MissionLog(
        scenario,
        steps=ld["steps"],
        decisions=ld["decisions"],
        robots={rid: RobotLog(**d) for rid, d in ld["robots"].items()},
        events=ld["events"],
        assignments=ld["assignments"],
        utilization=ld["utilization"],
        operator_log=ld["operator_log"],
        finished=ld["finished"],
        done_reason=ld.get("done_reason"),
        seconds=ld["seconds"],
        seed=ld["seed"],
    )
    m = MissionState(
        scenario=scenario,
        seed=data["seed"],
        timeout=data["timeout"],
        operator=operator,
        robots=robots,
        trust=trust,
        log=log,
        truth=truth,
        law=law,
        gamma=data["gamma"],
        operator_with=data["operator_with"],
        reached=dict(data["reached"]),
        step=data["step"],
        k=data["k"],
        faulted=list(data["faulted"]),
        next_request=data["next_request"],
    )
    for p in data["pending"]:
        req = OperatorRequest.from_json(p["request"])
        m.pending[req.id] = Pending(req, dict(p["note"]))
    return m
