"""Translation of LTL formulas to Büchi automata (Gerth, Peled, Vardi and Wolper, 1995).

The formula is put in negation normal form (with the release operator ``R``), its nodes
are expanded by the tableau construction of GPVW, which gives a generalized Büchi
automaton with one acceptance set per until subformula, and the acceptance sets are
merged into one (degeneralization): a state records which acceptance sets the run has
met in the current round, and accepts when it has met all of them. A round may also start
afresh at any step, so that a loop of a product can close at any of its states and no
order of the sets is imposed: the automaton adds no steps to a lasso's loop.

The automaton is *state labelled*: each state carries literals (propositions that must
hold and propositions that must not hold) and accepts a word ``w0 w1 ...`` by a run
``q0 q1 ...`` whose state ``qi`` has its literals true in letter ``wi``, with ``q0``
initial and ``q(i+1)`` a successor of ``qi``. A run is accepting when it visits an
accepting state infinitely often. This form puts directly into a product with a
transition system: the pair (system state ``s``, automaton state ``q``) is allowed when
the labels of ``s`` satisfy the literals of ``q``.

References
----------
R. Gerth, D. Peled, M. Y. Vardi, P. Wolper, "Simple on-the-fly automatic verification of
linear temporal logic", PSTV 1995.

Examples
--------
>>> from hri_formal.ltl import parse
>>> aut = buchi_automaton(parse("G F a"))
>>> all("a" in aut.positive[q] for q in aut.accepting)
True
"""

from __future__ import annotations

import dataclasses
from collections.abc import Hashable, Iterable, Sequence
from dataclasses import dataclass

import networkx as nx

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

__all__ = [
    "BuchiAutomaton",
    "buchi_automaton",
    "nnf",
    "advance",
    "run_states",
    "conjunction",
    "first_round",
]

# Formulas in negation normal form, as nested tuples (hashable, cheap to compare):
# ("true",), ("false",), ("p", name), ("np", name), ("and", f, g), ("or", f, g),
# ("X", f), ("U", f, g), ("R", f, g).
Nnf = tuple


@dataclass(frozen=True)
class BuchiAutomaton:
    """A state-labelled Büchi automaton.

    Attributes
    ----------
    states : tuple of str
        State names (valid SMV identifiers).
    initial : frozenset of str
    successors : dict of str to frozenset of str
    positive, negative : dict of str to frozenset of str
        The propositions that must hold (must not hold) in a letter read in the state.
    accepting : frozenset of str
    formula : str
        The formula the automaton accepts (its text).
    """

    states: tuple[str, ...]
    initial: frozenset[str]
    successors: dict[str, frozenset[str]]
    positive: dict[str, frozenset[str]]
    negative: dict[str, frozenset[str]]
    accepting: frozenset[str]
    formula: str

    def allows(self, state: str, letter: Iterable[str]) -> bool:
        """Return True when ``letter`` (the propositions that hold) fits ``state``'s literals."""
        true = set(letter)
        return self.positive[state] <= true and not (self.negative[state] & true)

    def with_initial(self, states: Iterable[str]) -> BuchiAutomaton:
        """Return the automaton started in ``states`` instead of its initial states.

        With the states a run may be in after a word ``u`` (:func:`run_states`), the result
        accepts the words ``w`` such that ``u w`` is accepted: the task part-way done.

        Raises
        ------
        ValueError
            When a state is not one of the automaton's.
        """
        chosen = frozenset(states)
        unknown = sorted(chosen - set(self.states))
        if unknown:
            raise ValueError(f"not states of the automaton: {', '.join(unknown)}")
        return _trimmed(dataclasses.replace(self, initial=chosen))

    def accepts_lasso(self, prefix: list[frozenset[str]], loop: list[frozenset[str]]) -> bool:
        """Return True when the automaton accepts ``prefix loop loop ...`` (explicit search).

        Used by the tests of the translation; the planners do not need it.
        """
        word = prefix + loop
        n, start = len(word), len(prefix)
        nodes = [(0, q) for q in self.initial if self.allows(q, word[0])]
        # Graph over (position, state); positions wrap from n - 1 to start.
        seen = set(nodes)
        stack = list(nodes)
        edges: dict[tuple[int, str], list[tuple[int, str]]] = {}
        while stack:
            i, q = stack.pop()
            j = i + 1 if i + 1 < n else start
            out = [(j, r) for r in self.successors[q] if self.allows(r, word[j])]
            edges[(i, q)] = out
            for v in out:
                if v not in seen:
                    seen.add(v)
                    stack.append(v)
        # An accepting node in the loop part that lies on a cycle.
        for v in seen:
            if v[0] < start or v[1] not in self.accepting:
                continue
            todo, mark = list(edges[v]), set()
            while todo:
                u = todo.pop()
                if u == v:
                    return True
                if u not in mark:
                    mark.add(u)
                    todo.extend(edges[u])
        return False


