"""A symbolic tableau of an LTL formula, as SMV text: one boolean per temporal subformula.

The construction of Clarke, Grumberg and Hamaguchi ("Another look at LTL model checking",
CAV 1994), written here for the formulas of :mod:`hri_formal.ltl.ast`. Every subformula
``f`` gets an SMV expression ``sat(f)`` over the propositions and the tableau's variables:

- a proposition is its variable, a constant is ``TRUE`` / ``FALSE``, and the boolean
  operators are themselves;
- ``X g`` is a variable ``v`` with ``v <-> next(sat(g))``;
- ``g U h`` is ``sat(h) | (sat(g) & v)`` with ``v <-> next(sat(g U h))``, and the justice
  constraint ``!sat(g U h) | sat(h)`` (the promise is kept infinitely often);
- ``F g`` is ``true U g``, and ``G g`` is ``!F !g``, written out directly:
  ``sat(G g) = sat(g) & w`` with ``w <-> next(sat(G g))`` and justice ``!sat(g) | w``.

On every path that meets all justice constraints, ``sat(f)`` holds at a position exactly
when ``f`` holds on the suffix from there; and every path of the propositions extends to
such a path. So a formula has a model exactly when some fair path starts in a state where
``sat(formula)`` holds: the question becomes the emptiness of ``init & fair states`` of
one BDD-encoded model, which NuSMV answers with its fair-states fixpoint.

Justice is kept only where the polarity needs it: a ``U`` / ``F`` that occurs under an
even number of negations (its promise must be kept), a ``G`` under an odd number (its
truth must not go unclaimed); in the other polarity the transition constraint alone makes
``sat`` err on the safe side. Three choices make the check fast on the formulas contract
checks produce:

- **Polarity**, as above: fewer justice constraints, fewer rounds of the fair-states
  fixpoint.

- **Top-level invariants.** A conjunct ``G b`` of the whole formula becomes the state
  constraint ``INVAR sat(b)`` instead of a variable and a justice constraint: the fair
  paths that satisfy it are exactly those whose every state satisfies ``sat(b)``.
- **Variable order.** Variables are declared in the order the subformulas are met, each
  proposition just before the first temporal variable that reads it, so that the
  variables of one conjunct sit together in the BDD order (NuSMV orders BDD variables as
  declared). On the implication chains of ``benchmarks/bench_contracts.py`` this is the
  difference between a second and minutes.

Subformulas are shared (a DAG): a subformula that occurs twice gets one ``DEFINE``. The
translation is iterative, so deeply nested formulas do not hit Python's recursion limit.
This module only writes text; :mod:`hri_formal.checker.nusmv` decides emptiness.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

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

__all__ = ["Tableau", "tableau", "top_conjuncts"]


@dataclass(frozen=True)
class Tableau:
    """The SMV pieces of a formula's tableau (see the module docstring).

    Attributes
    ----------
    variables : tuple of (str, str)
        Every boolean variable, propositions and tableau variables interleaved, in the
        order to declare them: (name, comment).
    defines : tuple of (str, str, str)
        ``(name, expression, comment)`` of each shared subformula, in dependency order.
    trans : tuple of str
        The transition constraints, one per ``X`` / ``U`` / ``F`` / ``G`` variable.
    invars : tuple of str
        State constraints (the top-level ``G`` conjuncts).
    init : tuple of str
        Constraints on the first state (the other top-level conjuncts).
    justice : tuple of str
        Justice constraints, each to hold infinitely often.
    """

    variables: tuple[tuple[str, str], ...]
    defines: tuple[tuple[str, str, str], ...]
    trans: tuple[str, ...]
    invars: tuple[str, ...]
    init: tuple[str, ...]
    justice: tuple[str, ...]


def top_conjuncts(formula: Formula) -> list[Formula]:
    """Return the conjuncts of a formula, with negations pushed through ``!``, ``|``, ``->``.

    ``!(a -> b)`` gives ``a`` and ``!b``; ``!(a | b)`` gives ``!a`` and ``!b``; ``!!a``
    gives ``a``; nested conjunctions are flattened. Only the boolean top of the formula is
    rewritten; the conjunction of the result is equivalent to the formula.
    """
    out: list[Formula] = []
    stack: list[Formula] = [formula]
    while stack:
        f = stack.pop()
        if isinstance(f, And):
            stack.extend(reversed(f.args))
        elif isinstance(f, Not) and isinstance(f.arg, Not):
            stack.append(f.arg.arg)
        elif isinstance(f, Not) and isinstance(f.arg, Or):
            stack.extend(reversed([Not(a) for a in f.arg.args]))
        elif isinstance(f, Not) and isinstance(f.arg, Implies):
            stack.extend([Not(f.arg.right), f.arg.left])
        elif isinstance(f, Not) and isinstance(f.arg, Finally):
            stack.append(Globally(Not(f.arg.arg)))
        elif isinstance(f, Globally) and isinstance(f.arg, Globally):
            stack.append(f.arg)
        else:
            out.append(f)
    return out


@dataclass
class _Builder:
    prop_name: Callable[[str], str]
    prefix: str
    defined: frozenset[str] = frozenset()
    polarity: dict[Formula, int] = field(default_factory=dict)
    variables: list[tuple[str, str]] = field(default_factory=list)
    declared: set[str] = field(default_factory=set)
    defines: list[tuple[str, str, str]] = field(default_factory=list)
    trans: list[str] = field(default_factory=list)
    justice: list[str] = field(default_factory=list)
    sat: dict[Formula, str] = field(default_factory=dict)
    counter: int = 0

    def _fresh(self, kind: str) -> str:
        self.counter += 1
        return f"{self.prefix}{kind}{self.counter}"

    def _var(self, name: str, comment: str) -> None:
        if name not in self.declared:
            self.declared.add(name)
            self.variables.append((name, comment))

    def _define(self, f: Formula, expr: str) -> str:
        if len(expr) <= 24 and " " not in expr:
            return expr  # a name or a constant: no define needed
        name = self._fresh("s")
        self.defines.append((name, expr, str(f)))
        return name

    def translate(self, formula: Formula) -> str:
        """Return ``sat(formula)``, translating its subformulas first (post-order)."""
        for f in formula.subformulas():
            if f not in self.sat:
                self.sat[f] = self._node(f)
        return self.sat[formula]

    def _node(self, f: Formula) -> str:
        s = self.sat
        if isinstance(f, Const):
            return "TRUE" if f.value else "FALSE"
        if isinstance(f, Prop):
            name = self.prop_name(f.name)
            if name not in self.defined:
                self._var(name, f"proposition {f.name}")
            return name
        if isinstance(f, Not):
            return self._define(f, f"!{s[f.arg]}")
        if isinstance(f, And):
            return self._define(f, "(" + " & ".join(s[a] for a in f.args) + ")")
        if isinstance(f, Or):
            return self._define(f, "(" + " | ".join(s[a] for a in f.args) + ")")
        if isinstance(f, Implies):
            return self._define(f, f"(!{s[f.left]} | {s[f.right]})")
        if isinstance(f, Iff):
            return self._define(f, f"({s[f.left]} <-> {s[f.right]})")
        if isinstance(f, Next):
            v = self._fresh("x")
            self._var(v, f"tableau: X of {f.arg}")
            self.trans.append(f"({v} <-> next({s[f.arg]}))")
            return v
        if isinstance(f, (Until, Finally)):
            left = s[f.left] if isinstance(f, Until) else "TRUE"
            right = s[f.right] if isinstance(f, Until) else s[f.arg]
            v = self._fresh("u")
            self._var(v, f"tableau: X of {f}")
            body = f"({right} | {v})" if left == "TRUE" else f"({right} | ({left} & {v}))"
            name = self._define(f, body)
            self.trans.append(f"({v} <-> next({name}))")
            if self.polarity.get(f, _BOTH) & _POS:  # a promise that must be kept
                self.justice.append(f"!{name} | {right}")
            return name
        if isinstance(f, Globally):
            w = self._fresh("g")
            self._var(w, f"tableau: X of {f}")
            name = self._define(f, f"({s[f.arg]} & {w})")
            self.trans.append(f"({w} <-> next({name}))")
            if self.polarity.get(f, _BOTH) & _NEG:  # its truth must not go unclaimed
                self.justice.append(f"!{s[f.arg]} | {w}")
            return name
        raise TypeError(f"cannot build a tableau of {type(f).__name__}")


_POS = 1
_NEG = 2
_BOTH = _POS | _NEG


def polarities(roots: list[Formula]) -> dict[Formula, int]:
    """Return the polarities each subformula occurs with under ``roots`` (all positive).

    A bit set: ``_POS`` when the subformula occurs under an even number of negations,
    ``_NEG`` under an odd number (the left of ``->`` counts as one, both sides of
    ``<->`` occur with both). Shared subformulas collect the polarities of all their
    occurrences.
    """
    pol: dict[Formula, int] = {}
    work: list[tuple[Formula, int]] = [(r, _POS) for r in roots]
    while work:
        f, p = work.pop()
        old = pol.get(f, 0)
        if old | p == old:
            continue
        pol[f] = old | p
        p = pol[f]
        flip = ((p & _POS) << 1) | ((p & _NEG) >> 1)
        if isinstance(f, Not):
            work.append((f.arg, flip))
        elif isinstance(f, Implies):
            work.extend([(f.left, flip), (f.right, p)])
        elif isinstance(f, Iff):
            work.extend([(f.left, _BOTH), (f.right, _BOTH)])
        else:
            work.extend((c, p) for c in f.children())
    return pol


def tableau(
    formula: Formula,
    prop_names: Mapping[str, str] | None = None,
    prefix: str = "hri_t",
    defined: frozenset[str] = frozenset(),
) -> Tableau:
    """Return the tableau of ``formula``: its models are the fair paths from ``init``.

    Parameters
    ----------
    formula : Formula
        The formula whose satisfiability is asked (for validity, pass its negation).
    prop_names : mapping of str to str, optional
        SMV variable name of each proposition (default: the proposition's own name).
    prefix : str
        Prefix of the tableau's own variable and define names.
    defined : frozenset of str
        SMV names of propositions the model defines itself (not declared as variables).

    Returns
    -------
    Tableau

    Examples
    --------
    >>> from hri_formal.ltl import parse
    >>> t = tableau(parse("G (a -> F b) & F a"))
    >>> t.invars, t.init
    (('hri_ts3',), ('hri_ts5',))
    >>> [expr for name, expr, text in t.defines]
    ['(b | hri_tu1)', '(!a | hri_ts2)', '(a | hri_tu4)']
    >>> t.justice
    ('!hri_ts2 | b', '!hri_ts5 | a')
    """
    names = dict(prop_names or {})
    builder = _Builder(prop_name=lambda p: names.get(p, p), prefix=prefix, defined=defined)
    invars: list[str] = []
    init: list[str] = []
    parts = top_conjuncts(formula)
    builder.polarity = polarities(parts)
    for c in parts:
        if isinstance(c, Globally):
            invars.append(builder.translate(c.arg))
        else:
            init.append(builder.translate(c))
    return Tableau(
        variables=tuple(builder.variables),
        defines=tuple(builder.defines),
        trans=tuple(builder.trans),
        invars=tuple(invars),
        init=tuple(init),
        justice=tuple(builder.justice),
    )
