"""Reference planners that share no code with the model checker or the SMV generator.

They are what the tests and the benchmarks compare NuSMV's plans against.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Hashable
from dataclasses import dataclass
from fractions import Fraction
from itertools import product
from typing import Any

from hri_formal.core.reservations import Reservations
from hri_formal.core.transition import TransitionSystem
from hri_formal.ltl.ast import And, Finally, Formula, Globally, Implies, Next, Until, conj
from hri_formal.ltl.evaluator import Lasso, holds
from hri_formal.ltl.patterns import ReachAvoid

__all__ = [
    "optimal_moves",
    "optimal_path",
    "optimal_timed_path",
    "optimal_lasso",
    "ReferenceLasso",
]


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


# -- cheapest lassos for LTL tasks: hand-made automata, explicit product -----------------------
#
# Each conjunct of a task of the families below gets a small deterministic automaton written
# here (independent of the tableau translation the optimal engine uses). An automaton reads
# the labels of one state per step; its state after reading says whether the conjunct's
# acceptance condition is met there ("good") and None means the conjunct is violated (a
# tuple of states: a choice).


@dataclass(frozen=True)
class _Monitor:
    """An automaton of one conjunct: start state(s), step, good states."""

    start: int | tuple[int, ...]
    step: Callable[[int, frozenset[str]], int | None | tuple[int, ...]]
    good: Callable[[int], bool]
    recurrent: bool  # False: a safety conjunct (every state that is not violated is good)


def _sat(f: Formula, letter: frozenset[str]) -> bool:
    return holds(f, Lasso((letter,), 0))


def _monitor(f: Formula) -> _Monitor:
    """Return the automaton of one conjunct, or raise ValueError for another shape."""
    if isinstance(f, Globally) and f.arg.is_propositional():
        p = f.arg
        return _Monitor(0, lambda q, s: q if _sat(p, s) else None, lambda q: True, False)
    if isinstance(f, Globally) and isinstance(f.arg, Finally) and f.arg.arg.is_propositional():
        p = f.arg.arg  # G F p: good right after a letter with p
        return _Monitor(0, lambda q, s: int(_sat(p, s)), lambda q: q == 1, True)
    if isinstance(f, Globally) and isinstance(f.arg, Implies):
        trig, resp = f.arg.left, f.arg.right
        if (
            trig.is_propositional()
            and isinstance(resp, Next)
            and isinstance(resp.arg, Finally)
            and resp.arg.arg.is_propositional()
        ):
            r = resp.arg.arg
            # G (p -> X F r): the state is 2 * open + good, "open" an obligation left open
            # after this letter, "good" no obligation was open before it or r answers it.

            def respond(q: int, s: frozenset[str], t: Formula = trig) -> tuple[int, ...]:
                was_open = q >= 2
                answered = _sat(r, s)
                still_open = _sat(t, s) or (was_open and not answered)
                good = int(not was_open or answered)
                # An obligation may also be opened without a trigger (it only makes
                # acceptance harder), so that a loop can close where no trigger came yet.
                return (2 + good,) if still_open else (good, 2 + good)

            # It may start with an obligation open as well (for the same reason).
            return _Monitor((0, 2), respond, lambda q: q % 2 == 1, True)
    if isinstance(f, Until) and f.left.is_propositional() and f.right.is_propositional():
        p, r = f.left, f.right

        def until(q: int, s: frozenset[str]) -> int | None:
            if q == 1 or _sat(r, s):
                return 1
            return 0 if _sat(p, s) else None

        return _Monitor(0, until, lambda q: q == 1, True)
    if isinstance(f, Finally):
        steps: list[Formula] = []  # F (a1 & F (a2 & ... F an)): the visits in order
        cur: Formula = f
        while isinstance(cur, Finally):
            inner = cur.arg
            if inner.is_propositional():
                steps.append(inner)
                break
            if (
                isinstance(inner, And)
                and len(inner.args) == 2
                and inner.args[0].is_propositional()
                and isinstance(inner.args[1], Finally)
            ):
                steps.append(inner.args[0])
                cur = inner.args[1]
                continue
            raise ValueError(f"no reference automaton for {f}")
        n = len(steps)

        def sequence(q: int, s: frozenset[str]) -> int:
            while q < n and _sat(steps[q], s):
                q += 1
            return q

        return _Monitor(0, sequence, lambda q: q == n, True)
    raise ValueError(f"no reference automaton for {f}")


def _conjuncts(spec: Formula) -> list[Formula]:
    return list(spec.args) if isinstance(spec, And) else [spec]


@dataclass(frozen=True)
class ReferenceLasso:
    """A cheapest lasso found by :func:`optimal_lasso`.

    Attributes
    ----------
    path : list of states
        Prefix then loop; the loop returns to ``path[loop_start]``.
    loop_start : int
    cost : Fraction
        ``prefix moves + weight * loop moves``.
    """

    path: list[Hashable]
    loop_start: int
    cost: Fraction


def optimal_lasso(
    ts: TransitionSystem, spec: Formula, weight: float | Fraction = 1
) -> ReferenceLasso | None:
    """Return a lasso of least ``prefix moves + weight * loop moves`` satisfying ``spec``.

    The least over the lassos of the product of ``ts`` with an automaton of ``spec`` (the
    optimum of LOMAP and P_MAS_TG, the loop entered at any product state). ``spec`` is a
    conjunction of ``G p``, ``G F p``, ``G (p -> X F r)``, ``p U r`` and sequences
    ``F (a1 & F (a2 & ... F an))`` (``p``, ``r``, ``ai`` propositional). Each conjunct has
    an automaton written here (deterministic, except that the one of ``G (p -> X F r)`` may
    open an obligation without a trigger); their product, with the set of recurrent
    conjuncts met in the current round (which may start afresh at any step), is put in an
    explicit product with ``ts``. For every accepting product state ``p``, in the order of
    its distance from the start, breadth-first searches give the distances to and from
    ``p``; the lasso start -> e -> p -> e costs ``d(start, e) + weight * (d(e, p) + d(p,
    e))`` (a shortest cycle through ``p`` when ``e = p``). The least over ``p`` and ``e``
    is returned.

    Returns
    -------
    ReferenceLasso or None
        None when no lasso satisfies ``spec``.

    Raises
    ------
    ValueError
        When a conjunct has none of the shapes above.
    """
    mons = [_monitor(c) for c in _conjuncts(spec)]
    rec = [i for i, m in enumerate(mons) if m.recurrent]
    w = Fraction(weight)

    full = (1 << len(rec)) - 1

    def read(q: tuple[int, ...], s: Hashable) -> list[tuple[int, ...]]:
        """Step every conjunct's automaton; the last entry: the good conjuncts this round."""
        letter = ts.labels(s)
        choices: list[list[int]] = [[]]
        for m, v in zip(mons, q[:-1], strict=True):
            nv = m.step(v, letter)
            options = () if nv is None else (nv,) if isinstance(nv, int) else nv
            choices = [c + [o] for c in choices for o in options]
        out = []
        for comps in choices:
            now = sum(1 << b for b, i in enumerate(rec) if mons[i].good(comps[i]))
            kept = (0 if q[-1] == full else q[-1]) | now
            # A round may start afresh at any step (so a loop can close at any of its states).
            out += [(*comps, kept), (*comps, now)] if kept != now else [(*comps, now)]
        return out

    def accepting(q: tuple[int, ...]) -> bool:
        return q[-1] == full  # every recurrent conjunct good once in this round

    first = [
        q
        for begin in product(*((m.start,) if isinstance(m.start, int) else m.start for m in mons))
        for q in read((*begin, 0), ts.initial)
    ]
    if not first:
        return None
    starts = [(ts.initial, q) for q in first]
    succ: dict[Any, list[Any]] = {}
    pred: dict[Any, list[Any]] = {}
    d0 = {v: 0 for v in starts}
    parent0: dict[Any, Any] = {v: None for v in starts}
    queue = deque(starts)
    while queue:
        node = queue.popleft()
        out = []
        for t in ts.graph.successors(node[0]):
            for q in read(node[1], t):
                nxt = (t, q)
                out.append(nxt)
                pred.setdefault(nxt, []).append(node)
                if nxt not in d0:
                    d0[nxt] = d0[node] + 1
                    parent0[nxt] = node
                    queue.append(nxt)
        succ[node] = out

    def bfs(src: Any, edges: dict[Any, list[Any]]) -> tuple[dict[Any, int], dict[Any, Any]]:
        dist, par = {src: 0}, {src: None}
        todo = deque([src])
        while todo:
            u = todo.popleft()
            for v in edges.get(u, []):
                if v not in dist:
                    dist[v] = dist[u] + 1
                    par[v] = u
                    todo.append(v)
        return dist, par

    def walk(par: dict[Any, Any], end: Any) -> list[Any]:
        out = []
        while end is not None:
            out.append(end)
            end = par[end]
        return out[::-1]

    best: tuple[Fraction, list[Any], int] | None = None
    low = min(w, Fraction(1))
    for p in sorted((v for v in d0 if accepting(v[1])), key=lambda v: d0[v]):
        if best is not None and low * d0[p] + w >= best[0]:
            break
        dist_from, par_from = bfs(p, succ)  # d(p, e)
        dist_to, par_to = bfs(p, pred)  # d(e, p), parents point towards p
        back = [dist_to[t] for t in succ[p] if t in dist_to]
        if back:
            cost = d0[p] + w * (1 + min(back))
            if best is None or cost < best[0]:
                t = min((t for t in succ[p] if t in dist_to), key=lambda t: dist_to[t])
                loop = [p, *walk(par_to, t)[::-1][:-1]]
                best = (cost, walk(parent0, p)[:-1] + loop, d0[p])
        for e, j in dist_from.items():
            if e == p or e not in dist_to:
                continue
            cost = d0[e] + w * (j + dist_to[e])
            if best is None or cost < best[0]:
                to_p = walk(par_to, e)[::-1]  # e ... p
                from_p = walk(par_from, e)  # p ... e
                best = (cost, walk(parent0, e)[:-1] + to_p + from_p[1:-1], d0[e])
    if best is None:
        return None
    return ReferenceLasso([v[0] for v in best[1]], best[2], best[0])
