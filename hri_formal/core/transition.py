"""Labelled transition systems (Definition 1 of the thesis) over grid workspaces.

A transition system :math:`TS = (S, R, s_0, \\Pi, L)` is held as a networkx ``DiGraph``
whose nodes are the states ``S`` and whose edges are ``R``, an initial state, the atomic
propositions and the labelling function. The grid systems built here have one state per
cell and moves to the 4 (or 8) neighbouring cells plus staying put.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable, Container, Hashable, Iterable
from dataclasses import dataclass
from typing import cast

import networkx as nx

from hri_formal.core.workspace import Cell, Workspace

__all__ = [
    "GridInfo",
    "TransitionSystem",
    "grid_transition_system",
    "local_subsystem",
    "distances",
]

_MOVES4 = ((0, 0), (1, 0), (-1, 0), (0, 1), (0, -1))
_MOVES8 = _MOVES4 + ((1, 1), (1, -1), (-1, 1), (-1, -1))


@dataclass(frozen=True)
class GridInfo:
    """The rectangle of cells a grid transition system spans, and its moves.

    Attributes
    ----------
    x_min, x_max, y_min, y_max : int
        Inclusive bounds of the rectangle.
    connectivity : int
        4 or 8 (always with staying put).
    """

    x_min: int
    x_max: int
    y_min: int
    y_max: int
    connectivity: int = 4

    def cells(self) -> Iterable[Cell]:
        """Yield every cell of the rectangle."""
        for y in range(self.y_min, self.y_max + 1):
            for x in range(self.x_min, self.x_max + 1):
                yield (x, y)

    def contains(self, cell: Cell) -> bool:
        """Return True when ``cell`` lies in the rectangle."""
        return self.x_min <= cell[0] <= self.x_max and self.y_min <= cell[1] <= self.y_max

    @property
    def moves(self) -> tuple[tuple[int, int], ...]:
        """Displacements allowed in one step, staying put first."""
        return _MOVES8 if self.connectivity == 8 else _MOVES4

    def edge_count(self) -> int:
        """Return the number of transitions of the full grid over the rectangle."""
        w = self.x_max - self.x_min + 1
        h = self.y_max - self.y_min + 1
        count = w * h + 2 * (w - 1) * h + 2 * w * (h - 1)
        if self.connectivity == 8:
            count += 4 * (w - 1) * (h - 1)
        return count


#: is_full_grid answers per graph, with the graph's size when it was checked.
_FULL_GRID: weakref.WeakKeyDictionary[nx.DiGraph, tuple[tuple[object, int], bool]] = (
    weakref.WeakKeyDictionary()
)


@dataclass(frozen=True, eq=False)
class TransitionSystem:
    """A finite labelled transition system.

    Parameters
    ----------
    graph : networkx.DiGraph
        States as nodes, transitions as edges.
    initial : hashable
        The initial state :math:`s_0`.
    labeling : callable
        :math:`L`: maps a state to the frozenset of propositions true in it.
    propositions : frozenset of str
        :math:`\\Pi`, the propositions a specification may use.
    grid : GridInfo, optional
        Set when the system is the full grid over a rectangle (enables compact encodings).
    workspace : Workspace, optional
        The workspace the system was built from.
    """

    graph: nx.DiGraph
    initial: Hashable
    labeling: Callable[[Hashable], frozenset[str]]
    propositions: frozenset[str]
    grid: GridInfo | None = None
    workspace: Workspace | None = None

    def __post_init__(self) -> None:
        if self.initial not in self.graph:
            raise ValueError(f"initial state {self.initial!r} is not a state of the system")

    @property
    def states(self) -> list[Hashable]:
        """The states, in the graph's order."""
        return list(self.graph.nodes)

    def labels(self, state: Hashable) -> frozenset[str]:
        """Return :math:`L(s)`."""
        return self.labeling(state)

    def successors(self, state: Hashable) -> list[Hashable]:
        """Return the states reachable in one transition from ``state``."""
        return list(self.graph.successors(state))

    def with_initial(self, initial: Hashable) -> TransitionSystem:
        """Return the same system with another initial state."""
        return TransitionSystem(
            self.graph, initial, self.labeling, self.propositions, self.grid, self.workspace
        )

    def is_full_grid(self) -> bool:
        """Return True when the graph is exactly the grid of :attr:`grid` (checked, not assumed).

        The check walks every edge once per graph and grid; the answer is kept while the
        graph has the same number of nodes (systems share their graph with
        :meth:`with_initial`; a system's graph is not meant to change once built).
        """
        key = (self.grid, self.graph.number_of_nodes())
        cached = _FULL_GRID.get(self.graph)
        if cached is not None and cached[0] == key:
            return cached[1]
        answer = self._check_full_grid()
        _FULL_GRID[self.graph] = (key, answer)
        return answer

    def _check_full_grid(self) -> bool:
        g = self.grid
        if g is None:
            return False
        n_cells = (g.x_max - g.x_min + 1) * (g.y_max - g.y_min + 1)
        if self.graph.number_of_nodes() != n_cells:
            return False
        if self.graph.number_of_edges() != g.edge_count():
            return False
        diagonal = g.connectivity == 8
        for u, nbrs in self.graph.adj.items():
            if not g.contains(u):
                return False
            ux, uy = u
            for vx, vy in nbrs:
                dx, dy = vx - ux, vy - uy
                if dx < -1 or dx > 1 or dy < -1 or dy > 1 or (dx and dy and not diagonal):
                    return False
        return True


