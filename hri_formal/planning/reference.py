"""Reference planners that share no code with the model checker or the SMV generator.

They are what the tests and the benchmarks compare NuSMV's plans against.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Hashable

from hri_formal.core.reservations import Reservations
from hri_formal.core.transition import TransitionSystem
from hri_formal.ltl.ast import Formula, conj
from hri_formal.ltl.evaluator import Lasso, holds
from hri_formal.ltl.patterns import ReachAvoid

__all__ = ["optimal_moves", "optimal_path", "optimal_timed_path"]


def _holds_at(ts: TransitionSystem, f: Formula, s: Hashable) -> bool:
    return holds(f, Lasso((ts.labels(s),), 0))


def _state_facts(
    ts: TransitionSystem, parts: ReachAvoid
) -> tuple[set[Hashable], dict[Hashable, int], set[Hashable], int] | None:
    """Return what the searches need to know of each state.

    That is: the states the invariants allow, each one's goal bits, those where the final
    goals hold, and the bits of all goals; None if the initial state is not allowed.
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
    return allowed, goal_bits, final_ok, (1 << len(parts.reach)) - 1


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
    facts = _state_facts(ts, parts)
    if facts is None:
        return None
    allowed, goal_bits, final_ok, full = facts
    s0 = ts.initial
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


def optimal_timed_path(
    ts: TransitionSystem, parts: ReachAvoid, reservations: Reservations
) -> list[Hashable] | None:
    """Return the earliest-finishing path that keeps out of other robots' reservations.

    Breadth-first search over (state, goals visited, step), the step counted up to the
    reservations' horizon (after it only parked cells are taken, so later steps are alike).
    A path may wait (stay put). It ends where every goal has been visited, the final goals
    hold and no other robot enters the state again; it never enters a taken state and never
    swaps with another robot (:class:`hri_formal.core.reservations.Reservations`).

    Returns
    -------
    list of states or None
        One state per step, waits included; None when no such path exists.
    """
    facts = _state_facts(ts, parts)
    if facts is None:
        return None
    allowed, goal_bits, final_ok, full = facts
    s0 = ts.initial
    horizon = reservations.horizon
    start = (s0, goal_bits[s0], 0)
    parent: dict[tuple[Hashable, int, int], tuple[Hashable, int, int] | None] = {start: None}
    queue = deque([start])
    while queue:
        node = queue.popleft()
        s, mask, k = node
        if mask == full and s in final_ok and reservations.free_from(s) <= k:
            path = []
            cur: tuple[Hashable, int, int] | None = node
            while cur is not None:
                path.append(cur[0])
                cur = parent[cur]
            return path[::-1]
        k1 = min(k + 1, horizon)
        for t in ts.graph.successors(s):
            if t not in allowed or reservations.taken(t, k + 1):
                continue
            if t != s and (s, t, k) in reservations.moves:
                continue
            nxt = (t, mask | goal_bits[t], k1)
            if nxt not in parent:
                parent[nxt] = node
                queue.append(nxt)
    return None
