"""JSON documents of results (``plan.json``), kept apart from the algorithms."""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from typing import Any

from hri_formal.planning.team import TeamPlan

__all__ = ["state_json", "team_plan_json", "cell_changes", "moves_text"]


def state_json(state: Hashable) -> Any:
    """Return a state as JSON: ``[x, y]`` for a cell."""
    return list(state) if isinstance(state, tuple) else state


def cell_changes(path: Sequence[Any], loop_start: int) -> int:
    """Return the moves of a lasso's loop that change the state (0 when it stays put).

    The loop is ``path[loop_start:]`` followed by ``path[loop_start]`` again.

    Examples
    --------
    >>> cell_changes([(0, 0), (1, 0), (1, 1), (0, 1)], 0)
    4
    >>> cell_changes([(0, 0), (1, 0)], 1)
    0
    """
    cycle = list(path[loop_start:])
    return sum(1 for a, b in zip(cycle, cycle[1:] + cycle[:1], strict=True) if a != b)


def moves_text(entry: Mapping[str, Any]) -> str:
    """Return a robot's moves as a user reads them, from its ``plan.json`` entry.

    ``"prefix 7 + loop 28 moves"`` for a plan that goes round a loop for ever, ``"9 moves"``
    for one that stays put at its end (a loop of one state).
    """
    prefix, loop = entry["prefix_moves"], entry["loop_moves"]
    if len(entry["path"]) - entry["loop_start"] == 1:
        return f"{prefix} move{'s' * (prefix != 1)}"
    return f"prefix {prefix} + loop {loop} move{'s' * (loop != 1)}"


def team_plan_json(result: TeamPlan) -> dict[str, Any]:
    """Return the ``plan.json`` document of a team plan.

    Keys: ``scenario``, ``status`` (``planned``, ``no_plan``, ``timeout`` or ``error``),
    ``assignment`` (robot id to team goals), and per robot ``path``, ``loop_start``,
    ``moves`` (the moves before the loop, as ``prefix_moves``), ``loop_moves`` (the moves of
    the loop, including the one back to its first state: 1 for a plan that stays put at its
    end), ``cost`` (``prefix_moves + loop_weight * loop_moves``), ``loop_weight``,
    ``engine``, ``seconds``, ``smv`` (file name), ``spec``, ``status`` and, when there is no
    plan, ``reason``; ``scenario_data``, the scenario as read from its file, so the figures
    can be drawn again from ``plan.json`` alone.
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
        "scenario_data": dict(sc.raw),
    }
    if result.status != "planned":
        doc["reason"] = "; ".join(
            f"{rid}: {o.error}" for rid, o in result.outcomes.items() if o.error
        )
    return doc
