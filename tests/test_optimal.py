"""The optimal engine: cheapest lassos for any LTL task, against an independent reference."""

import json
from fractions import Fraction

import pytest
from _support import grid_missions
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from hri_formal import NoPlanError, Workspace, grid_transition_system, parse, plan
from hri_formal.cli import app
from hri_formal.ltl import Lasso, holds
from hri_formal.ltl.buchi import buchi_automaton
from hri_formal.planning import choose_engine
from hri_formal.planning.reference import optimal_lasso
from hri_formal.planning.single import move_costs

TASKS = [
    "F (a & F (b & F c)) & G !obstacle",
    "(!b U a) & F b",
    "G F a & G F b & G !obstacle",
    "G F a & G (a -> X F b) & G !obstacle",
    "G F c & F (a & F b)",
]

FORMULAS = [
    *TASKS,
    "a U (b U c)",
    "F G a | G F (b & !c)",
    "X X a & G (a -> X !a)",
    "!(G F a) -> F G (b <-> c)",
    "(a U b) & (b U c) | G F c",
    "false",
    "true",
]


def system(cols, rows, obstacles=(), start=(0, 0), regions=None):
    ws = Workspace(cols, rows, obstacle_cells=frozenset(obstacles), regions=regions or {})
    return grid_transition_system(ws, start)


@settings(max_examples=30, deadline=None)
@given(st.sampled_from(FORMULAS), st.randoms(use_true_random=False))
def test_automaton_accepts_exactly_the_lassos_that_satisfy_the_formula(text, rng):
    f = parse(text)
    aut = buchi_automaton(f)
    for _ in range(30):
        n = rng.randint(1, 5)
        start = rng.randint(0, n - 1)
        word = [frozenset(p for p in "abc" if rng.random() < 0.4) for _ in range(n)]
        expected = holds(f, Lasso(tuple(word), start))
        assert aut.accepts_lasso(word[:start], word[start:]) == expected, (text, word, start)


def test_unsatisfiable_formula_has_an_empty_automaton_and_no_plan():
    assert not buchi_automaton(parse("G a & F !a")).states
    ts = system(3, 3, regions={"a": frozenset({(1, 1)})})
    with pytest.raises(NoPlanError, match="unsatisfiable"):
        plan(ts, parse("G a & F !a"), "optimal")


@st.composite
def tasks(draw):
    cols, rows, start, obstacles, goals, _final, free = draw(grid_missions(max_side=5))
    cells = draw(st.lists(st.sampled_from(free), min_size=3, max_size=3))
    regions = {name: frozenset({c}) for name, c in zip("abc", cells, strict=True)}
    ts = system(cols, rows, obstacles, start, regions)
    return ts, parse(draw(st.sampled_from(TASKS))), draw(st.sampled_from([1.0, 2.0, 0.5]))


@settings(max_examples=20, deadline=None)
@given(tasks())
def test_optimal_plans_cost_the_reference_optimum(data):
    ts, spec, weight = data
    best = optimal_lasso(ts, spec, Fraction(weight))
    if best is None:
        with pytest.raises(NoPlanError):
            plan(ts, spec, "optimal", weight=weight)
        return
    p = plan(ts, spec, "optimal", weight=weight)
    assert holds(spec, p.lasso(ts))  # the evaluator, independently of plan()'s own check
    assert Fraction(p.prefix_moves) + Fraction(weight) * p.loop_moves == best.cost
    assert p.cost == pytest.approx(float(best.cost))
    # The reference's own lasso satisfies the task too.
    assert holds(spec, Lasso(tuple(ts.labels(s) for s in best.path), best.loop_start))


def test_sequence_ends_staying_put_and_keeps_its_order():
    regions = {"a": frozenset({(4, 0)}), "b": frozenset({(0, 4)}), "c": frozenset({(4, 4)})}
    ts = system(5, 5, [(2, 1), (2, 2), (2, 3)], regions=regions)
    p = plan(ts, parse("F (a & F (b & F c)) & G !obstacle"))
    assert p.engine == "optimal"
    assert p.loop_moves == 1 and p.path[-1] == (4, 4)
    order = [p.path.index(c) for c in [(4, 0), (0, 4), (4, 4)]]
    assert order == sorted(order)
    assert p.prefix_moves == 4 + 8 + 4  # along the bottom, the diagonal way round, across


