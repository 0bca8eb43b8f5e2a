import pytest
from _support import grid_missions
from hypothesis import given, settings
from hypothesis import strategies as st

from hri_formal import (
    NoPlanError,
    PlanVerificationError,
    SpecError,
    Workspace,
    grid_transition_system,
    parse,
    plan,
)
from hri_formal.core.workspace import cell_prop
from hri_formal.ltl import holds, mission_spec, reach_avoid_parts
from hri_formal.planning import Plan, choose_engine, explain_no_plan, verify_plan
from hri_formal.planning.reference import optimal_moves


def system(cols, rows, obstacles=(), start=(0, 0), connectivity=4):
    ws = Workspace(cols, rows, obstacle_cells=frozenset(obstacles))
    return grid_transition_system(ws, start, connectivity)


def test_shortest_plan_around_a_wall():
    ts = system(5, 5, [(2, 0), (2, 1), (2, 2), (2, 3)])
    spec = parse("F x4y0 & G !obstacle")
    p = plan(ts, spec, engine="shortest")
    assert p.engine == "shortest"
    assert p.moves == 12  # up 4, across 2, down 4, right 2
    assert p.path[0] == (0, 0) and p.path[-1] == (4, 0)
    assert all("obstacle" not in ts.labels(c) for c in p.path)
    assert holds(spec, p.lasso(ts))


def test_final_goal_stays():
    ts = system(4, 4)
    spec = parse("F x3y3 & F G x0y3 & G !obstacle")
    p = plan(ts, spec, engine="shortest")
    assert p.path[p.loop_start] == (0, 3) and p.loop_start == len(p.path) - 1
    assert p.moves == 6 + 3


def test_ltl_engine_plans_recurrence():
    ts = system(4, 3, [(1, 1)])
    spec = parse("G F x3y2 & G F x0y0 & G !obstacle")
    assert choose_engine(ts, spec) == "optimal"
    p = plan(ts, spec, engine="ltl")
    assert p.engine == "ltl"
    loop = p.path[p.loop_start :]
    assert (3, 2) in loop and (0, 0) in loop
    assert holds(spec, p.lasso(ts))


def test_ltl_engine_until_and_next():
    ts = system(3, 3)
    spec = parse("(!x2y2 U x1y1) & X x1y0 & F x2y2")
    p = plan(ts, spec, engine="ltl")
    assert p.path[1] == (1, 0)
    assert holds(spec, p.lasso(ts))


def test_engine_choice():
    ts = system(3, 3)
    assert choose_engine(ts, parse("F x1y1 & G !obstacle & F G x2y2")) == "shortest"
    assert choose_engine(ts, parse("F x1y1 & G !obstacle"), "ltl") == "ltl"
    with pytest.raises(SpecError, match="shortest engine"):
        choose_engine(ts, parse("G F x1y1"), "shortest")
    with pytest.raises(ValueError):
        choose_engine(ts, parse("F x1y1"), "fastest")


def test_no_plan_names_the_unreachable_goal():
    ts = system(5, 5, [(3, 4), (4, 3), (3, 3)])
    with pytest.raises(NoPlanError) as info:
        plan(ts, parse("F x1y1 & F x4y4 & G !obstacle"))
    assert "x4y4 ([4, 4]) cannot be reached from [0, 0] without crossing an obstacle" in str(
        info.value
    )
    with pytest.raises(NoPlanError, match=r"x4y4 \(\[4, 4\]\) cannot be reached"):
        plan(ts, parse("F x1y1 & F x4y4 & G !obstacle"), engine="ltl")


def test_no_plan_reasons():
    ts = system(3, 3, [(1, 1)])
    assert "lies in an obstacle" in explain_no_plan(ts, parse("F x1y1 & G !obstacle"))
    assert "no state satisfies every final goal" in explain_no_plan(
        ts, parse("F G x0y0 & F G x2y2 & G !obstacle")
    )
    assert "initial state [0, 0]" in explain_no_plan(ts, parse("G !x0y0"))
    with pytest.raises(NoPlanError, match="no path of the transition system satisfies"):
        plan(ts, parse("G F x1y1 & G !obstacle"))


def test_unknown_proposition_is_a_spec_error():
    ts = system(3, 3)
    with pytest.raises(SpecError, match="unknown proposition.*'x7y7'"):
        plan(ts, parse("F x7y7"))


def test_verify_plan_rejects_bad_plans():
    ts = system(3, 3, [(1, 1)])
    spec = parse("F x2y2 & G !obstacle")
    good = plan(ts, spec)
    through = Plan(((0, 0), (1, 0), (1, 1), (2, 1), (2, 2)), 4, "shortest", spec, 0.0, good.model)
    with pytest.raises(PlanVerificationError, match="violates"):
        verify_plan(ts, through)
    jump = Plan(((0, 0), (2, 2)), 1, "shortest", spec, 0.0, good.model)
    with pytest.raises(PlanVerificationError, match="not a transition"):
        verify_plan(ts, jump)
    elsewhere = Plan(((0, 1), (0, 2)), 1, "shortest", spec, 0.0, good.model)
    with pytest.raises(PlanVerificationError, match="starts in"):
        verify_plan(ts, elsewhere)


def test_eight_connected_is_shorter():
    spec = parse("F x3y3 & G !obstacle")
    assert plan(system(4, 4), spec).moves == 6
    assert plan(system(4, 4, connectivity=8), spec).moves == 3


@st.composite
def workspaces(draw):
    cols, rows, start, obstacles, goals, final, _free = draw(grid_missions())
    conn = draw(st.sampled_from([4, 8]))
    return cols, rows, start, obstacles, goals, final, conn


@settings(max_examples=40)
@given(workspaces())
def test_random_workspaces_plans_satisfy_spec_and_are_optimal(data):
    cols, rows, start, obstacles, goals, final, conn = data
    ts = system(cols, rows, obstacles, start, conn)
    spec = mission_spec(
        [cell_prop(g) for g in goals], [cell_prop(final)] if final else [], ["obstacle"]
    )
    best = optimal_moves(ts, reach_avoid_parts(spec))
    for engine in ("shortest", "ltl"):
        if best is None:
            with pytest.raises(NoPlanError):
                plan(ts, spec, engine=engine)
            continue
        p = plan(ts, spec, engine=engine)
        assert holds(spec, p.lasso(ts))  # independent check (plan() checks it too)
        assert all("obstacle" not in ts.labels(c) for c in p.path)
        if engine == "shortest":
            assert p.moves == best