def nnf(f: Formula, negate: bool = False) -> Nnf:
    """Return ``f`` (or its negation) in negation normal form, as nested tuples."""
    if isinstance(f, Const):
        return ("true",) if f.value != negate else ("false",)
    if isinstance(f, Prop):
        return ("np", f.name) if negate else ("p", f.name)
    if isinstance(f, Not):
        return nnf(f.arg, not negate)
    if isinstance(f, (And, Or)):
        op = "and" if isinstance(f, And) != negate else "or"
        parts = [nnf(a, negate) for a in f.args]
        out = parts[-1]
        for p in reversed(parts[:-1]):
            out = (op, p, out)
        return out
    if isinstance(f, Implies):
        return nnf(Or((Not(f.left), f.right)), negate)
    if isinstance(f, Iff):
        both = And((Implies(f.left, f.right), Implies(f.right, f.left)))
        return nnf(both, negate)
    if isinstance(f, Next):
        return ("X", nnf(f.arg, negate))
    if isinstance(f, Finally):  # F a = true U a;  !F a = false R !a
        return ("R", ("false",), nnf(f.arg, True)) if negate else ("U", ("true",), nnf(f.arg))
    if isinstance(f, Globally):  # G a = false R a;  !G a = true U !a
        return ("U", ("true",), nnf(f.arg, True)) if negate else ("R", ("false",), nnf(f.arg))
    if isinstance(f, Until):  # !(a U b) = !a R !b
        op = "R" if negate else "U"
        return (op, nnf(f.left, negate), nnf(f.right, negate))
    raise TypeError(f"unknown formula node {type(f).__name__}")


@dataclass
class _Node:
    incoming: set[int]
    new: set[Nnf]
    old: set[Nnf]
    nxt: set[Nnf]


_INIT = -1


def _negated(lit: Nnf) -> Nnf | None:
    if lit[0] == "p":
        return ("np", lit[1])
    if lit[0] == "np":
        return ("p", lit[1])
    return None


def _expand(formula: Nnf) -> list[_Node]:
    """Return the nodes of the GPVW tableau of ``formula`` (iteratively, no recursion)."""
    done: list[_Node] = []
    todo = [_Node({_INIT}, {formula}, set(), set())]
    while todo:
        node = todo.pop()
        if not node.new:
            twin = next((d for d in done if d.old == node.old and d.nxt == node.nxt), None)
            if twin is not None:
                twin.incoming |= node.incoming
                continue
            done.append(node)
            todo.append(_Node({len(done) - 1}, set(node.nxt), set(), set()))
            continue
        eta = min(node.new, key=repr)  # in a fixed order: the same automaton every run
        node.new.discard(eta)
        kind = eta[0]
        if kind in ("true", "false", "p", "np"):
            if kind == "false" or _negated(eta) in node.old:
                continue  # contradiction: the node is dropped
            node.old.add(eta)
            todo.append(node)
        elif kind == "and":
            node.new |= {eta[1], eta[2]} - node.old
            node.old.add(eta)
            todo.append(node)
        elif kind == "X":
            node.old.add(eta)
            node.nxt.add(eta[1])
            todo.append(node)
        else:  # "or", "U", "R": split in two
            if kind == "or":
                new1, next1, new2 = {eta[1]}, set(), {eta[2]}
            elif kind == "U":
                new1, next1, new2 = {eta[1]}, {eta}, {eta[2]}
            else:  # R
                new1, next1, new2 = {eta[2]}, {eta}, {eta[1], eta[2]}
            old = node.old | {eta}
            first = _Node(set(node.incoming), node.new | (new1 - old), set(old), node.nxt | next1)
            second = _Node(set(node.incoming), node.new | (new2 - old), set(old), set(node.nxt))
            todo.append(second)
            todo.append(first)
    return done


