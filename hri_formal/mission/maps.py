"""The maps the robots know, built once per set of known obstacles and kept by that set.

A robot's map is the workspace with only the obstacles it knows (sensed or heard of). Many
robots, and the same robot at many steps, know the same obstacles, so the map, its grid
system and the distances to each goal on it are computed once per *value* of the set of
known obstacle indices (a frozenset), never per object identity.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Sequence

from hri_formal.core.transition import TransitionSystem, distances, grid_transition_system
from hri_formal.core.workspace import Cell, Workspace
from hri_formal.mission.sensing import Obstacle, known_workspace
from hri_formal.scenario.model import Goal

__all__ = ["Known", "KnownMaps"]

Known = frozenset[int]
"""The indices of the obstacles a map holds (see :func:`~.sensing.obstacles_of`)."""


class KnownMaps:
    """Maps, grid systems and goal distances, cached by the set of known obstacles.

    Parameters
    ----------
    workspace : Workspace
        The true workspace (its size and cells).
    truth : sequence of Obstacle
        Its obstacles; a map names them by index.
    """

    def __init__(self, workspace: Workspace, truth: Sequence[Obstacle]):
        self.workspace_true = workspace
        self.truth = tuple(truth)
        self._maps: dict[Known, Workspace] = {}
        self._grids: dict[Known, TransitionSystem] = {}
        self._to_goal: dict[tuple[Known, frozenset[Cell]], dict[Hashable, int]] = {}

    def workspace(self, known: Known) -> Workspace:
        """Return the workspace with only the obstacles ``known``."""
        ws = self._maps.get(known)
        if ws is None:
            ws = known_workspace(self.workspace_true, [self.truth[i] for i in sorted(known)])
            self._maps[known] = ws
        return ws

    def grid(self, known: Known, start: Cell) -> TransitionSystem:
        """Return the grid system of the map ``known`` with initial state ``start``."""
        ts = self._grids.get(known)
        if ts is None:
            ts = grid_transition_system(self.workspace(known), start)
            self._grids[known] = ts
        return ts.with_initial(start)

    def distance(self, known: Known, start: Cell, goal: Goal) -> float:
        """Return the fewest moves from ``start`` to a cell of ``goal`` over the free cells.

        ``inf`` when no cell of the goal can be reached on the map ``known``.
        """
        free = self.workspace(known).free_cells
        if start not in free:  # e.g. a robot stopped in a cell it found blocked
            lengths = distances(self.grid(known, start), [start], free | {start})
            return min((lengths.get(c, math.inf) for c in goal.cells), default=math.inf)
        key = (known, goal.cells)
        to_goal = self._to_goal.get(key)
        if to_goal is None:  # moves are reversible: one search from the goal serves all
            to_goal = distances(self.grid(known, start), goal.cells, free)
            self._to_goal[key] = to_goal
        return float(to_goal.get(start, math.inf))
