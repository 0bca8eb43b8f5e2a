"""The LTL decision procedure: known answers, soundness against brute force, time-outs."""

from __future__ import annotations

import itertools
import math

import pytest
from contracts_strategies import formulas
from hypothesis import given, settings
from hypothesis import strategies as st

from hri_formal.checker import nusmv
from hri_formal.contracts import ltl_backend
from hri_formal.contracts.ltl_backend import Query, check, free_model, is_satisfiable, is_valid
from hri_formal.contracts.result import CheckResult, lasso_json
from hri_formal.errors import CheckTimeout
from hri_formal.ltl import Lasso, holds, parse

VALID = [
    "G a -> F a",
    "G (a -> F b) & G (b -> F c) -> G (a -> F c)",
    "!(F a) <-> G !a",
    "a U b -> F b",
    "X (a & b) <-> X a & X b",
    "G F a & G (a -> X b) -> G F b",
    "F G a -> G F a",
    "true",
    "a | !a",
]
INVALID = [
    "F a -> G a",
    "G F a -> F G a",
    "F a & F b -> F (a & b)",
    "G (a -> F b) -> G (b -> F a)",
    "a U b",
    "false",
    "X a -> a",
]


@pytest.mark.parametrize("text", VALID)
def test_valid_formulas_hold(text: str) -> None:
    r = is_valid(parse(text))
    assert r.holds is True
    assert r.counterexample is None
    assert bool(r)


@pytest.mark.parametrize("text", INVALID)
def test_invalid_formulas_fail_with_a_counterexample(text: str) -> None:
    f = parse(text)
    r = is_valid(f)
    assert r.holds is False
    assert r.counterexample is not None
    # Independent re-check, here too: the word violates the formula.
    assert not holds(f, r.counterexample)
    # Every proposition at every step, loop marked.
    doc = lasso_json(r.counterexample, r.propositions)
    assert doc["loop_start"] == r.counterexample.loop_start
    assert all(set(step) == f.propositions() for step in doc["steps"])


@pytest.mark.parametrize(
    ("text", "sat"),
    [
        ("G a & F !a", False),
        ("G F a & F G !b", True),
        ("a & X !a & G (a -> X a)", False),
        ("a U (b & !a)", True),
    ],
)
def test_satisfiability_with_witness(text: str, sat: bool) -> None:
    f = parse(text)
    r = is_satisfiable(f)
    assert r.holds is sat
    if sat:
        assert r.witness is not None and holds(f, r.witness)
    else:
        assert r.witness is None and r.counterexample is None


def test_batch_answers_in_order() -> None:
    qs = [
        Query(parse("G a -> a")),
        Query(parse("a -> G a")),
        Query(parse("G a & F !a"), "satisfiability"),
    ]
    rs = check(qs)
    assert [r.holds for r in rs] == [True, False, False]
    assert rs[1].question == "valid: a -> G a"


def test_reserved_proposition_names_are_renamed() -> None:
    # "next", "case" and "A" are NuSMV keywords.
    f = parse("G (next -> F case) & G next -> G F case")
    text, names = free_model([Query(f)])
    assert "hri_p_next : boolean" in text and names["hri_p_case"] == "case"
    assert is_valid(f).holds is True
    r = is_valid(parse("F A -> G A"))
    assert r.holds is False and r.propositions == ("A",)
    assert not holds(parse("F A -> G A"), r.counterexample)


def test_free_model_is_readable() -> None:
    text, _ = free_model([Query(parse("G a -> F b"))])
    assert "a : boolean;  -- free: proposition a" in text
    assert "LTLSPEC\n  (G a -> F b)" in text
    assert "\nINIT" not in text and "\nTRANS" not in text  # free: nothing constrains the words


def test_fixed_word_with_free_environment() -> None:
    # g is fixed to the word (!g, then g for ever); o is free.
    word = Lasso((frozenset(), frozenset({"g"})), 1)
    ok, bad = check(
        [Query(parse("G !o -> F g")), Query(parse("F g -> G !o"))], fixed=word, fixed_props={"g"}
    )
    assert ok.holds is True
    assert bad.holds is False
    assert any("o" in s for s in bad.counterexample.states)
    # The counterexample's g follows the fixed word.
    cex = bad.counterexample
    assert not holds(parse("F g -> G !o"), cex)


