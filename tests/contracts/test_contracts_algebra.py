"""The contract algebra: known answers of each operation and property tests of its laws."""

from __future__ import annotations

import pytest
from contracts_strategies import contracts, formulas
from hypothesis import given, settings

from hri_formal.contracts import (
    Contract,
    compose,
    conjoin,
    equivalent,
    is_compatible,
    is_consistent,
    merge,
    quotient,
    refines,
)
from hri_formal.errors import SpecSyntaxError
from hri_formal.ltl import Implies, Or, holds, parse

LAWS = settings(max_examples=40, deadline=None)


# -- construction and identity ------------------------------------------------------------


def test_contract_accepts_text_and_formulas() -> None:
    c = Contract("G !b", parse("F a"))
    assert c.assumptions == parse("G !b")
    assert c.guarantees == parse("F a")
    assert c.saturated == Implies(parse("G !b"), parse("F a"))


def test_saturation_is_idempotent_and_keeps_equality() -> None:
    c = Contract("p", "q")
    assert c.saturate().saturated == c.saturated
    assert c.saturate() == c
    assert hash(c.saturate()) == hash(c)
    assert Contract("true", "q").saturated == parse("q")


def test_bad_text_raises_syntax_error() -> None:
    with pytest.raises(SpecSyntaxError):
        Contract("G (a", "b")
    with pytest.raises(TypeError):
        Contract(3, "b")


def test_equality_with_foreign_types_is_not_implemented() -> None:
    c = Contract("a", "b")
    assert c.__eq__("a") is NotImplemented
    assert c != ("a", "b")
    assert (c == 3) is False
    with pytest.raises(TypeError):
        c * 3  # noqa: B018
    with pytest.raises(TypeError):
        c <= 3  # noqa: B015


# -- known answers ------------------------------------------------------------------------


def test_composition_formula() -> None:
    c = Contract("a", "b") * Contract("b", "c")
    g = parse("(a -> b) & (b -> c)")
    assert c.guarantees == g
    assert c.assumptions == parse("a & b | !((a -> b) & (b -> c))")
    assert compose(Contract("a", "b"), Contract("b", "c")) == c


def test_composition_discharges_assumptions() -> None:
    # The second component provides what the first assumes: the composite needs only a.
    c = Contract("G req", "F done") * Contract("true", "G req")
    assert refines(Contract("true", "F done & G req"), c).holds is True
    assert bool(equivalent(c, Contract("true", "F done & G req")))


def test_conjunction_and_merge_formulas() -> None:
    c1, c2 = Contract("a", "b"), Contract("c", "d")
    assert (c1 & c2) == conjoin(c1, c2)
    assert conjoin(c1, c2).assumptions == parse("a | c")
    assert conjoin(c1, c2).guarantees == parse("(a -> b) & (c -> d)")
    assert merge(c1, c2).assumptions == parse("a & c")
    assert merge(c1, c2).guarantees == parse("(a -> b) & (c -> d)")
    assert c1.merge(c2) == merge(c1, c2)


def test_quotient_known_answer() -> None:
    # Spec: under G e, promise F x & F y. The part at hand promises F x (no assumption).
    spec = Contract("G e", "F x & F y")
    part = Contract("true", "F x")
    q = spec / part
    assert q == quotient(spec, part)
    assert q.assumptions == parse("G e & F x")
    assert bool(part * q <= spec)
    # What is left to do is F y under the spec's assumption: that refines the quotient.
    assert bool(Contract("G e", "F y") <= q)


@pytest.mark.parametrize(
    ("c1", "c2", "expected"),
    [
        (("a", "b & c"), ("a & d", "b"), True),  # assume less, promise more
        (("a & d", "b"), ("a", "b"), False),  # assumes more
        (("a", "b"), ("a", "b & c"), False),  # promises less
        (("G !o", "F g & G !x"), ("G !o & G p", "F g"), True),
        (("true", "G F a"), ("true", "F G a"), False),
        (("false", "false"), ("true", "true"), False),
        (("true", "true"), ("false", "false"), True),
    ],
)
def test_refinement_known_answers(c1: tuple[str, str], c2: tuple[str, str], expected: bool) -> None:
    a, b = Contract(*c1), Contract(*c2)
    r = a <= b
    assert r.holds is expected
    assert (b >= a).holds is expected
    assert len(r.parts) == 2
    if not expected:
        failing = next(p for p in r.parts if p.holds is False)
        assert r.counterexample is failing.counterexample is not None
        implication = (
            Implies(b.assumptions, a.assumptions)
            if "assumptions" in failing.question
            else Implies(a.saturated, b.saturated)
        )
        assert not holds(implication, r.counterexample)


