"""An independent evaluator of LTL formulas on lassos.

A lasso is an infinite word of the form ``u v v v ...``: a finite prefix ``u`` and a loop
``v`` repeated for ever. It is stored as the finite sequence of its distinct positions
``s_0 ... s_{n-1}`` and the index ``loop_start`` where the loop begins, so the successor of
``s_{n-1}`` is ``s_{loop_start}``.

The evaluator shares no code with the model checker or the SMV generator: it is what every
plan is checked against.

Each subformula is evaluated at every position, bottom up. For ``a U b`` the value is the
least fixpoint of ``u_i = b_i | (a_i & u_{succ(i)})``; two backward passes over the loop and
one over the prefix reach it.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterable, Sequence
from dataclasses import dataclass

from hri_formal.ltl.ast import (
    And,
    Const,
    Finally,
    Formula,
    Globally,
    Iff,
    Implies,
    Next,
    Not,
    Or,
    Prop,
    Until,
)

__all__ = ["Lasso", "evaluate", "holds", "lasso_from_path", "evaluate_prefix"]


@dataclass(frozen=True)
class Lasso:
    """An ultimately periodic word of sets of propositions.

    Parameters
    ----------
    states : tuple of frozenset of str
        The propositions true at each position, prefix then loop.
    loop_start : int
        Index in ``states`` where the loop begins, ``0 <= loop_start < len(states)``.
    """

    states: tuple[frozenset[str], ...]
    loop_start: int

    def __post_init__(self) -> None:
        if not self.states:
            raise ValueError("a lasso needs at least one state")
        if not 0 <= self.loop_start < len(self.states):
            raise ValueError(f"loop_start {self.loop_start} outside 0..{len(self.states) - 1}")

    def successor(self, i: int) -> int:
        """Return the index of the position after ``i``."""
        return i + 1 if i + 1 < len(self.states) else self.loop_start

    def __len__(self) -> int:
        return len(self.states)


def lasso_from_path(
    path: Sequence[Hashable],
    loop_start: int,
    labels: Callable[[Hashable], Iterable[str]],
) -> Lasso:
    """Build the lasso of labels of a path of states.

    Parameters
    ----------
    path : sequence
        States in order, prefix then loop.
    loop_start : int
        Index where the loop begins.
    labels : callable
        Maps a state to the propositions true in it.
    """
    return Lasso(tuple(frozenset(labels(s)) for s in path), loop_start)


def evaluate(formula: Formula, lasso: Lasso) -> list[bool]:
    """Return the truth value of ``formula`` at every position of ``lasso``.

    Parameters
    ----------
    formula : Formula
        The LTL formula.
    lasso : Lasso
        The word.

    Returns
    -------
    list of bool, length ``len(lasso)``
        Entry ``i`` tells whether the suffix from position ``i`` satisfies the formula.
    """
    n = len(lasso)
    succ = [lasso.successor(i) for i in range(n)]
    loop = range(lasso.loop_start, n)
    values: dict[Formula, list[bool]] = {}

    def until(a: list[bool], b: list[bool]) -> list[bool]:
        u = [False] * n
        for _ in range(2):
            for i in reversed(loop):
                u[i] = b[i] or (a[i] and u[succ[i]])
        for i in reversed(range(lasso.loop_start)):
            u[i] = b[i] or (a[i] and u[succ[i]])
        return u

    for f in formula.subformulas():
        if isinstance(f, Const):
            v = [f.value] * n
        elif isinstance(f, Prop):
            v = [f.name in s for s in lasso.states]
        elif isinstance(f, Not):
            v = [not x for x in values[f.arg]]
        elif isinstance(f, And):
            cols = [values[a] for a in f.args]
            v = [all(c[i] for c in cols) for i in range(n)]
        elif isinstance(f, Or):
            cols = [values[a] for a in f.args]
            v = [any(c[i] for c in cols) for i in range(n)]
        elif isinstance(f, Implies):
            a, b = values[f.left], values[f.right]
            v = [(not a[i]) or b[i] for i in range(n)]
        elif isinstance(f, Iff):
            a, b = values[f.left], values[f.right]
            v = [a[i] == b[i] for i in range(n)]
        elif isinstance(f, Next):
            a = values[f.arg]
            v = [a[succ[i]] for i in range(n)]
        elif isinstance(f, Finally):
            v = until([True] * n, values[f.arg])
        elif isinstance(f, Globally):
            v = [not x for x in until([True] * n, [not x for x in values[f.arg]])]
        elif isinstance(f, Until):
            v = until(values[f.left], values[f.right])
        else:  # pragma: no cover - every node type is handled above
            raise TypeError(f"unknown formula node {type(f).__name__}")
        values[f] = v
    return values[formula]


def holds(formula: Formula, lasso: Lasso) -> bool:
    """Return True when ``lasso`` (from its first position) satisfies ``formula``.

    Examples
    --------
    >>> from hri_formal.ltl import parse
    >>> word = Lasso((frozenset(), frozenset({"goal"})), loop_start=1)
    >>> holds(parse("F G goal & !goal"), word)
    True
    """
    return evaluate(formula, lasso)[0]


def _and3(values: Iterable[bool | None]) -> bool | None:
    out: bool | None = True
    for v in values:
        if v is False:
            return False
        if v is None:
            out = None
    return out


def _not3(v: bool | None) -> bool | None:
    return None if v is None else not v


def evaluate_prefix(formula: Formula, states: Sequence[frozenset[str]]) -> list[bool | None]:
    """Judge ``formula`` on a finite word, in three values, at every position.

    The word is the prefix of runs not known beyond its end: entry ``i`` is True when
    every infinite continuation satisfies the formula from position ``i`` (a *good
    prefix*), False when none does (a *bad prefix*), and None when this evaluation cannot
    tell. Kleene's three-valued logic, bottom up, with every subformula unknown past the
    end (``X f`` at the last position, an until not yet fulfilled): sound, not complete
    (``F a | F !a`` is left None).

    Parameters
    ----------
    formula : Formula
    states : sequence of frozenset of str
        The propositions true at each position.

    Returns
    -------
    list of (bool or None), length ``len(states)``

    Examples
    --------
    >>> from hri_formal.ltl import parse
    >>> word = [frozenset({"a"}), frozenset(), frozenset({"b"})]
    >>> evaluate_prefix(parse("F (a & F b)"), word)[0], evaluate_prefix(parse("G F a"), word)[0]
    (True, None)
    >>> evaluate_prefix(parse("!b U a"), [frozenset({"b"})])[0]
    False
    """
    n = len(states)
    values: dict[Formula, list[bool | None]] = {}

    def until(a: list[bool | None], b: list[bool | None]) -> list[bool | None]:
        u: list[bool | None] = [None] * n
        nxt: bool | None = None  # past the end
        for i in reversed(range(n)):
            u[i] = _not3(_and3([_not3(b[i]), _not3(_and3([a[i], nxt]))]))
            nxt = u[i]
        return u

    for f in formula.subformulas():
        v: list[bool | None]
        if isinstance(f, Const):
            v = [f.value] * n
        elif isinstance(f, Prop):
            v = [f.name in s for s in states]
        elif isinstance(f, Not):
            v = [_not3(x) for x in values[f.arg]]
        elif isinstance(f, And):
            cols = [values[a] for a in f.args]
            v = [_and3(c[i] for c in cols) for i in range(n)]
        elif isinstance(f, Or):
            cols = [values[a] for a in f.args]
            v = [_not3(_and3(_not3(c[i]) for c in cols)) for i in range(n)]
        elif isinstance(f, Implies):
            a, b = values[f.left], values[f.right]
            v = [_not3(_and3([a[i], _not3(b[i])])) for i in range(n)]
        elif isinstance(f, Iff):
            a, b = values[f.left], values[f.right]
            v = [None if a[i] is None or b[i] is None else a[i] == b[i] for i in range(n)]
        elif isinstance(f, Next):
            a = values[f.arg]
            v = [a[i + 1] if i + 1 < n else None for i in range(n)]
        elif isinstance(f, Finally):
            v = until([True] * n, values[f.arg])
        elif isinstance(f, Globally):
            v = [_not3(x) for x in until([True] * n, [_not3(x) for x in values[f.arg]])]
        elif isinstance(f, Until):
            v = until(values[f.left], values[f.right])
        else:  # pragma: no cover - every node type is handled above
            raise TypeError(f"unknown formula node {type(f).__name__}")
        values[f] = v
    return values[formula] if n else []