def test_weight_trades_prefix_against_loop():
    # A corridor: a near pair of regions far apart, a far pair side by side.
    regions = {"a": frozenset({(1, 0), (10, 0)}), "b": frozenset({(5, 0), (11, 0)})}
    ts = system(12, 2, [(x, 1) for x in range(12)], regions=regions)
    spec = parse("G F a & G F b & G !obstacle")
    near = plan(ts, spec, weight=1)
    assert (near.prefix_moves, near.loop_moves) == (1, 8)
    far = plan(ts, spec, weight=5)
    assert (far.prefix_moves, far.loop_moves) == (10, 2) and far.cost == 20
    assert optimal_lasso(ts, spec, 5).cost == 20


def test_auto_chooses_the_optimal_engine_outside_the_shortest_pattern():
    ts = system(4, 4)
    assert choose_engine(ts, parse("G F x1y1 & G F x3y3")) == "optimal"
    assert choose_engine(ts, parse("(!x1y1 U x2y2) & F x1y1")) == "optimal"
    assert choose_engine(ts, parse("F x1y1 & G !obstacle")) == "shortest"
    assert choose_engine(ts, parse("F x1y1 & G !obstacle"), "optimal") == "optimal"
    # On a reach / avoid / final-goal task both engines agree: the shortest plan, then stay.
    spec = parse("F x3y0 & F x0y3 & F G x3y3 & G !obstacle")
    ts = system(4, 4, [(1, 1), (2, 2)])
    for weight in (0.5, 1.0, 3.0):
        best = plan(ts, spec, "optimal", weight=weight)
        short = plan(ts, spec, "shortest", weight=weight)
        assert (
            (best.prefix_moves, best.loop_moves)
            == (short.moves, 1)
            == (short.moves, short.loop_moves)
        )
        assert best.cost == short.cost == short.moves + weight


@pytest.mark.parametrize("weight", [0, -1, float("nan"), float("inf")])
def test_bad_weight_is_refused(weight):
    with pytest.raises(ValueError, match="loop weight"):
        move_costs(weight)


def test_cli_plan_json_gives_prefix_loop_and_cost(tmp_path):
    sc = tmp_path / "patrol.yaml"
    sc.write_text(
        "name: patrol\nworkspace: {cols: 5, rows: 4, obstacles: [[2, 1], [2, 2]]}\n"
        "robots: [{id: r1, start: [0, 0]}]\ngoals: []\n"
        'spec: "G F x4y3 & G F x0y3 & G !obstacle"\n'
    )
    runner = CliRunner()
    res = runner.invoke(app, ["plan", str(sc), "--out", str(tmp_path / "o"), "--no-figures"])
    assert res.exit_code == 0, res.output
    entry = json.loads((tmp_path / "o" / "plan.json").read_text())["robots"]["r1"]
    assert entry["engine"] == "optimal"
    assert (entry["prefix_moves"], entry["loop_moves"]) == (3, 8)
    assert entry["moves"] == entry["prefix_moves"] == entry["loop_start"]
    assert entry["cost"] == 11 and entry["loop_weight"] == 1
    assert len(entry["path"]) == entry["prefix_moves"] + entry["loop_moves"]
    assert "r1: prefix 3 + loop 8 moves, cost 11 (optimal" in res.output
    bad = runner.invoke(app, ["plan", str(sc), "--out", str(tmp_path / "p"), "--loop-weight", "0"])
    assert bad.exit_code == 2 and "--loop-weight" in bad.output and "above 0" in bad.output
    assert not (tmp_path / "p").exists()


def test_the_optimum_is_over_product_lassos_as_documented():
    # README, "Plan cost": the start holds b and c, its neighbour a. The loop start -> a ->
    # start (cost 2) satisfies the task, but the automaton needs two rounds of it before its
    # state repeats, so the engine's optimum is prefix 2 + loop 1.
    regions = {"a": frozenset({(0, 0)}), "b": frozenset({(1, 0)}), "c": frozenset({(1, 0)})}
    ts = system(2, 2, [(1, 1)], start=(1, 0), regions=regions)
    spec = parse("F (a & F (b & F c)) & G !obstacle")
    p = plan(ts, spec)
    assert (p.prefix_moves, p.loop_moves) == (2, 1) and p.path == ((1, 0), (0, 0), (1, 0))
    assert optimal_lasso(ts, spec).cost == 3
    assert holds(spec, Lasso((ts.labels((1, 0)), ts.labels((0, 0))), 0))
