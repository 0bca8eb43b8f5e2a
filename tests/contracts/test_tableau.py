"""The symbolic tableau (checker/tableau.py) that proves contract checks.

A verdict "holds" of a contract check comes from the tableau alone, so these tests compare
it with NuSMV's own LTL algorithm (a different translation, in C) on random formulas, for
validity and satisfiability, over free and partly fixed words; and with the lasso
evaluator on the words NuSMV's counterexamples give.
"""

from __future__ import annotations

import itertools

from contracts_strategies import formulas
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hri_formal.checker import nusmv
from hri_formal.checker.tableau import tableau, top_conjuncts
from hri_formal.contracts.ltl_backend import Query, check, free_model, tableau_model
from hri_formal.ltl import (
    And,
    Finally,
    Globally,
    Implies,
    Lasso,
    Next,
    Not,
    Prop,
    Until,
    conj,
    holds,
    parse,
)
from hri_formal.ltl.parser import MAX_DEPTH

PROPS = ("a", "b", "c")


def _lassos() -> list[Lasso]:
    """Every lasso over {a, b} with at most 3 states (a sample of the words)."""
    sets = [frozenset(s) for k in range(3) for s in itertools.combinations(("a", "b"), k)]
    out = []
    for n in (1, 2, 3):
        for states in itertools.product(sets, repeat=n):
            out.extend(Lasso(tuple(states), loop) for loop in range(n))
    return out


def _nusmv_verdicts(queries: list[Query], fixed=None, fixed_props=()) -> list[bool]:
    """Whether each query's LTLSPEC holds, by NuSMV's own LTL algorithm (no tableau of ours)."""
    text, _ = free_model(queries, fixed, fixed_props)
    return [bool(r.holds) for r in nusmv.check_ltl(text, bmc_bound=0)]


def _tableau_verdicts(queries: list[Query], fixed=None, fixed_props=()) -> list[bool]:
    models = [tableau_model(q, fixed, fixed_props) for q in queries]
    return [empty for empty, _ in nusmv.fair_emptiness(models)]


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(formulas(max_leaves=6), min_size=12, max_size=12))
def test_tableau_agrees_with_nusmv_ltl_algorithm(fs) -> None:
    queries = [Query(f, "validity") for f in fs] + [Query(f, "satisfiability") for f in fs]
    assert _tableau_verdicts(queries) == _nusmv_verdicts(queries)


@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(formulas(max_leaves=6), min_size=8, max_size=8),
    st.lists(st.frozensets(st.sampled_from(["a", "b"])), min_size=1, max_size=4),
    st.integers(0, 3),
)
def test_tableau_agrees_with_nusmv_over_a_fixed_word(fs, states, loop) -> None:
    fixed = Lasso(tuple(states), min(loop, len(states) - 1))
    queries = [Query(f, "validity") for f in fs] + [Query(f, "satisfiability") for f in fs]
    assert _tableau_verdicts(queries, fixed, {"a"}) == _nusmv_verdicts(queries, fixed, {"a"})


@settings(max_examples=60, deadline=None)
@given(formulas(props=("a", "b"), max_leaves=8))
def test_top_conjuncts_keep_the_meaning(f) -> None:
    parts = top_conjuncts(f)
    for word in _lassos()[::7]:
        assert holds(f, word) == all(holds(p, word) for p in parts)


def test_top_level_always_becomes_an_invariant() -> None:
    t = tableau(parse("G (a -> F b) & !(G c -> F a)"))
    # G (a -> F b), and from the negated implication G c and !F a = G !a
    assert t.invars[1:] == ("c", "!a")
    assert t.init == ()
    assert t.justice == ("!hri_ts2 | b",)  # only F b has a promise to keep


def test_formula_as_deep_as_the_parser_allows() -> None:
    f = Prop("a")
    for i in range(MAX_DEPTH):
        f = Next(f) if i % 2 else Finally(f)
    t = tableau(f)
    assert len(t.trans) == MAX_DEPTH
    (r,) = check([Query(f, "satisfiability")])
    assert r.holds is True and holds(f, r.witness)


def test_shared_subformulas_are_translated_once() -> None:
    g = Until(Prop("a"), Prop("b"))
    t = tableau(And((Finally(g), Globally(Implies(Prop("c"), g)), Not(g))))
    assert sum("<-> next(" in c for c in t.trans) == 2  # one for U, one for F


@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(formulas(max_leaves=7), min_size=10, max_size=10))
def test_check_verdicts_and_traces(fs) -> None:
    """The whole portfolio: a proof from the tableau, a refutation the evaluator confirms."""
    results = check([Query(f, "validity") for f in fs], bmc_bound=2)
    truth = _nusmv_verdicts([Query(f, "validity") for f in fs])
    for f, r, expected in zip(fs, results, truth, strict=True):
        assert r.holds == expected, str(f)
        if r.holds:  # from proofs only: the complete check, or subsumption
            assert set(r.method.split("+")) <= {"bdd", "subsumption"}, r.method
        else:
            assert r.counterexample is not None
            assert not holds(f, r.counterexample)


def test_chain_of_128_is_proved_by_the_tableau_side() -> None:
    # NuSMV's own LTL algorithm needs 20 s of processor time or more here; the tableau
    # under a second: within 10 s only the tableau side of the race can answer.
    links = [Globally(Implies(Prop(f"p{i}"), Finally(Prop(f"p{i + 1}")))) for i in range(1, 128)]
    f = Implies(conj(links), Globally(Implies(Prop("p1"), Finally(Prop("p128")))))
    (r,) = check([Query(f, "validity")], timeout=10)
    assert r.holds is True and r.method == "bdd"


def test_wide_team_obligation_is_decided_by_nusmv_side() -> None:
    # The composition obligation of an 8-robot random mission: its tableau does not finish
    # in 30 s (14 goals, each a disjunction over 8 robots), NuSMV's LTL algorithm takes
    # about a second; within 15 s only NuSMV's side of the race can answer.
    from hri_formal.contracts.decomposition import decompose
    from hri_formal.scenario.random import random_scenario

    dec = decompose(random_scenario(1028))
    g = conj([dec.robots[r].contract.guarantees for r in dec.robots])
    (r,) = check([Query(Implies(g, dec.team_spec), "validity")], timeout=15)
    assert r.holds is True and r.method == "bdd"


def test_polarity_keeps_only_the_needed_promises() -> None:
    # F b under a negation needs no justice; G c in positive position needs none either.
    t = tableau(parse("F a & X !(F b) & X G c"))
    assert t.justice == ("!hri_ts2 | a",)
