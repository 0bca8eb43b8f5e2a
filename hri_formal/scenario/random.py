"""Random team missions: small grids, unknown cell and polygon obstacles, reachable goals.

:func:`random_mission` draws the data of a mission scenario (as a YAML file would hold
it) from a seed, for property tests and benchmarks of the mission loop: a grid of
``cols`` x ``rows`` cells, some cells and small polygons blocked (unknown to the robots),
robots and team goals on free cells of one connected part of the free space, so that every
goal is reachable by every robot.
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


def random_mission(
    seed: int,
    size: tuple[int, int] = (6, 16),
    robots: tuple[int, int] = (2, 5),
    density: float = 0.12,
    polygons: int = 2,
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

    Returns
    -------
    dict
        Scenario data (:func:`hri_formal.scenario.load.scenario_from_dict`); the robots and
        goals lie in one connected part of the free space.
    """
    rng = np.random.default_rng(seed)
    cols, rows = (int(v) for v in rng.integers(size[0], size[1] + 1, 2))
    k = int(rng.integers(robots[0], robots[1] + 1))
    cells = [(x, y) for x in range(cols) for y in range(rows)]
    blocked = [cells[i] for i in rng.choice(len(cells), int(density * len(cells)), replace=False)]
    obstacles: list[Any] = [list(c) for c in blocked]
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
    n_goals = min(k + int(rng.integers(0, k + 1)), len(component) - k)
    picks = rng.choice(len(component), k + n_goals, replace=False)
    chosen = [component[int(i)] for i in picks]
    data["robots"] = [{"id": f"r{i + 1}", "start": list(c)} for i, c in enumerate(chosen[:k])]
    data["goals"] = [list(c) for c in chosen[k:]]
    data["seed"] = int(seed)
    data["max_steps"] = 10 * mission_bound(len(component), k, n_goals)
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