def _untils(f: Nnf, out: list[Nnf]) -> list[Nnf]:
    if f[0] == "U" and f not in out:
        out.append(f)
    for child in f[1:]:
        if isinstance(child, tuple):
            _untils(child, out)
    return out


def buchi_automaton(formula: Formula) -> BuchiAutomaton:
    """Translate an LTL formula into a state-labelled Büchi automaton.

    Parameters
    ----------
    formula : Formula

    Returns
    -------
    BuchiAutomaton
        Accepts exactly the infinite words (sequences of sets of true propositions) that
        satisfy ``formula``. States are named ``q<node>_<sets>`` (the tableau node and the
        bit mask of the acceptance sets met in the current round). Only the states
        reachable from an initial state that can reach an accepting cycle are kept, and
        only accepting states on a cycle are accepting. No state when ``formula`` is
        unsatisfiable.
    """
    f = nnf(formula)
    nodes = _expand(f)
    untils = _untils(f, [])
    # Acceptance set of a U b: the nodes that do not promise a U b, or that keep it by b.
    acc_sets = [{i for i, n in enumerate(nodes) if u not in n.old or u[2] in n.old} for u in untils]
    k = max(1, len(acc_sets))
    if not acc_sets:
        acc_sets = [set(range(len(nodes)))]
    succ_nodes: dict[int, set[int]] = {i: set() for i in range(len(nodes))}
    init_nodes = set()
    for j, n in enumerate(nodes):
        for i in n.incoming:
            if i == _INIT:
                init_nodes.add(j)
            else:
                succ_nodes[i].add(j)

    def name(node: int, met: int) -> str:
        return f"q{node}_{met}"

    full = (1 << k) - 1

    def sets_of(node: int) -> int:
        return sum(1 << c for c in range(k) if node in acc_sets[c])

    def after(met: int, node: int) -> list[int]:
        """Return the sets met in the round after ``node``: on from ``met``, or afresh."""
        fresh = sets_of(node)
        keep = (0 if met == full else met) | fresh
        return sorted({keep, fresh})

    # Degeneralize: a state records the acceptance sets the run has met in the current round
    # and accepts when it has met all of them. A new round starts after a complete one, or
    # at any step (that only delays acceptance, and lets a loop close at any of its states).
    start = [(j, sets_of(j)) for j in sorted(init_nodes)]
    seen = set(start)
    order = list(start)
    succ: dict[str, frozenset[str]] = {}
    i = 0
    while i < len(order):
        node, met = order[i]
        i += 1
        nxt = [(j, m) for j in sorted(succ_nodes[node]) for m in after(met, j)]
        succ[name(node, met)] = frozenset(name(*v) for v in nxt)
        for v in nxt:
            if v not in seen:
                seen.add(v)
                order.append(v)
    accepting = {name(n, m) for n, m in order if m == full}
    return _merged(
        _trimmed(
            BuchiAutomaton(
                states=tuple(name(n, m) for n, m in order),
                initial=frozenset(name(*v) for v in start),
                successors=succ,
                positive={name(n, m): _literals(nodes[n], "p") for n, m in order},
                negative={name(n, m): _literals(nodes[n], "np") for n, m in order},
                accepting=frozenset(accepting),
                formula=str(formula),
            )
        )
    )


