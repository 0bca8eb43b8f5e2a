"""Validity queries split into small ones: one implication per conjunct of the consequent.

An implication :math:`A \\to C_1 \\wedge \\dots \\wedge C_m` is valid exactly when every
:math:`A \\to C_i` is. The contracts of a team make such queries with dozens of conjuncts on
each side (every robot's guarantee, every team goal), most of them about propositions
that the conjunct :math:`C_i` at hand never mentions; one model of all of them is hard
for NuSMV (minutes for eight robots with final goals), while the parts are small.

Each part keeps the conjuncts of :math:`A` that share a proposition with :math:`C_i`,
directly or through other kept conjuncts (its cone). Proving the smaller implication
proves the part: dropping a conjunct of an antecedent only assumes less. A refutation of
it may not refute the part (the dropped conjuncts may be false on its counterexample), so
a part refuted with a smaller antecedent is checked again with the whole of :math:`A`
(:attr:`Part.full`). A part whose :math:`C_i` is itself a conjunct of :math:`A` is valid
by propositional logic alone (:attr:`Part.subsumed`): no model checker is needed.
"""

from __future__ import annotations

from dataclasses import dataclass

from hri_formal.ltl.ast import TRUE, And, Formula, Implies

__all__ = ["Part", "conjuncts", "split"]


@dataclass(frozen=True)
class Part:
    """One conjunct of a validity query's consequent, with the antecedent it needs.

    Attributes
    ----------
    formula : Formula
        The implication to check: the cone of the antecedent, then the conjunct.
    full : Formula
        The same conjunct implied by the whole antecedent (what a refutation of
        ``formula`` must be checked against when they differ).
    reduced : bool
        Whether ``formula`` dropped conjuncts of the antecedent.
    subsumed : bool
        Whether the conjunct is one of the antecedent's (the part is valid).
    """

    formula: Formula
    full: Formula
    reduced: bool
    subsumed: bool


def conjuncts(formula: Formula) -> tuple[Formula, ...]:
    """Return the operands of a conjunction (``formula`` itself otherwise; none for true)."""
    if formula == TRUE:
        return ()
    return formula.args if isinstance(formula, And) else (formula,)


def _cone(
    antecedent: tuple[Formula, ...],
    props_of: list[frozenset[str]],
    by_prop: dict[str, list[int]],
    target: Formula,
) -> tuple[Formula, ...]:
    """Return the conjuncts linked to ``target`` by shared propositions, in their order.

    ``props_of[i]``: the propositions of ``antecedent[i]``; ``by_prop``: the conjuncts of
    each proposition. Conjuncts without propositions (constants) are always kept.
    """
    kept = [not p for p in props_of]
    todo = list(target.propositions())
    seen = set(todo)
    while todo:
        for i in by_prop.get(todo.pop(), ()):
            if not kept[i]:
                kept[i] = True
                new = props_of[i] - seen
                seen |= new
                todo.extend(new)
    return tuple(a for a, k in zip(antecedent, kept, strict=True) if k)


def split(formula: Formula) -> list[Part] | None:
    """Split a validity query into its parts (see the module documentation).

    Parameters
    ----------
    formula : Formula
        An implication ``A -> C``, or any formula (read as ``true -> formula``).

    Returns
    -------
    list of Part or None
        One part per conjunct of the consequent, in order; None when splitting gains
        nothing (a single conjunct that needs the whole antecedent).

    Examples
    --------
    >>> from hri_formal.ltl import parse
    >>> [str(p.formula) for p in split(parse("G a & F b & G c -> F b & F (a & c)"))]
    ['F b -> F b', 'G a & G c -> F (a & c)']
    >>> [p.subsumed for p in split(parse("G a & F b & G c -> F b & F (a & c)"))]
    [True, False]
    """
    if isinstance(formula, Implies):
        left: Formula = formula.left
        antecedent, consequent = conjuncts(formula.left), conjuncts(formula.right)
    else:
        left, antecedent, consequent = TRUE, (), conjuncts(formula)
    if not consequent:
        return None
    props_of = [frozenset(a.propositions()) for a in antecedent]
    by_prop: dict[str, list[int]] = {}
    for i, props in enumerate(props_of):
        for p in props:
            by_prop.setdefault(p, []).append(i)
    members = set(antecedent)
    parts = []
    cones = [_cone(antecedent, props_of, by_prop, c) for c in consequent]
    if len(consequent) == 1 and len(cones[0]) == len(antecedent) and consequent[0] not in members:
        return None  # checked as it is: nothing to gain
    for c, cone in zip(consequent, cones, strict=True):
        full = Implies(left, c) if antecedent else c
        # The cone's conjuncts are distinct conjuncts of a conjunction: no conj() needed.
        small = c if not cone else Implies(cone[0] if len(cone) == 1 else And(cone), c)
        parts.append(Part(small, full, len(cone) < len(antecedent), c in members))
    return parts
