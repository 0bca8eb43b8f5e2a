"""The data path of planning: a resident grid model, constraints sent as data (issue 14).

Every plan here is checked by ``plan`` itself against its specification (the independent
evaluator) and against the reservations; the tests compare the data path with the timed
text encoding, which writes the same constraints into the model.
"""

import random

import pytest

from hri_formal.checker import nusmv
from hri_formal.checker.nusmv import GridQuery
from hri_formal.core.reservations import from_paths, violations
from hri_formal.core.transition import grid_transition_system, local_subsystem
from hri_formal.core.workspace import Workspace, cell_prop
from hri_formal.errors import NoPlanError
from hri_formal.ltl import mission_spec, parse
from hri_formal.ltl.evaluator import holds
from hri_formal.planning.grid_data import data_parts, query_for, resident_model
from hri_formal.planning.single import plan


def _random_case(seed, cols=7, rows=6, others=4):
    """A grid with obstacles, a robot and the timed paths of other robots (seeded)."""
    rng = random.Random(seed)
    cells = [(x, y) for x in range(cols) for y in range(rows)]
    blocked = set(rng.sample(cells, len(cells) // 8))
    free = [c for c in cells if c not in blocked]
    start, goal, *ends = rng.sample(free, 2 + 2 * others)
    ws = Workspace(cols, rows, obstacle_cells=blocked)
    ts = grid_transition_system(ws, start)
    paths = []
    graph = ts.graph.subgraph(free)
    import networkx as nx

    for i in range(others):
        a, b = ends[2 * i], ends[2 * i + 1]
        if not nx.has_path(graph, a, b):
            continue
        path = nx.shortest_path(graph, a, b)
        waits = rng.randrange(3)
        paths.append([path[0]] * waits + path)
    spec = mission_spec(final_goals=[cell_prop(goal)], obstacles=["obstacle"])
    return ts, spec, from_paths(paths) if paths else None


def _plan_or_none(ts, spec, res, as_data):
    try:
        return plan(ts, spec, reservations=res, as_data=as_data)
    except NoPlanError:
        return None


@pytest.mark.parametrize("seed", range(8))
def test_data_path_gives_the_plans_of_the_text_encoding(seed):
    ts, spec, res = _random_case(seed)
    text = _plan_or_none(ts, spec, res, as_data=False)
    data = _plan_or_none(ts, spec, res, as_data=True)
    assert (text is None) == (data is None)
    if text is None:
        return
    assert data.path == text.path  # the same plan, waits included
    assert data.engine == text.engine == ("timed" if res is not None else "shortest")
    assert data.model.encoding == "grid" and "hri_taken" not in data.model.text
    assert holds(spec, data.lasso(ts))
    if res is not None:
        assert not violations(data.path, res)


def test_data_path_without_reservations_is_a_shortest_plan():
    ws = Workspace(6, 5, obstacle_cells={(2, y) for y in range(4)})
    ts = grid_transition_system(ws, (0, 0))
    spec = parse("G !obstacle & F G x5y0")
    p = plan(ts, spec, as_data=True)
    assert p.engine == "shortest" and p.moves == 13  # round the wall through row 4
    assert p.path == plan(ts, spec).path


def test_swaps_are_forbidden_by_the_data_path():
    # A 3 x 1 corridor: the other robot comes from (1, 0) to (0, 0) at once; the robot at
    # (0, 0) wants (1, 0) and may not swap with it, nor ever share a cell.
    ws = Workspace(3, 2)
    ts = grid_transition_system(ws, (0, 0))
    res = from_paths([[(1, 0), (0, 0), (0, 1)]], parked=True)
    spec = parse("F G x1y0")
    p = plan(ts, spec, reservations=res, as_data=True)
    assert p.path[1] != (1, 0)  # not through the other robot
    assert not violations(p.path, res)
    assert p.path == plan(ts, spec, reservations=res).path


def test_no_plan_when_the_start_breaks_the_invariant():
    ws = Workspace(4, 4, obstacle_cells={(0, 0)})
    ts = grid_transition_system(ws, (0, 0))
    with pytest.raises(NoPlanError):
        plan(ts, parse("G !obstacle & F G x3y3"), as_data=True)
    with pytest.raises(NoPlanError):  # the initial condition
        plan(ts.with_initial((1, 1)), parse("x0y1 & F G x3y3"), as_data=True)


def test_reach_goals_and_other_systems_take_the_text_encoding():
    ws = Workspace(5, 5)
    ts = grid_transition_system(ws, (0, 0))
    assert data_parts(ts, parse("F x2y2 & F G x4y4")) is None  # a reach goal
    assert data_parts(ts, parse("G F x2y2")) is None  # not the pattern
    assert data_parts(ts, parse("F G x4y4 & G !x1y1")) is not None
    p = plan(ts, parse("F x2y2 & F G x4y4"), as_data=True)
    assert p.model.encoding == "shortest"  # fell back to the text model
    local = local_subsystem(ts, [(2, 2)], 0)
    assert data_parts(local, parse("F G x2y2")) is not None  # a full grid of its box
    q = plan(local, parse("F G x2y2"), as_data=True)
    assert q.path[-1] == (2, 2) and all(local.grid.contains(c) for c in q.path)


def test_a_resident_model_gives_the_plans_of_a_fresh_one():
    ts, spec, res = _random_case(3, others=3)
    small = grid_transition_system(Workspace(4, 3), (0, 0))
    nusmv.shutdown()  # fresh workers: the first query loads the model
    first = plan(ts, spec, reservations=res, as_data=True)
    again = plan(ts, spec, reservations=res, as_data=True)  # reused
    other = plan(small, parse("F G x3y2"), as_data=True)  # another grid: reloaded
    back = plan(ts, spec, reservations=res, as_data=True)  # and back
    assert first.path == again.path == back.path
    assert other.path[-1] == (3, 2) and other.moves == 5
    nusmv.shutdown()
    assert plan(ts, spec, reservations=res, as_data=True).path == first.path


def test_parallel_queries_answer_as_one_by_one():
    cases = [_random_case(s) for s in range(4)]
    ts0 = cases[0][0]
    model = resident_model(ts0.grid)
    queries = [query_for(ts, data_parts(ts, spec), res) for ts, spec, res in cases]
    one = [nusmv.grid_path(model.text, q) for q in queries]
    many = nusmv.grid_paths(model.text, queries, workers=2)
    assert [r.found for r in one] == [r.found for r in many]
    assert [r.states for r in one] == [r.states for r in many]


def test_grid_query_job_is_plain_data():
    q = GridQuery((0, 3, 0, 2), (0, 0), final=((3, 2),), taken=(((1, 0), 1),), horizon=2)
    job = q.job("MODULE main")
    assert job["kind"] == "grid" and job["query"]["horizon"] == 2
    assert job["query"]["taken"] == (((1, 0), 1),)
    assert GridQuery((0, 3, 0, 2), (0, 0), horizon=0).job("m")["query"]["horizon"] == 1


@pytest.mark.parametrize("seed", [0, 3, 5])
def test_reservations_as_data_delay_the_plan(seed):
    # The cases above where the other robots are in the way: a data path that ignored
    # them would find the shorter plan.
    ts, spec, res = _random_case(seed)
    assert len(plan(ts, spec, reservations=res, as_data=True).path) > len(
        plan(ts, spec, as_data=True).path
    )


def test_query_cells_follow_the_map():
    # Two maps of one size: each robot's forbidden cells are those of its own map, also
    # when the same formula was asked on the other map before.
    spec = parse("G !obstacle & F G x3y3")
    a = grid_transition_system(Workspace(4, 4, obstacle_cells={(1, 1)}), (0, 0))
    b = grid_transition_system(Workspace(4, 4, obstacle_cells={(2, 2)}), (0, 0))
    qa = query_for(a, data_parts(a, spec))
    qb = query_for(b, data_parts(b, spec))
    assert qa.forbidden == ((1, 1),) and qb.forbidden == ((2, 2),)
    assert query_for(a.with_initial((3, 0)), data_parts(a, spec)).forbidden == ((1, 1),)


def test_a_bad_resident_model_is_an_error_and_the_next_query_works():
    from hri_formal.errors import ModelCheckerError

    q = GridQuery((0, 2, 0, 2), (0, 0), final=((2, 2),))
    with pytest.raises(ModelCheckerError, match="rejected"):
        nusmv.grid_path("MODULE main\nVAR x : 0..2;\nTRANS next(x) = ", q)
    model = resident_model(grid_transition_system(Workspace(3, 3), (0, 0)).grid)
    res = nusmv.grid_path(model.text, q)
    assert res.found and len(res.states) == 5  # four moves to the far corner
