"""Reference planners that share no code with the model checker or the SMV generator.

They are what the tests and the benchmarks compare NuSMV's plans against.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Hashable

from hri_formal.ltl.ast import Formula, conj
from hri_formal.ltl.evaluator import Lasso, holds
from hri_formal.ltl.patterns import ReachAvoid
from hri_formal.transition import TransitionSystem

__all__ = ["optimal_moves", "optimal_path"]


def _holds_at(ts: TransitionSystem, f: Formula, s: Hashable) -> bool:
    return holds(f, Lasso((ts.labels(s),), 0))


def optimal_path(ts: TransitionSystem, parts: ReachAvoid) -> list[Hashable] | None:
    """Return a path with the fewest moves for a reach / avoid / final-goal specification.

    Breadth-first search over pairs (state, set of goals visited so far), restricted to the
    states where every invariant holds, from the initial state to a state where every goal
    has been visited and every final goal holds (the path then stays put there). The
    propositional parts are evaluated state by state with the LTL evaluator.

    Parameters
    ----------
    ts : TransitionSystem
        Must let every state stay put (a self-loop), as grid systems do.
    parts : ReachAvoid
        The specification's parts (:func:`hri_formal.ltl.reach_avoid_parts`).

    Returns
    -------
    list of states or None
        None when no path exists.
    """
    inv = conj(parts.invariants)
    fin = conj(parts.final)
    allowed = {s for s in ts.graph.nodes if _holds_at(ts, inv, s)}
    s0 = ts.initial
    if s0 not in allowed or not _holds_at(ts, parts.initial, s0):
        return None
    goal_bits = {
        s: sum(1 << i for i, r in enumerate(parts.reach) if _holds_at(ts, r, s)) for s in allowed
    }
    final_ok = {s for s in allowed if _holds_at(ts, fin, s)}
    full = (1 << len(parts.reach)) - 1
    start = (s0, goal_bits[s0])
    parent: dict[tuple[Hashable, int], tuple[Hashable, int] | None] = {start: None}
    queue = deque([start])
    while queue:
        node = queue.popleft()
        s, mask = node
        if mask == full and s in final_ok:
            path = []
            cur: tuple[Hashable, int] | None = node
            while cur is not None:
                path.append(cur[0])
                cur = parent[cur]
            return path[::-1]
        for t in ts.graph.successors(s):
            if t not in allowed:
                continue
            nxt = (t, mask | goal_bits[t])
            if nxt not in parent:
                parent[nxt] = node
                queue.append(nxt)
    return None


def optimal_moves(ts: TransitionSystem, parts: ReachAvoid) -> int | None:
    """Return the fewest moves of a plan (see :func:`optimal_path`), or None if none exists."""
    path = optimal_path(ts, parts)
    return None if path is None else len(path) - 1
