"""Random team missions: grids, unknown cell and polygon obstacles, gaps, reachable goals.

:func:`random_mission` draws the data of a mission scenario (as a YAML file would hold
it) from a seed, for property tests and benchmarks of the mission loop: a grid of
``cols`` x ``rows`` cells (12-32 a side and 2-8 robots by default, the held-out missions
of issue 10), some cells and small polygons blocked, and walls with a narrow gap
through their middle cell (two polygons 0.3 cells apart, which the grid over-approximates
as a ``risky`` obstacle cell: the operator may plan a trusted robot through it), all
unknown to the robots. The robots start, and the team goals lie, on distinct free cells of
one 4-connected part of the free space, so every goal is reachable by every robot on the
grid alone (no path needs a gap) and no two robots share a cell; with ``final_goals`` each
of that many robots gets its own final goal, a cell distinct from every other goal and
start. Initial trusts are drawn around the operator's consent threshold, so that some
robots are handed human paths.
"""

from __future__ import annotations

from collections import deque
from typing import Any

import numpy as np
from shapely.geometry import Polygon

from hri_formal.core.workspace import Cell, Workspace
from hri_formal.scenario.load import scenario_from_dict
from hri_formal.scenario.model import Scenario

__all__ = ["random_mission", "random_scenario", "free_component"]


def free_component(ws: Workspace) -> list[Cell]:
    """Return the largest 4-connected set of free cells of ``ws`` (sorted)."""
    free = set(ws.free_cells)
    best: set[Cell] = set()
    while free:
        start = min(free)
        seen = {start}
        queue = deque([start])
        while queue:
            x, y = queue.popleft()
            for n in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
                if n in free and n not in seen:
                    seen.add(n)
                    queue.append(n)
        free -= seen
        if len(seen) > len(best):
            best = seen
    return sorted(best)


SIZE = (12, 32)
"""Least and most cells along a side, by default."""

ROBOTS = (2, 8)
"""Least and most robots, by default."""

GAP = 0.3
"""Width of a wall's gap, a fraction of the cell (the operator's clearance fits through)."""


def _gap_wall(
    rng: np.random.Generator, cols: int, rows: int
) -> tuple[list[Cell], list[list[list[float]]]]:
    """Return a wall with a gap: its blocked cells and the two polygons of its gap cell.

    The wall runs along x or y through a random cell, one to three cells on each side of
    it (clipped to the grid); its middle cell holds two polygons :data:`GAP` apart.
    """
    x = int(rng.integers(1, cols - 1))
    y = int(rng.integers(1, rows - 1))
    left, right = (int(v) for v in rng.integers(1, 4, 2))
    half = (1.0 - GAP) / 2
    if rng.random() < 0.5:  # a wall along x, its gap open along y
        ends = [(x + d, y) for d in range(-left, right + 1) if d and 0 <= x + d < cols]
        polys = [
            [[x, y + 0.1], [x + half, y + 0.1], [x + half, y + 0.9], [x, y + 0.9]],
            [[x + 1 - half, y + 0.1], [x + 1, y + 0.1], [x + 1, y + 0.9], [x + 1 - half, y + 0.9]],
        ]
    else:
        ends = [(x, y + d) for d in range(-left, right + 1) if d and 0 <= y + d < rows]
        polys = [
            [[x + 0.1, y], [x + 0.9, y], [x + 0.9, y + half], [x + 0.1, y + half]],
            [[x + 0.1, y + 1 - half], [x + 0.9, y + 1 - half], [x + 0.9, y + 1], [x + 0.1, y + 1]],
        ]
    return ends, [[[float(a), float(b)] for a, b in poly] for poly in polys]