def test_consistency_and_compatibility() -> None:
    assert is_consistent(Contract("G a", "F b")).holds is True
    r = Contract("G a", "F !a").is_consistent()
    assert r.holds is False  # A & (A -> G) = G a & F !a
    assert is_compatible(Contract("G a & F !a", "b")).holds is False
    ok = Contract("G F a", "b").is_compatible()
    assert ok.holds is True and holds(parse("G F a"), ok.witness)


# -- laws ---------------------------------------------------------------------------------


@LAWS
@given(contracts())
def test_refinement_is_reflexive(c: Contract) -> None:
    assert (c <= c).holds is True


def _weaken(c: Contract, extra_a, extra_g) -> Contract:
    """A contract that ``c`` refines: stronger assumption, weaker saturated guarantee."""
    return Contract(c.assumptions & extra_a, Or((c.saturated, extra_g)))


def _strengthen(c: Contract, extra_a, extra_g) -> Contract:
    """A contract that refines ``c``: weaker assumption, stronger promise."""
    return Contract(Or((c.assumptions, extra_a)), c.saturated & extra_g)


@LAWS
@given(
    contracts(),
    formulas(max_leaves=2),
    formulas(max_leaves=2),
    formulas(max_leaves=2),
    formulas(max_leaves=2),
)
def test_refinement_is_transitive(c1: Contract, x1, y1, x2, y2) -> None:
    c2 = _weaken(c1, x1, y1)
    c3 = _weaken(c2, x2, y2)
    assert (c1 <= c2).holds is True
    assert (c2 <= c3).holds is True
    assert (c1 <= c3).holds is True


@LAWS
@given(contracts(), contracts(), contracts())
def test_refinement_is_transitive_on_random_triples(
    c1: Contract, c2: Contract, c3: Contract
) -> None:
    if (c1 <= c2).holds and (c2 <= c3).holds:
        assert (c1 <= c3).holds is True


@LAWS
@given(contracts(), contracts())
def test_composition_is_commutative(c1: Contract, c2: Contract) -> None:
    assert equivalent(c1 * c2, c2 * c1).holds is True


@LAWS
@given(contracts(max_leaves=2), contracts(max_leaves=2), contracts(max_leaves=2))
def test_composition_is_associative(c1: Contract, c2: Contract, c3: Contract) -> None:
    assert equivalent((c1 * c2) * c3, c1 * (c2 * c3)).holds is True


@LAWS
@given(contracts(), contracts(), formulas(max_leaves=2), formulas(max_leaves=2))
def test_composition_is_monotone_under_refinement(c1: Contract, c2: Contract, x, y) -> None:
    c1r = _strengthen(c1, x, y)
    assert (c1r <= c1).holds is True
    assert (c1r * c2 <= c1 * c2).holds is True


@LAWS
@given(contracts(), contracts())
def test_quotient_law(c: Contract, c2: Contract) -> None:
    assert (c2 * (c / c2) <= c).holds is True


@LAWS
@given(contracts(), contracts())
def test_conjunction_is_a_lower_bound(c1: Contract, c2: Contract) -> None:
    meet = c1 & c2
    assert (meet <= c1).holds is True
    assert (meet <= c2).holds is True


@LAWS
@given(contracts(), contracts())
def test_merge_refines_neither_assumption_side_but_keeps_both_promises(
    c1: Contract, c2: Contract
) -> None:
    m = merge(c1, c2)
    # Under both assumptions, both saturated guarantees hold.
    from hri_formal.contracts import is_valid

    assert is_valid(Implies(m.assumptions & m.saturated, c1.saturated & c2.saturated)).holds is True


@LAWS
@given(contracts(), contracts(), formulas(max_leaves=2), formulas(max_leaves=2))
def test_quotient_is_the_largest_solution(c: Contract, c2: Contract, x, y) -> None:
    """Every C' with C2 * C' <= C refines C / C2 (candidates built near the quotient, so
    that the premise holds for a good share of the examples)."""
    candidate = Contract(c.assumptions & c2.saturated & x, Or((c.saturated, y)))
    if (c2 * candidate <= c).holds:
        assert (candidate <= c / c2).holds is True
