"""JSON documents of results (``plan.json``), kept apart from the algorithms."""

from __future__ import annotations

from collections.abc import Hashable
from typing import Any

from hri_formal.planning.team import TeamPlan

__all__ = ["state_json", "team_plan_json"]


def state_json(state: Hashable) -> Any:
    """Return a state as JSON: ``[x, y]`` for a cell."""
    return list(state) if isinstance(state, tuple) else state


def team_plan_json(result: TeamPlan) -> dict[str, Any]:
    """Return the ``plan.json`` document of a team plan.

    Keys: ``scenario``, ``status`` (``planned``, ``no_plan``, ``timeout`` or ``error``),
    ``assignment`` (robot id to team goals), and per robot ``path``, ``loop_start``,
    ``moves`` (the same as ``prefix_moves``), ``prefix_moves``, ``loop_moves`` (including
    the move back to the loop's first state), ``cost`` (``prefix_moves + loop_weight *
    loop_moves``), ``loop_weight``, ``engine``, ``seconds``, ``smv`` (file name), ``spec``,
    ``status`` and, when there is no plan, ``reason``.
    """
    sc = result.scenario
    robots: dict[str, Any] = {}
    for rid, o in result.outcomes.items():
        entry: dict[str, Any] = {"status": o.status, "spec": str(o.spec)}
        if o.model is not None:
            entry["smv"] = f"{rid}.smv"
        robot = sc.robot(rid)
        entry["start"] = list(robot.start)
        if o.plan is not None:
            entry.update(
                path=[state_json(s) for s in o.plan.path],
                loop_start=o.plan.loop_start,
                moves=o.plan.moves,
                prefix_moves=o.plan.prefix_moves,
                loop_moves=o.plan.loop_moves,
                cost=o.plan.cost,
                loop_weight=o.plan.weight,
                engine=o.plan.engine,
                seconds=round(o.plan.seconds, 4),
            )
        else:
            entry["reason"] = o.error
            if o.model is not None:
                entry["engine"] = o.model.encoding
        robots[rid] = entry
    doc: dict[str, Any] = {
        "scenario": sc.name,
        "status": result.status,
        "assignment": {rid: [g.to_json() for g in gs] for rid, gs in result.assignment.items()},
        "robots": robots,
    }
    if result.status != "planned":
        doc["reason"] = "; ".join(
            f"{rid}: {o.error}" for rid, o in result.outcomes.items() if o.error
        )
    return doc