def _grid_graph(info: GridInfo) -> nx.DiGraph:
    graph = nx.DiGraph()
    graph.add_nodes_from(info.cells())
    for c in info.cells():
        for dx, dy in info.moves:
            n = (c[0] + dx, c[1] + dy)
            if info.contains(n):
                graph.add_edge(c, n)
    return graph


def grid_transition_system(
    workspace: Workspace, initial: Cell, connectivity: int = 4
) -> TransitionSystem:
    """Build the transition system of a workspace's grid.

    Every cell is a state, obstacle cells included (a specification such as
    ``G !obstacle`` keeps plans out of them); each state moves to its 4 or 8 neighbours on
    the grid and to itself.

    Parameters
    ----------
    workspace : Workspace
        The labelled grid.
    initial : Cell
        Initial cell :math:`s_0`.
    connectivity : {4, 8}
        Neighbourhood of a move.

    Returns
    -------
    TransitionSystem

    Raises
    ------
    ValueError
        If ``initial`` is off the grid or ``connectivity`` is not 4 or 8.
    """
    if connectivity not in (4, 8):
        raise ValueError(f"connectivity must be 4 or 8, got {connectivity}")
    if not workspace.contains(initial):
        raise ValueError(f"initial cell {list(initial)} is off the grid")
    info = GridInfo(0, workspace.cols - 1, 0, workspace.rows - 1, connectivity)
    return _from_grid(workspace, info, initial)


def _from_grid(workspace: Workspace, info: GridInfo, initial: Cell) -> TransitionSystem:
    props = {"obstacle", "risky", *workspace.regions}
    props.update(f"x{x}y{y}" for x, y in info.cells())
    return TransitionSystem(
        _grid_graph(info),
        (initial[0], initial[1]),
        cast(Callable[[Hashable], frozenset[str]], workspace.labels),
        frozenset(props),
        info,
        workspace,
    )


def local_subsystem(
    ts: TransitionSystem, cells: Iterable[Cell], margin: int = 2
) -> TransitionSystem:
    """Cut a grid transition system down to a rectangle around some cells.

    The rectangle is the bounding box of ``cells`` and the initial state, grown by
    ``margin`` cells on every side and clipped to the original grid (the thesis's local
    sub-space, which keeps models small).

    Parameters
    ----------
    ts : TransitionSystem
        A grid system (``ts.grid`` set).
    cells : iterable of Cell
        Cells that must be inside, e.g. the goals and known obstacles near the robot.
    margin : int
        Extra cells on every side.

    Returns
    -------
    TransitionSystem
        The sub-system, with the same initial state and labelling (``ts`` itself when the
        rectangle covers the whole grid).
    """
    if ts.grid is None or ts.workspace is None:
        raise ValueError("local_subsystem needs a grid transition system")
    if margin < 0:
        raise ValueError(f"margin must be >= 0, got {margin}")
    pts: list[Cell] = [cast(Cell, ts.initial), *[(c[0], c[1]) for c in cells]]
    for p in pts:
        if not ts.grid.contains(p):
            raise ValueError(f"cell {list(p)} is outside the transition system")
    g = ts.grid
    info = GridInfo(
        max(g.x_min, min(p[0] for p in pts) - margin),
        min(g.x_max, max(p[0] for p in pts) + margin),
        max(g.y_min, min(p[1] for p in pts) - margin),
        min(g.y_max, max(p[1] for p in pts) + margin),
        g.connectivity,
    )
    if info == g:  # the rectangle is the whole grid: nothing to cut
        return ts
    return _from_grid(ts.workspace, info, cast(Cell, ts.initial))


def distances(
    ts: TransitionSystem, sources: Iterable[Hashable], within: Container[Hashable]
) -> dict[Hashable, int]:
    """Return the fewest moves from the nearest source to every state reachable in ``within``.

    A breadth-first search along the transitions of ``ts`` that never leaves ``within``
    (sources outside it are ignored). On a grid, moves are reversible, so searching from a
    goal gives every state's distance to it.

    Parameters
    ----------
    ts : TransitionSystem
    sources : iterable of states
    within : container of states
        The states the search may cross, e.g. a workspace's free cells.

    Returns
    -------
    dict of state to int
        Only the states reached (0 for the sources).
    """
    adj = ts.graph.adj
    frontier = [s for s in sources if s in within and s in adj]
    out = dict.fromkeys(frontier, 0)
    while frontier:
        nxt = []
        for s in frontier:
            for n in adj[s]:
                if n not in out and n in within:
                    out[n] = out[s] + 1
                    nxt.append(n)
        frontier = nxt
    return out
