"""The contract portfolio: quick falsification by bounded model checking, then BDDs.

A bounded search that finds no counterexample proves nothing: these tests make sure a
verdict "holds" only ever comes from the complete BDD check, and that every trace the
bounded search finds is a real counterexample (the evaluator agrees).
"""

from __future__ import annotations

import pytest
from contracts_strategies import formulas
from hypothesis import given, settings

from hri_formal.checker import nusmv
from hri_formal.contracts.ltl_backend import Query, check, free_model, is_valid
from hri_formal.ltl import Finally, Formula, Globally, Implies, Lasso, Prop, conj, holds, parse


def chain(n: int, valid: bool) -> Formula:
    """G(p1 -> F p2) & ... -> G(p1 -> F pn), without its middle link when not valid."""
    links = [Globally(Implies(Prop(f"p{i}"), Finally(Prop(f"p{i + 1}")))) for i in range(1, n)]
    if not valid:
        del links[len(links) // 2]
    return Implies(conj(links), Globally(Implies(Prop("p1"), Finally(Prop(f"p{n}")))))


@pytest.mark.parametrize("n", [4, 12])
def test_invalid_chain_refuted_by_bounded_model_checking(n: int) -> None:
    f = chain(n, valid=False)
    r = is_valid(f)
    assert r.holds is False
    assert r.method == "bmc"
    assert "bounded model checking" in r.message
    assert r.counterexample is not None
    assert not holds(f, r.counterexample)  # independent re-check


@pytest.mark.parametrize("n", [4, 12])
def test_valid_chain_proved_by_the_complete_check(n: int) -> None:
    r = is_valid(chain(n, valid=True))
    assert r.holds is True
    assert r.method == "bdd"
    assert r.counterexample is None


def late(k: int) -> Formula:
    """A formula whose counterexamples have !a at steps 0 .. k-1 and a at step k."""
    steps = [("X " * i) + "!a" for i in range(k)] + [("X " * k) + "a"]
    return parse("!(" + " & ".join(steps) + ")")


def test_counterexample_beyond_the_bound_is_found_by_the_complete_check() -> None:
    # Every lasso violating f has at least 7 states: none up to bound 3, yet f is not
    # valid. A portfolio that took "no bounded counterexample" for "holds" fails here.
    f = late(6)
    r = check([Query(f)], bmc_bound=3)[0]
    assert r.holds is False
    assert r.method == "bdd"
    assert r.counterexample is not None and not holds(f, r.counterexample)
    # With a bound that reaches it, the bounded search finds it itself.
    r = check([Query(f)], bmc_bound=8)[0]
    assert r.holds is False and r.method == "bmc"
    assert not holds(f, r.counterexample)


def test_raw_bounded_result_never_holds() -> None:
    text, _ = free_model([Query(late(5)), Query(parse("G a -> F a"))])
    short, valid = nusmv.check_ltl(text, bmc_bound=2)
    assert (short.holds, short.method) == (False, "bdd")  # beyond the bound: BDDs refute
    assert (valid.holds, valid.method) == (True, "bdd")
    assert valid.bmc_seconds > 0  # the bounded search ran first and found nothing


def test_satisfiability_witness_from_bounded_search() -> None:
    f = parse("F (a & X b) & G (b -> X !b)")
    r = check([Query(f, "satisfiability")])[0]
    assert r.holds is True and r.method == "bmc"
    assert r.witness is not None and holds(f, r.witness)


def test_unsatisfiable_is_only_decided_by_the_complete_check() -> None:
    r = check([Query(parse("G a & F !a"), "satisfiability")])[0]
    assert r.holds is False and r.method == "bdd"


def test_finite_witness_on_a_fixed_word_is_continued_in_the_model() -> None:
    # a at step 0 and b at step 2 of a fixed word looping from 1: "F a -> G !b" is refuted
    # by a finite prefix; its continuation must follow the fixed word's loop.
    fixed = Lasso((frozenset({"a"}), frozenset(), frozenset({"b"})), 1)
    f = parse("F a -> G !b")
    g = parse("G (a -> F b) & F a -> G c")
    r1, r2 = check([Query(f), Query(g)], fixed=fixed, fixed_props={"a", "b"})
    for formula, r in ((f, r1), (g, r2)):
        assert r.holds is False and r.method == "bmc"
        word = r.counterexample
        assert word is not None and not holds(formula, word)
        # The fixed propositions follow the fixed word along the counterexample.
        for k, step in enumerate(word.states):
            pos = k if k < len(fixed.states) else 1 + (k - 1) % 2
            assert step & {"a", "b"} == fixed.states[pos]


@pytest.mark.parametrize("text", ["X (a & false)", "b | true -> a", "true", "false"])
def test_constant_specifications_skip_the_bounded_search(text: str) -> None:
    # NuSMV's bounded checker aborts on specifications that simplify to a constant.
    f = parse(text)
    r = is_valid(f)
    assert r.method == "bdd"
    if r.holds is False:
        assert r.counterexample is not None and not holds(f, r.counterexample)


@settings(max_examples=25, deadline=None)
@given(formulas(max_leaves=5))
def test_portfolio_agrees_with_the_complete_check(f: Formula) -> None:
    quick, sat = check([Query(f), Query(f, "satisfiability")], bmc_bound=4)
    full, sat_full = check([Query(f), Query(f, "satisfiability")], bmc_bound=0)
    assert quick.holds == full.holds
    assert sat.holds == sat_full.holds
    if quick.holds:  # from proofs only: the complete check, or subsumption
        assert set(quick.method.split("+")) <= {"bdd", "subsumption"}, quick.method
    else:
        assert not holds(f, quick.counterexample)
    if sat.holds:
        assert holds(f, sat.witness)
    else:
        assert sat.method == "bdd"


def test_verify_json_names_the_engine_of_each_obligation(tmp_path) -> None:
    import json
    from pathlib import Path

    from typer.testing import CliRunner

    from hri_formal.cli import app

    scenario = Path(__file__).resolve().parents[2] / "scenarios" / "fig43_dropped_goal.yaml"
    res = CliRunner().invoke(app, ["verify", str(scenario), "--out", str(tmp_path)])
    assert res.exit_code == 1
    doc = json.loads((tmp_path / "verify.json").read_text())
    engines = {o["name"]: (o["verdict"], o["engine"]) for o in doc["obligations"]}
    assert engines["the guarantees imply the team specification"] == ("fails", "bmc")
    # A verdict "holds" comes from proofs only: the complete check, or subsumption.
    for verdict, engine in engines.values():
        if verdict == "holds":
            assert set(engine.split("+")) <= {"bdd", "subsumption"}, engine


# -- the resident pool of free variables (nusmv.falsify) -------------------------------------


def _pooled(f: Formula) -> tuple[str, dict[str, str]]:
    props = sorted(f.propositions())
    to_pool = {p: nusmv.pool_name(i) for i, p in enumerate(props)}
    from hri_formal.ltl import rename

    return rename(f, to_pool).to_smv(), {v: p for p, v in to_pool.items()}


@settings(max_examples=40, deadline=None)
@given(formulas(("a", "b", "c"), max_leaves=6))
def test_pool_falsifies_exactly_what_the_model_text_does(f: Formula) -> None:
    """The resident pool and the batch model's own bounded search find the same bound.

    Both solve the same SAT problems (free propositions, bounds 0 .. 3): a counterexample
    is found by one at bound k exactly when by the other, and each is a real one.
    """
    text, _ = free_model([Query(f)])
    by_text = nusmv.check_ltl(text, bmc_bound=3, bmc_budget=5.0, bdd=False)[0]
    spec, back = _pooled(f)
    by_pool = nusmv.falsify([spec], len(back), bmc_bound=3, bmc_budget=5.0)[0]
    assert (by_pool.holds, by_pool.bound) == (by_text.holds, by_text.bound)
    if by_pool.states is not None:
        assert by_pool.method == "bmc" and len(by_pool.states) == by_pool.bound + 1
        assert all(set(st) == set(back) for st in by_pool.states)  # the pool's used variables
        words = [frozenset(back[v] for v, x in st.items() if x == "TRUE") for st in by_pool.states]
        # A bounded path closes a loop where a state repeats, or any continuation violates f.
        lassos = [(words[:-1], k) for k in range(len(words) - 1) if words[k] == words[-1]]
        lassos.append((words, len(words) - 1))
        assert any(not holds(f, Lasso(tuple(w), k)) for w, k in lassos)


def test_pool_grows_and_shrinks_between_queries() -> None:
    """A query with more propositions than the pool loads a bigger one, and back."""
    wide = chain(12, valid=False)  # 12 propositions: a pool of 16
    narrow = parse("F a -> G a")  # 1 proposition: a pool of 8
    for f in (wide, narrow, wide):
        r = is_valid(f)
        assert r.holds is False and r.method == "bmc"
        assert r.counterexample is not None and not holds(f, r.counterexample)
        assert set().union(*r.counterexample.states) <= f.propositions()
    assert [nusmv.pool_size(n) for n in (0, 8, 9, 16, 17)] == [8, 8, 16, 16, 32]


def test_pool_crash_leaves_the_query_to_the_complete_check(monkeypatch) -> None:
    """A crash of NuSMV's bounded checker on the pool never costs an answer."""
    from hri_formal.errors import ModelCheckerError

    def crash(job: object, timeout: object) -> object:
        raise ModelCheckerError("NuSMV crashed (signal 6)")

    monkeypatch.setattr(nusmv._POOL, "run", crash)
    proved = is_valid(chain(4, valid=True))
    assert proved.holds is True and proved.method == "bdd"
    f = chain(4, valid=False)
    refuted = is_valid(f)
    assert refuted.holds is False and refuted.method == "bdd"
    assert refuted.counterexample is not None and not holds(f, refuted.counterexample)
