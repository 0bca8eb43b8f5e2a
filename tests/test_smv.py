import os

import networkx as nx
import pytest
from _support import GOLDEN, SCENARIOS

from hri_formal.checker import nusmv
from hri_formal.checker.smv import ltl_model, satisfying_states
from hri_formal.core.transition import TransitionSystem, grid_transition_system
from hri_formal.core.workspace import Workspace
from hri_formal.ltl import parse
from hri_formal.planning import build_model, plan
from hri_formal.planning.team import robot_model
from hri_formal.scenario import load_scenario


def _enum_system():
    g = nx.DiGraph(
        [("dock", "hall"), ("hall", "lab"), ("lab", "hall"), ("hall", "dock"), ("lab", "lab")]
    )
    labels = {"dock": {"home"}, "hall": set(), "lab": {"sample"}}
    return TransitionSystem(
        g, "dock", lambda s: frozenset(labels[s]), frozenset({"home", "sample"})
    )


def cases():
    return {
        "fig43_r1_shortest.smv": robot_model(
            load_scenario(SCENARIOS / "fig43.yaml"), "r1", "shortest"
        ).text,
        "fig43_r1_ltl.smv": robot_model(load_scenario(SCENARIOS / "fig43.yaml"), "r1", "ltl").text,
        "demo_r1_shortest.smv": robot_model(load_scenario(SCENARIOS / "demo.yaml"), "r1").text,
        "enum_ltl.smv": ltl_model(
            _enum_system(), parse("G F sample & G F home"), "enumerated states"
        ).text,
        "enum_optimal.smv": build_model(
            _enum_system(), parse("G F sample & G F home"), "optimal", "enumerated states"
        ).text,
    }


@pytest.mark.parametrize("name", sorted(cases()))
def test_golden(name):
    text = cases()[name]
    path = GOLDEN / name
    if os.environ.get("HRI_UPDATE_GOLDEN"):
        path.write_text(text)
    assert path.exists(), f"golden file {path} missing: run with HRI_UPDATE_GOLDEN=1"
    assert text == path.read_text(), f"generated SMV differs from {path}"


def test_golden_models_check():
    c = cases()
    (res,) = nusmv.check_ltl(c["fig43_r1_ltl.smv"])
    assert res.holds is False  # a counterexample = a plan exists
    path = nusmv.shortest_path_to(c["fig43_r1_shortest.smv"], "hri_done")
    assert path.found and len(path.states) == 3
    (res,) = nusmv.check_ltl(c["enum_ltl.smv"])
    assert res.holds is False
    visited = {s["state"] for s in res.states[res.loop_start :]}
    assert {"s_lab", "s_dock"} <= visited


def test_grid_label_expressions_are_exact():
    """Every label DEFINE denotes exactly its cells (checked by NuSMV, cell by cell)."""
    ws = Workspace(
        7,
        6,
        obstacle_cells=frozenset(
            {
                (0, 0),
                (1, 0),
                (2, 0),
                (6, 5),
                (3, 3),
                (3, 4),
                (4, 3),
                (4, 4),
                (0, 2),
                (1, 2),
                (2, 2),
                (3, 2),
                (4, 2),
                (5, 2),
                (6, 2),
            }
        ),
    )
    ts = grid_transition_system(ws, (5, 5))
    spec = parse("G !obstacle")
    model = ltl_model(ts, spec)
    obstacles = satisfying_states(ts, parse("obstacle"))
    assert obstacles == ws.obstacles
    body = model.text.split("LTLSPEC")[0]
    checks = "\n".join(
        f"LTLSPEC G ((x = {x} & y = {y}) -> {'' if c_in else '!'}obstacle)"
        for (x, y) in ws.cells()
        for c_in in [(x, y) in obstacles]
    )
    results = nusmv.check_ltl(body + checks)
    assert len(results) == ws.cols * ws.rows
    assert all(r.holds for r in results)


def test_shortest_model_comments_name_goals():
    sc = load_scenario(SCENARIOS / "demo.yaml")
    text = robot_model(sc, "r1").text
    assert "-- goal 1: F x9y9" in text
    assert "-- label x3y7: the cell [3, 7]" in text
    assert "must hold at every step: G (!obstacle & !x5y5)" in text
    assert "F G (x9y0)" in text


def test_optimal_model_of_an_enumerated_system_plans_the_cheapest_patrol():
    ts = _enum_system()
    p = plan(ts, parse("G F sample & G F home"), "optimal")
    assert p.model.text == cases()["enum_optimal.smv"].replace("enumerated states", "plan")
    assert (p.prefix_moves, p.loop_moves) == (0, 4)
    assert p.path == ("dock", "hall", "lab", "hall")