def test_timeout_is_unknown_never_true(monkeypatch: pytest.MonkeyPatch) -> None:
    def slow(*args: object, **kwargs: object) -> list[object]:
        raise CheckTimeout("NuSMV did not finish within 0.01 s")

    for entry in ("check_ltl", "falsify", "check_ltl_race"):  # every check NuSMV makes
        monkeypatch.setattr(ltl_backend.nusmv, entry, slow)
    r = is_valid(parse("G a -> F a"), timeout=0.01)
    assert r.holds is None and r.unknown and r.verdict == "unknown"
    with pytest.raises(CheckTimeout):
        bool(r)


def test_real_timeout_is_unknown() -> None:
    # 1 ms is less than NuSMV needs to build any model.
    r = is_valid(parse("G (a -> F b) & G (b -> F c) -> G (a -> F c)"), timeout=0.001)
    assert r.holds is None
    assert is_valid(parse("G a -> F a")).holds is True  # the worker is replaced


def _all_lassos(props: tuple[str, ...], max_len: int):
    letters = [
        frozenset(c) for n in range(len(props) + 1) for c in itertools.combinations(props, n)
    ]
    for n in range(1, max_len + 1):
        for states in itertools.product(letters, repeat=n):
            for loop in range(n):
                yield Lasso(states, loop)


SMALL = list(_all_lassos(("a", "b"), 3))


@settings(max_examples=40, deadline=None)
@given(formulas(("a", "b"), max_leaves=5))
def test_verdicts_agree_with_brute_force(f) -> None:
    """Sound both ways on small words: a 'valid' verdict has no small counterexample, and
    a small counterexample means NuSMV refutes (with a counterexample that re-checks)."""
    r = is_valid(f)
    small_cex = next((w for w in SMALL if not holds(f, w)), None)
    if r.holds:
        assert small_cex is None, f"NuSMV says {f} is valid; {small_cex} violates it"
    else:
        assert r.holds is False and r.counterexample is not None
        assert not holds(f, r.counterexample)
    if small_cex is not None:
        assert r.holds is False


def test_check_result_combines() -> None:
    from hri_formal.contracts.result import combine

    t = CheckResult("t", True, 0.1)
    f = CheckResult("f", False, 0.2, ("a",), Lasso((frozenset({"a"}),), 0))
    u = CheckResult("u", None, 0.3, message="time-out")
    assert combine("x", [t, t]).holds is True
    assert combine("x", [t, u]).holds is None
    c = combine("x", [u, f, t])
    assert c.holds is False and c.counterexample == f.counterexample
    assert c.seconds == pytest.approx(0.6)


def test_default_timeout_is_finite() -> None:
    assert nusmv.DEFAULT_TIMEOUT > 0


def _at(word: Lasso, i: int) -> frozenset[str]:
    if i < len(word.states):
        return word.states[i]
    period = len(word.states) - word.loop_start
    return word.states[word.loop_start + (i - word.loop_start) % period]


def _product(w1: Lasso, w2: Lasso) -> Lasso:
    """The pointwise union of two lassos, as one lasso."""
    prefix = max(w1.loop_start, w2.loop_start)
    p1, p2 = len(w1.states) - w1.loop_start, len(w2.states) - w2.loop_start
    period = p1 * p2 // math.gcd(p1, p2)
    return Lasso(tuple(_at(w1, i) | _at(w2, i) for i in range(prefix + period)), prefix)


FREE_O = list(_all_lassos(("o",), 3))


@settings(max_examples=30, deadline=None)
@given(formulas(("g", "o"), max_leaves=5), st.sampled_from(list(_all_lassos(("g",), 3))))
def test_fixed_word_verdicts_agree_with_brute_force(f, fixed: Lasso) -> None:
    """With g fixed to a lasso and o free: 'valid' means every small o-word satisfies f."""
    (r,) = check([Query(f)], fixed=fixed, fixed_props={"g"})
    small_cex = next((w for w in FREE_O if not holds(f, _product(fixed, w))), None)
    if r.holds:
        assert small_cex is None, f"{f} said valid on {fixed}; o-word {small_cex} violates it"
    else:
        assert r.holds is False and not holds(f, r.counterexample)
        # The counterexample follows the fixed word on g.
        for i, s in enumerate(r.counterexample.states):
            assert ("g" in s) == ("g" in _at(fixed, i))
    if small_cex is not None:
        assert r.holds is False
