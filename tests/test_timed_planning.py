"""Timed planning around other robots' plans (space-time reservations)."""

import pytest
from _support import grid_missions
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from hri_formal import NoPlanError, Workspace, grid_transition_system, parse, plan
from hri_formal.core.reservations import Reservations, from_paths, violations
from hri_formal.core.transition import local_subsystem
from hri_formal.core.workspace import cell_prop
from hri_formal.ltl import holds, mission_spec, reach_avoid_parts
from hri_formal.planning import build_model
from hri_formal.planning.reference import optimal_timed_path

# A corridor y = 1 from x = 0 to 4 with one side pocket at [2, 2].
CORRIDOR_WALLS = {(x, 0) for x in range(5)} | {(0, 2), (1, 2), (3, 2), (4, 2)}


def corridor(start=(0, 1)):
    return grid_transition_system(Workspace(5, 3, obstacle_cells=CORRIDOR_WALLS), start)


def test_from_paths_reserves_cells_moves_and_parking():
    res = from_paths([[(0, 0), (1, 0), (1, 0), (2, 0)]])
    assert res.cells == {((1, 0), 1), ((1, 0), 2)}
    assert res.moves == {((1, 0), (0, 0), 0), ((2, 0), (1, 0), 2)}
    assert res.parked == {(2, 0): 3}
    assert res.horizon == 3
    assert res.taken((2, 0), 7) and not res.taken((2, 0), 2) and not res.taken((0, 0), 1)
    assert res.free_from((1, 0)) == 3 and res.free_from((2, 0)) == float("inf")
    # not parked: only the path's own steps
    res = from_paths([[(0, 0), (1, 0)]], parked=False)
    assert res.parked == {} and res.cells == {((1, 0), 1)}
    # a path ending in waits parks from where the robot arrives
    assert from_paths([[(0, 0), (1, 0), (1, 0), (1, 0)]]).parked == {(1, 0): 1}
    # robots that will plan later stay at their goal from the step given
    assert from_paths([], arriving={(3, 3): 5}).parked == {(3, 3): 5}
    with pytest.raises(ValueError):
        from_paths([[(0, 0)]], parked=[True, False])


def test_violations_name_each_broken_reservation():
    res = from_paths([[(2, 0), (1, 0), (0, 0)]], parked=False)
    assert violations([(0, 0), (1, 0)], res) == ["in (1, 0) at step 1, taken by another robot"]
    swap = from_paths([[(1, 0), (0, 0)]], parked=False)
    assert "swaps" in violations([(0, 0), (1, 0)], swap)[0]
    late = from_paths([[(5, 5), (5, 5), (5, 5), (1, 0)]], parked=False)
    assert "enters later" in violations([(0, 0), (1, 0)], late)[0]
    assert violations([(0, 0), (0, 1), (1, 1)], res) == []


def test_waits_in_the_pocket_for_the_other_robot_to_pass():
    ts = corridor()
    other = [(4, 1), (4, 1), (4, 1), (3, 1), (2, 1), (1, 1), (0, 1)]
    res = from_paths([other], parked=False)
    p = plan(ts, parse("F x4y1 & G !obstacle"), reservations=res)
    assert p.engine == "timed"
    assert (2, 2) in p.path  # it steps aside
    assert violations(p.path, res) == []
    assert len(p.path) - 1 == len(optimal_timed_path(ts, reach_avoid_parts(p.spec), res)) - 1
    # without reservations the plan runs straight at the other robot
    assert (2, 2) not in plan(ts, parse("F x4y1 & G !obstacle")).path


def test_no_plan_when_the_other_robot_parks_in_the_way():
    ts = corridor()
    res = from_paths([[(4, 1), (3, 1), (2, 1)]])  # parks in the corridor for ever
    with pytest.raises(NoPlanError, match="reserved"):
        plan(ts, parse("F x4y1 & G !obstacle"), reservations=res)