def random_mission(
    seed: int,
    size: tuple[int, int] = SIZE,
    robots: tuple[int, int] = ROBOTS,
    density: float = 0.12,
    polygons: int = 2,
    gaps: int = 3,
    final_goals: int = 0,
) -> dict[str, Any]:
    """Return the data of a random team mission.

    Parameters
    ----------
    seed : int
        Seeds every choice (and the mission's ``seed``).
    size : (int, int)
        Least and most cells along a side.
    robots : (int, int)
        Least and most robots.
    density : float
        Fraction of cells blocked outright.
    polygons : int
        Most small polygon obstacles (inside one cell, leaving part of it free).
    gaps : int
        Most walls with a gap (one to three blocked cells on each side of a cell that holds
        two polygons :data:`GAP` apart).
    final_goals : int
        Robots (at most all) that get a final goal of their own.

    Returns
    -------
    dict
        Scenario data (:func:`hri_formal.scenario.load.scenario_from_dict`); the robots,
        goals and final goals lie on distinct cells of one connected part of the free
        space.

    Raises
    ------
    ValueError
        When the ranges are empty, or the free space has too few cells for the robots and
        their goals (never with the defaults).
    """
    if not (1 <= size[0] <= size[1] and 1 <= robots[0] <= robots[1]):
        raise ValueError(f"empty range: size {size}, robots {robots}")
    rng = np.random.default_rng(seed)
    cols, rows = (int(v) for v in rng.integers(size[0], size[1] + 1, 2))
    k = int(rng.integers(robots[0], robots[1] + 1))
    cells = [(x, y) for x in range(cols) for y in range(rows)]
    blocked = [cells[i] for i in rng.choice(len(cells), int(density * len(cells)), replace=False)]
    walls: list[list[list[float]]] = []
    if cols >= 3 and rows >= 3:
        for _ in range(int(rng.integers(0, gaps + 1))):
            ends, polys = _gap_wall(rng, cols, rows)
            blocked += [c for c in ends if c not in blocked]
            walls += polys
    obstacles: list[Any] = [list(c) for c in blocked]
    obstacles += [{"polygon": poly} for poly in walls]
    for _ in range(int(rng.integers(0, polygons + 1))):
        x, y = cells[int(rng.integers(len(cells)))]
        w, h = (float(v) for v in rng.uniform(0.2, 0.5, 2))
        x0, y0 = x + float(rng.uniform(0.05, 0.95 - w)), y + float(rng.uniform(0.05, 0.95 - h))
        obstacles.append({"polygon": [[x0, y0], [x0 + w, y0], [x0 + w, y0 + h], [x0, y0 + h]]})
    data: dict[str, Any] = {
        "name": f"random-{seed}",
        "workspace": {"cols": cols, "rows": rows, "obstacles": obstacles},
    }
    ws = Workspace(
        cols,
        rows,
        obstacle_cells=frozenset(blocked),
        obstacle_polygons=tuple(Polygon(o["polygon"]) for o in obstacles if isinstance(o, dict)),
    )
    component = free_component(ws)
    n_final = min(final_goals, k)
    n_goals = min(k + int(rng.integers(0, k + 1)), len(component) - k - n_final)
    if n_goals < 1:
        raise ValueError(
            f"random mission {seed}: {len(component)} connected free cells are too few for "
            f"{k} robots, {n_final} final goals and a goal"
        )
    picks = rng.choice(len(component), k + n_final + n_goals, replace=False)
    chosen = [component[int(i)] for i in picks]
    trusts = rng.uniform(0.45, 0.85, k)
    data["robots"] = [
        {"id": f"r{i + 1}", "start": list(c), "initial_trust": round(float(trusts[i]), 3)}
        for i, c in enumerate(chosen[:k])
    ]
    for i, c in enumerate(chosen[k : k + n_final]):
        data["robots"][i]["final_goals"] = [list(c)]
    data["goals"] = [list(c) for c in chosen[k + n_final :]]
    data["operator"] = {"clearance": 0.12, "release_distance": 0.05}
    data["seed"] = int(seed)
    data["max_steps"] = 10 * mission_bound(len(component), k, n_goals + n_final)
    return data


def mission_bound(free: int, robots: int, goals: int) -> int:
    """Return the decision steps a random mission is given: a bound from its map.

    Every goal is within ``free`` moves of any robot; the robots may wait for each other
    and the supervisor, so each goal is given ``free`` moves plus ``4 * robots`` waits, and
    the whole team ``2 * free`` moves to begin with.
    """
    return 2 * free + goals * (free + 4 * robots)


def random_scenario(seed: int, **kwargs: Any) -> Scenario:
    """Return :func:`random_mission`'s data loaded as a :class:`Scenario`."""
    return scenario_from_dict(random_mission(seed, **kwargs), f"<random mission {seed}>")
