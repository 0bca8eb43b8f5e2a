"""Moving AI multi-agent path-finding benchmarks (Sturtevant et al., SoCS 2019) as scenarios.

``.map`` files: four header lines (``type octile``, ``height H``, ``width W``, ``map``),
then ``H`` rows of ``W`` characters, row 0 at the TOP; ``.`` (and ``G``, ``S``) are free,
``@``, ``T``, ``O``, ``W`` blocked. ``.scen`` files: ``version 1``, then one agent per
line, tab separated: bucket, map, width, height, start x, start y, goal x, goal y,
optimal length. Our cells count rows from the BOTTOM, so a map row ``r`` becomes
``y = H - 1 - r``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hri_formal.core.files import read_text
from hri_formal.core.messages import excerpt
from hri_formal.core.workspace import Cell
from hri_formal.errors import ScenarioError
from hri_formal.scenario.schema import MAX_SIDE

__all__ = [
    "MovingAiMap",
    "Agent",
    "read_map",
    "read_scen",
    "scenario_data",
    "octile_distances",
    "random_scen",
]

_FREE = frozenset(".GS")

Progress = Callable[[str, int, int], None]
"""Called as ``progress(what, done, total)`` while a benchmark is read: ``map rows``,
``scenario lines``, ``agents``."""

_REPORTS = 100
"""About how many progress calls a stage makes, whatever its size."""


def _every(total: int) -> int:
    return max(1, total // _REPORTS)


@dataclass(frozen=True)
class MovingAiMap:
    """A benchmark map, in our coordinates.

    Attributes
    ----------
    name : str
    width, height : int
    blocked : frozenset of Cell
    """

    name: str
    width: int
    height: int
    blocked: frozenset[Cell]


@dataclass(frozen=True)
class Agent:
    """One line of a ``.scen`` file, in our coordinates."""

    start: Cell
    goal: Cell
    optimal_length: float
    line: int = 0


def read_map(path: str | Path, progress: Progress | None = None) -> MovingAiMap:
    """Read a ``.map`` file.

    ``progress``, when given, is called with ``("map rows", done, height)`` as the rows
    are read (about a hundred times, and at the last row).

    Raises
    ------
    ScenarioError
        When the file cannot be read or is not in the format.
    """
    src = str(path)
    lines = read_text(path, "map", encoding="ascii").splitlines()
    header: dict[str, str] = {}
    i = 0
    while i < len(lines) and lines[i].strip() != "map":
        parts = lines[i].split()
        if len(parts) == 2:
            header[parts[0]] = parts[1]
        i += 1
    try:
        height, width = int(header["height"]), int(header["width"])
    except (KeyError, ValueError):
        raise ScenarioError("missing or bad 'height' / 'width' header lines", src) from None
    if width < 1 or height < 1:
        raise ScenarioError(
            f"the map is {width} x {height} cells (header lines 'width', 'height'): a map "
            "needs at least one cell",
            src,
        )
    if width > MAX_SIDE or height > MAX_SIDE:
        raise ScenarioError(
            f"the map is {width} x {height} cells: at most {MAX_SIDE} cells a side are "
            "supported (the scenario limit)",
            src,
        )
    rows = lines[i + 1 : i + 1 + height]
    if i >= len(lines) or len(rows) != height:
        raise ScenarioError(f"expected {height} map rows after the 'map' line", src)
    blocked = set()
    every = _every(height)
    for r, row in enumerate(rows):
        if progress is not None and (r % every == 0 or r == height - 1):
            progress("map rows", r + 1, height)
        if len(row) < width:
            raise ScenarioError(
                f"line {i + 2 + r}: map row {r} has {len(row)} characters, expected {width}", src
            )
        for x, ch in enumerate(row[:width]):
            if ch not in _FREE:
                blocked.add((x, height - 1 - r))
    return MovingAiMap(Path(path).stem, width, height, frozenset(blocked))


def read_scen(path: str | Path, height: int, progress: Progress | None = None) -> list[Agent]:
    """Read a ``.scen`` file for a map of ``height`` rows.

    ``progress``, when given, is called with ``("scenario lines", done, lines)``.

    Raises
    ------
    ScenarioError
        When a line is not in the format.
    """
    src = str(path)
    lines = read_text(path, "scenario", encoding="ascii").splitlines()
    agents = []
    every = _every(len(lines))
    for n, line in enumerate(lines, start=1):
        if progress is not None and (n % every == 0 or n == len(lines)):
            progress("scenario lines", n, len(lines))
        if not line.strip() or line.startswith("version"):
            continue
        parts = line.split("\t")
        if len(parts) < 9:
            raise ScenarioError(f"line {n}: expected 9 tab-separated fields, got {len(parts)}", src)
        try:
            sx, sy, gx, gy = (int(v) for v in parts[4:8])
            opt = float(parts[8])
        except ValueError:
            raise ScenarioError(
                f"line {n}: bad number in {excerpt(chr(9).join(parts[4:9]), 60)}", src
            ) from None
        if not math.isfinite(opt) or opt < 0:
            raise ScenarioError(f"line {n}: bad optimal length {parts[8].strip()!r}", src)
        agents.append(Agent((sx, height - 1 - sy), (gx, height - 1 - gy), opt, n))
    return agents


def scenario_data(
    map_path: str | Path,
    scen_path: str | Path,
    agents: int,
    comm_range: float | None = None,
    progress: Progress | None = None,
) -> dict[str, Any]:
    """Return scenario data (for YAML) of the first ``agents`` agents of a benchmark.

    Each agent is a robot whose goal is its final goal (it stays once there), every
    obstacle known: a plain multi-agent path-finding problem for ``hri run``.

    Parameters
    ----------
    map_path, scen_path : path
        The ``.map`` and ``.scen`` files.
    agents : int
        How many of the scenario's agents, from the first.
    comm_range : float, optional
        Every robot's communication range in metres (cells). By default the map's
        diagonal: every robot hears every other, as path-finding assumes (plans are known
        to all). Smaller ranges make it a decentralized problem.
    progress : callable, optional
        ``progress(what, done, total)``: ``map rows`` and ``scenario lines`` as they are
        read, then ``agents`` as each chosen agent is checked.
    """
    m = read_map(map_path, progress)
    scen = read_scen(scen_path, m.height, progress)
    if agents < 1:
        raise ScenarioError("--agents must be at least 1", str(scen_path))
    if agents > len(scen):
        raise ScenarioError(f"the file has only {len(scen)} agents, {agents} asked", str(scen_path))
    chosen = scen[:agents]
    if comm_range is None:
        comm_range = float(math.ceil(math.hypot(m.width, m.height)))
    if not math.isfinite(comm_range) or comm_range < 2:
        raise ScenarioError(f"--comm-range must be a number of at least 2 cells, got {comm_range}")
    src = str(scen_path)
    starts: dict[Cell, int] = {}
    goals: dict[Cell, int] = {}
    every = _every(len(chosen))
    for k, a in enumerate(chosen):
        if progress is not None and (k % every == 0 or k == len(chosen) - 1):
            progress("agents", k + 1, len(chosen))
        for what, c in (("start", a.start), ("goal", a.goal)):
            where = f"line {a.line}: agent {k + 1}"
            if not (0 <= c[0] < m.width and 0 <= c[1] < m.height):
                raise ScenarioError(
                    f"{where}: {what} {list(c)} is off the {m.width} x {m.height} map "
                    f"{Path(map_path).name}",
                    src,
                )
            if c in m.blocked:
                raise ScenarioError(
                    f"{where}: {what} {list(c)} is a blocked cell of {Path(map_path).name}", src
                )
        for what, c, seen in (("start", a.start, starts), ("goal", a.goal, goals)):
            if c in seen:
                j = seen[c]
                why = (
                    "two robots cannot start in one cell"
                    if what == "start"
                    else "both must end there for good, so the mission could never succeed"
                )
                raise ScenarioError(
                    f"line {a.line}: agents {j + 1} (line {chosen[j].line}) and {k + 1} share "
                    f"the {what} {list(c)}: {why}",
                    src,
                )
            seen[c] = k
    return {
        "name": f"{Path(scen_path).stem}-k{agents}",
        "description": f"Moving AI benchmark {Path(map_path).name} / {Path(scen_path).name}, "
        f"first {agents} agents (rows flipped to a bottom-left origin).",
        "obstacles_known": True,
        "workspace": {
            "cols": m.width,
            "rows": m.height,
            "obstacles": [list(c) for c in sorted(m.blocked, key=lambda c: (c[1], c[0]))],
        },
        "robots": [
            {
                "id": f"a{k + 1}",
                "start": list(a.start),
                "final_goals": [list(a.goal)],
                "comm_range": comm_range,
            }
            for k, a in enumerate(chosen)
        ],
        "max_steps": 20000,
    }


def octile_distances(m: MovingAiMap, sources: Sequence[Cell]) -> list[dict[Cell, float]]:
    """Return, for each source, the octile distance to every cell reachable from it.

    The Moving AI convention of a ``.scen`` file's optimal length: 8-connected moves, a
    diagonal costing :math:`\\sqrt 2`, and no diagonal past a blocked cell (both side
    neighbours of a diagonal move must be free). Dijkstra's algorithm of
    :func:`scipy.sparse.csgraph.dijkstra`.
    """
    import numpy as np
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    w, h = m.width, m.height

    def free(x: int, y: int) -> bool:
        return 0 <= x < w and 0 <= y < h and (x, y) not in m.blocked

    rows, cols, costs = [], [], []
    diag = math.sqrt(2.0)
    for x in range(w):
        for y in range(h):
            if not free(x, y):
                continue
            for dx in (-1, 0, 1):
                for dy in (-1, 0, 1):
                    if (dx or dy) and free(x + dx, y + dy):
                        if dx and dy and not (free(x + dx, y) and free(x, y + dy)):
                            continue
                        rows.append(y * w + x)
                        cols.append((y + dy) * w + x + dx)
                        costs.append(diag if dx and dy else 1.0)
    graph = coo_matrix((costs, (rows, cols)), shape=(w * h, w * h)).tocsr()
    table = dijkstra(graph, indices=[c[1] * w + c[0] for c in sources])
    table = np.atleast_2d(table)
    out = []
    for row in table:
        reach = np.flatnonzero(np.isfinite(row))
        out.append({(int(i % w), int(i // w)): float(row[i]) for i in reach})
    return out


def random_scen(m: MovingAiMap, agents: int, seed: int, map_file: str | None = None) -> str:
    """Return the text of a random ``.scen`` file for ``m``, after the Moving AI conventions.

    The benchmark set's ``-random-N`` files: agents with distinct starts and distinct
    goals drawn at random among the free cells, each goal reachable from its start; per
    line the bucket (``floor(optimal length / 4)``), the map's file name, its width and
    height, start and goal in map coordinates (row 0 at the top) and the octile optimal
    length (:func:`octile_distances`) with 8 decimals. Starts and goals are drawn from the
    largest connected region of the map (4-connected, so every goal is reachable by the
    4-connected robots too), with :class:`random.Random` seeded by ``seed``.

    Parameters
    ----------
    m : MovingAiMap
    agents : int
        Number of lines, at most half the cells of the largest region.
    seed : int
    map_file : str, optional
        The map's file name in the lines (default ``m.name + ".map"``).

    Raises
    ------
    ValueError
        When the map has too few free cells for ``agents`` agents.
    """
    import random

    free = {
        (x, y)
        for x in range(m.width)
        for y in range(m.height)
        if (x, y) not in m.blocked
    }
    regions: list[list[Cell]] = []
    seen: set[Cell] = set()
    for c in sorted(free):
        if c in seen:
            continue
        region, todo = [], [c]
        seen.add(c)
        while todo:
            x, y = todo.pop()
            region.append((x, y))
            for n in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
                if n in free and n not in seen:
                    seen.add(n)
                    todo.append(n)
        regions.append(sorted(region))
    big = max(regions, key=len) if regions else []
    if agents < 1 or 2 * agents > len(big):
        raise ValueError(
            f"{m.name}: {agents} agents need {2 * agents} free cells in one region, "
            f"the largest has {len(big)}"
        )
    rng = random.Random(seed)
    starts = rng.sample(big, agents)
    goals = rng.sample(big, agents)
    name = map_file or f"{m.name}.map"
    dist = dict(zip(starts, octile_distances(m, starts), strict=True))
    lines = ["version 1"]
    for s, g in zip(starts, goals, strict=True):
        opt = dist[s][g]
        lines.append(
            "\t".join(
                str(v)
                for v in (
                    int(opt // 4),
                    name,
                    m.width,
                    m.height,
                    s[0],
                    m.height - 1 - s[1],
                    g[0],
                    m.height - 1 - g[1],
                    f"{opt:.8f}",
                )
            )
        )
    return "\n".join(lines) + "\n"