def _merged(aut: BuchiAutomaton) -> BuchiAutomaton:
    """Merge bisimilar states: same literals, same acceptance, successors in the same classes.

    Merging bisimilar states keeps the language (each run of the merged automaton is the
    image of a run of the original one, step by step, and the other way round) and makes
    the product with a system smaller.
    """
    key = {
        q: (sorted(aut.positive[q]), sorted(aut.negative[q]), q in aut.accepting)
        for q in aut.states
    }
    kinds = sorted({repr(v) for v in key.values()})
    block = {q: kinds.index(repr(key[q])) for q in aut.states}
    while True:
        sig = {q: (block[q], sorted({block[r] for r in aut.successors[q]})) for q in aut.states}
        names = sorted({repr(v) for v in sig.values()})
        ids = {v: i for i, v in enumerate(names)}
        refined = {q: ids[repr(sig[q])] for q in aut.states}
        if len(set(refined.values())) == len(set(block.values())):
            break
        block = refined
    first: dict[int, str] = {}
    for q in aut.states:
        first.setdefault(block[q], q)
    rep = {q: first[block[q]] for q in aut.states}
    states = tuple(q for q in aut.states if rep[q] == q)
    return BuchiAutomaton(
        states=states,
        initial=frozenset(rep[q] for q in aut.initial),
        successors={q: frozenset(rep[r] for r in aut.successors[q]) for q in states},
        positive={q: aut.positive[q] for q in states},
        negative={q: aut.negative[q] for q in states},
        accepting=frozenset(rep[q] for q in aut.accepting),
        formula=aut.formula,
    )


def _literals(node: _Node, kind: str) -> frozenset[str]:
    return frozenset(lit[1] for lit in node.old if lit[0] == kind)


def _trimmed(aut: BuchiAutomaton) -> BuchiAutomaton:
    """Keep the accepting states that lie on a cycle and the states that can reach one.

    An accepting state on no cycle of the automaton is on no cycle of a product either, and
    a state that reaches no accepting cycle is on no accepting run: neither changes the
    language, and dropping them spares the planner hopeless candidates.
    """
    g = nx.DiGraph()
    g.add_nodes_from(aut.states)
    g.add_edges_from((q, r) for q in aut.states for r in aut.successors[q])
    on_cycle = {
        q
        for comp in nx.strongly_connected_components(g)
        for q in comp
        if len(comp) > 1 or g.has_edge(q, q)
    }
    accepting = aut.accepting & on_cycle
    live = set(accepting)
    for q in accepting:
        live |= nx.ancestors(g, q)
    states = tuple(q for q in aut.states if q in live)
    return BuchiAutomaton(
        states=states,
        initial=aut.initial & live,
        successors={q: frozenset(r for r in aut.successors[q] if r in live) for q in states},
        positive={q: aut.positive[q] for q in states},
        negative={q: aut.negative[q] for q in states},
        accepting=frozenset(accepting),
        formula=aut.formula,
    )


def advance(aut: BuchiAutomaton, states: Iterable[str], letter: Iterable[str]) -> frozenset[str]:
    """Return the states a run may be in after ``states`` read ``letter``.

    Parameters
    ----------
    aut : BuchiAutomaton
    states : iterable of str
        The states that read the letter (those whose literals it must fit).
    letter : iterable of str
        The propositions true in the letter (the labels of a cell).

    Returns
    -------
    frozenset of str
        The successors of the states whose literals ``letter`` fits: the states that read
        the next letter. Empty when no run survives (the word so far violates the formula
        for good).
    """
    true = frozenset(letter)
    return frozenset(r for q in states if aut.allows(q, true) for r in aut.successors[q])


def run_states(aut: BuchiAutomaton, word: Iterable[Iterable[str]]) -> frozenset[str]:
    """Return the states that may read the letter after ``word`` (from the initial states)."""
    states = aut.initial
    for letter in word:
        states = advance(aut, states, letter)
    return states


