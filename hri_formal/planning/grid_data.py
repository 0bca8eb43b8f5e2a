"""Planning questions as data for a resident grid model (the fast path of the mission).

The timed shortest encoding (:func:`hri_formal.checker.smv.shortest_model` with
reservations) writes every reservation into the model's text, so NuSMV parses, flattens
and encodes a new model for every plan; on a 32 x 32 map with 30 robots that reading is
about 80 % of the check. For a specification without reach goals (``init & G inv & F G
final``, as a robot's last goal is in a path-finding benchmark) the same question needs
nothing but the bare grid (:func:`hri_formal.checker.smv.grid_model`) and a few sets of
cells: the worker keeps that model loaded and builds the sets as BDDs
(:func:`hri_formal.checker.nusmv.grid_path`). The answer is the same earliest plan.
"""

from __future__ import annotations

import weakref
from collections.abc import Hashable
from functools import lru_cache
from typing import Any, cast

from hri_formal.checker.nusmv import GridQuery
from hri_formal.checker.smv import SmvModel, grid_model, satisfying_states
from hri_formal.core.reservations import Reservations
from hri_formal.core.transition import GridInfo, TransitionSystem
from hri_formal.core.workspace import Cell
from hri_formal.ltl.ast import TRUE, Formula, conj
from hri_formal.ltl.patterns import ReachAvoid, reach_avoid_parts

__all__ = ["data_parts", "query_for", "resident_model"]


def data_parts(ts: TransitionSystem, spec: Formula) -> ReachAvoid | None:
    """Return ``spec``'s parts when the data path can answer it, else None.

    That is: ``ts`` is the full grid of its rectangle (every cell a state, the grid's
    moves plus staying put) and ``spec`` is a reach / avoid / final-goal formula without
    reach goals (``init & G inv & F G final``).
    """
    if ts.grid is None or not ts.is_full_grid():
        return None
    parts = reach_avoid_parts(spec)
    if parts is None or parts.reach:
        return None
    return parts


@lru_cache(maxsize=16)
def resident_model(grid: GridInfo) -> SmvModel:
    """Return the bare grid model of ``grid`` (the same text for every robot on it)."""
    return grid_model(grid, f"grid {grid.x_max - grid.x_min + 1} x {grid.y_max - grid.y_min + 1}")


def _cells(states: frozenset[Hashable]) -> tuple[Cell, ...]:
    return tuple(sorted(cast("frozenset[Cell]", states)))


#: Per transition graph (robots on one map share it): formula -> (labelling, states,
#: the other states sorted).
_STATES: weakref.WeakKeyDictionary[
    Any, dict[str, tuple[Any, frozenset[Hashable], tuple[Cell, ...]]]
] = weakref.WeakKeyDictionary()


def _states(ts: TransitionSystem, formula: Formula) -> tuple[frozenset[Hashable], tuple[Cell, ...]]:
    """Return the states of ``ts`` where ``formula`` holds, and the others sorted.

    Kept per graph, labelling and formula while the graph has the same states: every
    robot planning on one map (one graph and labelling,
    :meth:`TransitionSystem.with_initial`) asks the same.
    """
    per_graph = _STATES.setdefault(ts.graph, {})
    key = f"{ts.graph.number_of_nodes()}:{formula}"
    hit = per_graph.get(key)
    if hit is None or hit[0] is not ts.labeling:
        states = satisfying_states(ts, formula)
        hit = (ts.labeling, states, _cells(frozenset(ts.graph.nodes) - states))
        per_graph[key] = hit
    return hit[1], hit[2]


def query_for(
    ts: TransitionSystem, parts: ReachAvoid, reservations: Reservations | None = None
) -> GridQuery:
    """Return the :class:`~hri_formal.checker.nusmv.GridQuery` of a planning question.

    Parameters
    ----------
    ts : TransitionSystem
        A full grid system (see :func:`data_parts`).
    parts : ReachAvoid
        The specification's parts, without reach goals.
    reservations : Reservations, optional
        The other robots' claims; restricted to ``ts``'s cells as the text encoding does.
    """
    grid = ts.grid
    assert grid is not None
    allowed, forbidden = _states(ts, conj(parts.invariants))
    final = _states(ts, conj(parts.final))[0] & allowed
    start = cast(Cell, ts.initial)
    start_ok = parts.initial == TRUE or start in satisfying_states(ts, parts.initial)
    bounds = (grid.x_min, grid.x_max, grid.y_min, grid.y_max)
    if reservations is None:
        return GridQuery(bounds, start, start_ok, forbidden, _cells(final))
    res = reservations.restricted(ts.graph.nodes)
    last = tuple(
        sorted((cast(Cell, c), k) for c, k in res.last_steps.items() if c not in res.parked)
    )
    return GridQuery(
        bounds,
        start,
        start_ok,
        forbidden,
        _cells(final),
        taken=tuple(sorted((cast(Cell, c), k) for c, k in res.cells)),
        parked=tuple(sorted((cast(Cell, c), k) for c, k in res.parked.items())),
        last=last,
        moves=tuple(sorted((cast(Cell, a), cast(Cell, b), k) for a, b, k in res.moves)),
        horizon=res.horizon,
    )