def test_final_cell_must_stay_clear():
    """A robot may not end where another robot comes later: it waits and arrives after."""
    ts = corridor((2, 2))
    other = [(4, 1), (3, 1), (2, 1), (1, 1), (1, 1)]  # passes [2, 1] at step 2, parks at [1, 1]
    res = from_paths([other])
    p = plan(ts, parse("F G x2y1 & G !obstacle"), reservations=res)
    assert p.path[-1] == (2, 1) and len(p.path) - 1 == 3  # enters after the other has passed
    assert violations(p.path, res) == []


def test_timed_model_text_names_the_constraints():
    ts = corridor()
    res = from_paths([[(4, 1), (3, 1), (2, 1)]], parked=False)
    text = build_model(ts, parse("F x4y1 & G !obstacle"), reservations=res).text
    assert "t : 0..3;" in text
    assert "hri_taken := (t = 1 & ((y = 1 & x = 3))) | (t = 2 & ((y = 1 & x = 2)))" in text
    assert "(t = 0 & ((x = 3 & y = 1 & next(x) = 4 & next(y) = 1)))" in text
    assert "hri_done := visited_1 & hri_final & hri_clear" in text
    # reservations outside a local sub-system are dropped
    sub = local_subsystem(ts, [(1, 1)], margin=0)
    assert "x = 3" not in build_model(sub, parse("F x1y1"), reservations=res).text


@st.composite
def timed_cases(draw):
    cols, rows, start, obstacles, goals, final, free = draw(
        grid_missions(max_side=5, max_goals=2, obstacle_share=4)
    )
    # other robots: random walks over free cells, not starting where the robot is
    walks = []
    for _ in range(draw(st.integers(1, 3))):
        pos = draw(st.sampled_from([c for c in free if c != start] or [start]))
        assume(pos != start)
        walk = [pos]
        for _k in range(draw(st.integers(0, 8))):
            x, y = walk[-1]
            nbrs = [(x, y), (x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)]
            walk.append(draw(st.sampled_from([c for c in nbrs if c in free])))
        walks.append(walk)
    parked = draw(st.lists(st.booleans(), min_size=len(walks), max_size=len(walks)))
    return cols, rows, start, obstacles, goals, final, walks, parked


@settings(max_examples=40, deadline=None)
@given(timed_cases())
def test_random_timed_plans_keep_reservations_and_are_earliest(case):
    cols, rows, start, obstacles, goals, final, walks, parked = case
    ts = grid_transition_system(Workspace(cols, rows, obstacle_cells=frozenset(obstacles)), start)
    spec = mission_spec(
        [cell_prop(g) for g in goals], [cell_prop(final)] if final else [], ["obstacle"]
    )
    res = from_paths(walks, parked)
    best = optimal_timed_path(ts, reach_avoid_parts(spec), res)
    if best is None:
        with pytest.raises(NoPlanError):
            plan(ts, spec, reservations=res)
        return
    p = plan(ts, spec, reservations=res)
    assert holds(spec, p.lasso(ts))  # independent evaluator (plan() checks it too)
    assert violations(p.path, res) == []
    # independent of violations(): no shared cell, no swap, with every walk step by step
    for walk, stays in zip(walks, parked, strict=True):
        horizon = max(len(walk), len(p.path)) + 1
        other = walk + [walk[-1]] * (horizon - len(walk)) if stays else walk
        mine = list(p.path) + [p.path[-1]] * (horizon - len(p.path))
        for k in range(1, min(len(other), horizon)):
            assert mine[k] != other[k], (k, mine, other)
            assert not (
                mine[k] == other[k - 1] and mine[k - 1] == other[k] and mine[k] != mine[k - 1]
            )
    assert len(p.path) == len(best)


def test_empty_reservations_plan_like_the_shortest_engine():
    ts = corridor()
    spec = parse("F x4y1 & G !obstacle")
    p = plan(ts, spec, reservations=Reservations())
    assert p.engine == "timed" and p.moves == plan(ts, spec).moves == 4
