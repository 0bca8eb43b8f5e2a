"""Validity queries checked part by part (hri_formal.contracts.split).

Splitting ``A -> C1 & ... & Cm`` into ``A' -> Ci`` (A' the conjuncts of A that Ci needs)
must never change a verdict: these tests compare it with the whole query checked at once,
and make it fail where each rule would be wrong (a part refuted only for want of a
dropped conjunct, a subsumption that is not one).
"""

from __future__ import annotations

from contracts_strategies import formulas
from hypothesis import given, settings
from hypothesis import strategies as st

from hri_formal.contracts import ltl_backend
from hri_formal.contracts.decomposition import verify_scenario
from hri_formal.contracts.ltl_backend import Query, check
from hri_formal.contracts.split import split
from hri_formal.ltl import Formula, Implies, conj, holds, parse
from hri_formal.scenario.random import random_scenario


def _whole(f: Formula):
    """The verdict on ``f`` checked as one query (no splitting)."""
    return ltl_backend._check_batch([Query(f)], 60.0, None, (), "test", 4, 0.1)[0]


def test_each_part_keeps_the_conjuncts_its_propositions_reach() -> None:
    f = parse("G a & G (a -> b) & F c & G d -> F b & G d & F (c & e)")
    parts = split(f)
    assert parts is not None
    assert [str(p.formula) for p in parts] == [
        "G a & G (a -> b) -> F b",  # b reaches G (a -> b), and through a, G a
        "G d -> G d",
        "F c -> F (c & e)",
    ]
    assert [p.subsumed for p in parts] == [False, True, False]
    assert all(p.reduced for p in parts)
    assert all(p.full == Implies(f.left, c) for p, c in zip(parts, f.right.args, strict=True))


def test_nothing_to_split() -> None:
    assert split(parse("G (a -> F b) & G b -> F a")) is None  # one conjunct, all needed
    assert split(parse("F a -> G a")) is None
    assert split(parse("a -> true")) is None


def test_a_part_refuted_without_a_dropped_conjunct_is_checked_again() -> None:
    # The conjuncts about c make the antecedent unsatisfiable, so the query is valid; but
    # they share no proposition with F a, so the part drops them and is refuted alone.
    f = parse("G c & F !c -> F a & F b")
    assert [str(p.formula) for p in split(f)] == ["F a", "F b"]
    r = check([Query(f)])[0]
    assert r.holds is True and r.method == "bdd"


def test_a_failing_part_gives_a_counterexample_of_the_whole_query() -> None:
    f = parse("G a & F b -> F b & G (a -> X b)")
    r = check([Query(f)])[0]
    assert r.holds is False
    assert r.counterexample is not None and not holds(f, r.counterexample)
    assert "G (a -> X b)" in r.message


def test_subsumption_needs_the_very_conjunct() -> None:
    # F b is not a conjunct of G b & c (it is implied, but only the checker knows it).
    parts = split(parse("G b & c -> F b & c"))
    assert parts is not None and [p.subsumed for p in parts] == [False, True]
    r = check([Query(parse("G b & c -> F b & c"))])[0]
    assert r.holds is True and r.method == "bdd+subsumption"


@settings(max_examples=30, deadline=None)
@given(
    st.lists(formulas(("a", "b", "c", "d"), max_leaves=3), min_size=1, max_size=4),
    st.lists(formulas(("a", "b", "c", "d"), max_leaves=3), min_size=1, max_size=3),
)
def test_split_verdicts_equal_the_whole_query(left: list[Formula], right: list[Formula]) -> None:
    f = Implies(conj(left), conj(right))
    by_parts = check([Query(f)])[0]
    whole = _whole(f)
    assert by_parts.holds == whole.holds
    if by_parts.holds is False:
        assert by_parts.counterexample is not None and not holds(f, by_parts.counterexample)
    if by_parts.holds:
        assert "bmc" not in by_parts.method.split("+")


def test_parts_shared_by_queries_are_checked_once(monkeypatch) -> None:
    asked: list[int] = []
    batch = ltl_backend._check_batch

    def counting(queries, *args):
        asked.append(len(queries))
        return batch(queries, *args)

    monkeypatch.setattr(ltl_backend, "_check_batch", counting)
    shared = "G (a -> F b)"
    queries = [Query(parse(f"{shared} & G c -> F c & {x}")) for x in ("G (a -> F b)", "F c")]
    queries.append(Query(parse(f"{shared} & G c -> G (a -> F b) & (F c | G d)")))
    results = check(queries)
    assert all(r.holds for r in results)
    # "G c -> F c" twice, "G c -> F c | G d" once; the rest by subsumption.
    assert asked == [2]


def test_eight_robots_with_final_goals_verify_part_by_part() -> None:
    # Checked whole, the composition of this decomposition took NuSMV more than 120 s.
    # Part by part, the whole verification takes about 3 s.
    v = verify_scenario(random_scenario(2003, final_goals=8), timeout=60)
    assert v.all_hold, [(o.name, o.result.message) for o in v.obligations if not o.holds]
    composition = next(o for o in v.obligations if o.kind == "composition")
    assert composition.result.method == "bdd+subsumption"
    assert composition.result.message.startswith("proved part by part: 25 implications")


def test_queries_sharing_a_refuted_part_are_each_checked_whole() -> None:
    # Both queries reduce to the part "F a" (refuted), but only the first is valid (its
    # antecedent is unsatisfiable): each must be checked again with its own antecedent.
    valid, invalid = parse("G c & F !c -> F a"), parse("G d -> F a")
    for order in ((valid, invalid), (invalid, valid)):
        results = check([Query(f) for f in order])
        assert [r.holds for r in results] == [f is valid for f in order]
        for f, r in zip(order, results, strict=True):
            if not r.holds:
                assert r.counterexample is not None and not holds(f, r.counterexample)


@settings(max_examples=20, deadline=None)
@given(
    st.lists(formulas(("a", "b", "c"), max_leaves=3), min_size=1, max_size=3),
    st.lists(formulas(("a", "b", "c"), max_leaves=3), min_size=1, max_size=3),
    st.lists(formulas(("a", "b", "c"), max_leaves=3), min_size=1, max_size=2),
)
def test_split_verdicts_in_a_batch_equal_each_query_alone(
    left1: list[Formula], left2: list[Formula], right: list[Formula]
) -> None:
    # Two queries with the same consequent share parts; their antecedents differ.
    fs = [Implies(conj(left1), conj(right)), Implies(conj(left2), conj(right))]
    batch = check([Query(f) for f in fs])
    for f, r in zip(fs, batch, strict=True):
        assert r.holds == _whole(f).holds, str(f)
        if r.holds is False:
            assert r.counterexample is not None and not holds(f, r.counterexample)
