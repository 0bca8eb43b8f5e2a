"""Grids one cell wide or tall, and one-state systems: NuSMV stores single-valued
variables as constants, which its traces leave out; plans must still decode."""

import networkx as nx
import pytest

from hri_formal import (
    TransitionSystem,
    Workspace,
    grid_transition_system,
    local_subsystem,
    parse,
    plan,
)
from hri_formal.ltl import holds, reach_avoid_parts
from hri_formal.planning import plan_joint
from hri_formal.planning.reference import optimal_moves


@pytest.mark.parametrize("engine", ["shortest", "ltl"])
@pytest.mark.parametrize(
    ("cols", "rows", "start", "goal", "final"),
    [(5, 1, (0, 0), (4, 0), (2, 0)), (1, 5, (0, 0), (0, 4), (0, 2))],
)
def test_strip_grids_plan(engine, cols, rows, start, goal, final):
    ts = grid_transition_system(Workspace(cols, rows), start)
    spec = parse(f"F x{goal[0]}y{goal[1]} & F G x{final[0]}y{final[1]}")
    p = plan(ts, spec, engine)
    assert holds(spec, p.lasso(ts))
    assert goal in p.path
    if engine == "shortest":
        assert p.moves == optimal_moves(ts, reach_avoid_parts(spec)) == 6


def test_strip_grid_away_from_the_origin():
    # A local sub-system of one row at y = 3: y is the constant 3, not 0.
    full = grid_transition_system(Workspace(6, 6), (0, 3))
    ts = local_subsystem(full, [(0, 3), (5, 3)], 0)
    assert {s[1] for s in ts.graph} == {3}
    spec = parse("F x5y3")
    p = plan(ts, spec, "shortest")
    assert p.path[-1] == (5, 3)
    assert holds(spec, p.lasso(ts))


def test_one_state_system():
    g = nx.DiGraph([("dock", "dock")])
    ts = TransitionSystem(g, "dock", lambda s: frozenset({"home"}), frozenset({"home"}))
    p = plan(ts, parse("G F home"), "ltl")
    assert set(p.path) == {"dock"}


def test_joint_plan_on_a_row():
    ws = Workspace(6, 1)
    systems = {"a": grid_transition_system(ws, (0, 0)), "b": grid_transition_system(ws, (1, 0))}
    specs = {"a": parse("F G x4y0"), "b": parse("F G x5y0")}
    jp = plan_joint(systems, specs, timeout=60)
    assert jp.paths["a"][-1] == (4, 0) and jp.paths["b"][-1] == (5, 0)
    assert jp.makespan == 4
