"""Hypothesis strategies of the contract tests (small formulas: a check is a NuSMV call)."""

from __future__ import annotations

from hypothesis import strategies as st

from hri_formal.contracts import Contract
from hri_formal.ltl import FALSE, TRUE, And, Finally, Globally, Implies, Next, Not, Or, Prop, Until

PROPS = ("a", "b", "c")


def formulas(props: tuple[str, ...] = PROPS, max_leaves: int = 4) -> st.SearchStrategy:
    """Random LTL formulas over ``props`` with every temporal operator."""
    leaves = st.one_of(st.sampled_from([Prop(p) for p in props]), st.sampled_from([TRUE, FALSE]))

    def extend(children: st.SearchStrategy) -> st.SearchStrategy:
        return st.one_of(
            children.map(Not),
            children.map(Next),
            children.map(Finally),
            children.map(Globally),
            st.tuples(children, children).map(lambda ab: Until(*ab)),
            st.tuples(children, children).map(lambda ab: Implies(*ab)),
            st.tuples(children, children).map(lambda ab: And(ab)),
            st.tuples(children, children).map(lambda ab: Or(ab)),
        )

    return st.recursive(leaves, extend, max_leaves=max_leaves)


def contracts(max_leaves: int = 3) -> st.SearchStrategy:
    """Random LTL contracts."""
    return st.builds(Contract, formulas(max_leaves=max_leaves), formulas(max_leaves=max_leaves))