def _named(
    order: Sequence[Hashable],
    initial: Iterable[Hashable],
    succ: dict[Hashable, set[Hashable]],
    positive: dict[Hashable, frozenset[str]],
    negative: dict[Hashable, frozenset[str]],
    accepting: Iterable[Hashable],
    formula: str,
    merge: bool = True,
) -> BuchiAutomaton:
    """Build an automaton from states of any kind, named ``q0``, ``q1``, ... in ``order``.

    Trimmed, and with bisimilar states merged when ``merge`` (which keeps the language,
    not the shape of the runs).
    """
    name = {v: f"q{i}" for i, v in enumerate(order)}
    return (_merged if merge else _same)(
        _trimmed(
            BuchiAutomaton(
                states=tuple(name[v] for v in order),
                initial=frozenset(name[v] for v in initial),
                successors={name[v]: frozenset(name[r] for r in succ[v]) for v in order},
                positive={name[v]: positive[v] for v in order},
                negative={name[v]: negative[v] for v in order},
                accepting=frozenset(name[v] for v in accepting),
                formula=formula,
            )
        )
    )


def conjunction(a: BuchiAutomaton, b: BuchiAutomaton) -> BuchiAutomaton:
    """Return an automaton of the words both ``a`` and ``b`` accept (their product).

    A state pairs a state of each, with the union of their literals (pairs whose literals
    contradict are left out), and records which of the two acceptance conditions the run
    has met in the current round, degeneralized as in :func:`buchi_automaton` (a round may
    start afresh at any step, so a loop of a product closes at any of its states).
    """

    def fits(p: str, q: str) -> bool:
        return not (a.positive[p] & b.negative[q]) and not (a.negative[p] & b.positive[q])

    def sets_of(p: str, q: str) -> int:
        return (1 if p in a.accepting else 0) | (2 if q in b.accepting else 0)

    start = [(p, q, sets_of(p, q)) for p in sorted(a.initial) for q in sorted(b.initial)]
    start = [v for v in start if fits(v[0], v[1])]
    seen, order = set(start), list(start)
    succ: dict[Hashable, set[Hashable]] = {}
    i = 0
    while i < len(order):
        p, q, met = order[i]
        i += 1
        out: set[Hashable] = set()
        for r in sorted(a.successors[p]):
            for t in sorted(b.successors[q]):
                if not fits(r, t):
                    continue
                fresh = sets_of(r, t)
                for m in sorted({(0 if met == 3 else met) | fresh, fresh}):
                    v = (r, t, m)
                    out.add(v)
                    if v not in seen:
                        seen.add(v)
                        order.append(v)
        succ[(p, q, met)] = out
    return _named(
        list(order),
        start,
        succ,
        {v: a.positive[v[0]] | b.positive[v[1]] for v in order},
        {v: a.negative[v[0]] | b.negative[v[1]] for v in order},
        [v for v in order if v[2] == 3],
        f"({a.formula}) & ({b.formula})",
    )


def first_round(aut: BuchiAutomaton) -> BuchiAutomaton:
    """Return ``aut`` whose runs must meet an accepting state before their loop may start.

    A state is a state of ``aut`` and a flag: whether the run has met an accepting state
    (this one included). Flags never go back, so a loop lies where the flag is set: a
    lasso of a product with it meets an accepting state before its loop starts (or where
    it starts), and the cheapest such lasso completes the round the run is in (the
    progress it has made) before settling into its loop: a patrol planned again half way
    goes on to the region it was heading for. The language is the same.
    """
    start = [(q, 1 if q in aut.accepting else 0) for q in sorted(aut.initial)]
    order = list(start)
    seen = set(order)
    succ: dict[Hashable, set[Hashable]] = {}
    i = 0
    while i < len(order):
        q, past = order[i]
        i += 1
        out = {(r, 1 if past or r in aut.accepting else 0) for r in aut.successors[q]}
        succ[(q, past)] = set(out)
        for v in sorted(out):
            if v not in seen:
                seen.add(v)
                order.append(v)
    return _named(
        order,
        start,
        succ,
        {v: aut.positive[v[0]] for v in order},
        {v: aut.negative[v[0]] for v in order},
        [v for v in order if v[1] == 1 and v[0] in aut.accepting],
        aut.formula,
        merge=False,  # merging would join the flags' two copies: the language is the same
    )


def _same(aut: BuchiAutomaton) -> BuchiAutomaton:
    return aut
