"""The improvement of the team's joint plan by large-neighbourhood search (mission.improve)."""

import random

import pytest

from hri_formal.core.reservations import from_paths, violations
from hri_formal.core.transition import grid_transition_system
from hri_formal.core.workspace import Workspace
from hri_formal.errors import ScenarioError
from hri_formal.ltl.parser import parse
from hri_formal.mission import check_log, run_mission
from hri_formal.mission.improve import _Table
from hri_formal.mission.report import arrival_step, decision_cells, run_json
from hri_formal.planning.grid_data import data_parts, query_for
from hri_formal.scenario import scenario_from_dict

PP_COST = 116  # prioritized planning's sum of costs on door_room(8): see the test below


def door_data(budget=None, seed=0, n=8):
    """A 9 x 5 room cut by a wall with one door; half the robots cross each way."""
    walls = [[4, y] for y in range(5) if y != 2]
    left = [[0, 0], [0, 1], [0, 2], [0, 3], [0, 4], [1, 0], [1, 4], [1, 2]]
    right = [[8, 0], [8, 1], [8, 2], [8, 3], [8, 4], [7, 0], [7, 4], [7, 2]]
    robots = []
    for i in range(n):
        if i % 2 == 0:
            start, goal = left[i // 2], right[(i // 2 + 1) % 8]
        else:
            start, goal = right[i // 2], left[(i // 2 + 2) % 8]
        robots.append({"id": f"r{i}", "start": start, "final_goals": [goal], "comm_range": 20.0})
    data = {
        "name": "door",
        "obstacles_known": True,
        "seed": seed,
        "workspace": {"cols": 9, "rows": 5, "obstacles": walls},
        "robots": robots,
        "max_steps": 2000,
    }
    if budget is not None:
        data["protocol"] = {"improve_queries": budget}
    return data


def run(budget=None, seed=0):
    sc = scenario_from_dict(door_data(budget, seed), "door.yaml")
    return sc, run_mission(sc)


def sum_of_costs(sc, log):
    return sum(
        arrival_step(decision_cells(log, r.id), next(iter(r.final_goals[0].cells)))
        for r in sc.robots
    )


def conflicts(log, ids):
    """Vertex and swap conflicts of the executed record, counted independently."""
    cells = {r: decision_cells(log, r) for r in ids}
    steps = max(len(c) for c in cells.values())
    at = {r: (lambda k, c=c: c[min(k, len(c) - 1)]) for r, c in cells.items()}  # then stays
    found = []
    for k in range(steps + 1):
        here = [at[r](k) for r in ids]
        if len(set(here)) < len(here):
            found.append(("vertex", k))
        for a in ids:
            for b in ids:
                if a < b and at[a](k) == at[b](k + 1) and at[b](k) == at[a](k + 1) != at[a](k):
                    found.append(("swap", k, a, b))
    return found


@pytest.fixture(scope="module")
def baseline():
    return run()


@pytest.fixture(scope="module")
def improved():
    return run(budget=40, seed=0)


def test_prioritized_planning_is_suboptimal_here(baseline):
    sc, log = baseline
    assert check_log(log)["all_goals_reached"]
    assert sum_of_costs(sc, log) == PP_COST


def test_improvement_lowers_the_sum_of_costs_without_conflicts(improved):
    sc, log = improved
    res = check_log(log)
    assert res["all_goals_reached"] and res["collisions"] == 0, res
    assert conflicts(log, [r.id for r in sc.robots]) == []
    soc = sum_of_costs(sc, log)
    assert soc < PP_COST
    (event,) = [e for e in log.events if e["type"] == "improve"]
    assert event["cost_before"] == PP_COST and event["cost_after"] == soc
    assert 0 < event["queries"] <= 40 and event["robots"] == 8
    for rid, cells in event["plans"].items():  # the robots followed their improved plans
        assert decision_cells(log, rid)[1 : len(cells) + 1] == [tuple(c) for c in cells]


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_never_worse_and_never_a_conflict(seed):
    sc, log = run(budget=25, seed=seed)
    assert check_log(log)["collisions"] == 0
    assert conflicts(log, [r.id for r in sc.robots]) == []
    assert check_log(log)["all_goals_reached"]
    assert sum_of_costs(sc, log) <= PP_COST


def test_same_seed_same_plans_other_seed_other_plans(improved):
    sc, log = improved
    again = run(budget=40, seed=0)[1]
    plans = [e["plans"] for e in log.events if e["type"] == "improve"]
    assert plans == [e["plans"] for e in again.events if e["type"] == "improve"]
    assert run_json(log, check_log(log))["events"] == run_json(again, check_log(again))["events"]
    other = run(budget=40, seed=2)[1]
    assert [e["plans"] for e in other.events if e["type"] == "improve"] != plans


def test_budget_zero_is_the_plain_mission(baseline):
    _, log = baseline
    _, zero = run(budget=0)
    assert not [e for e in zero.events if e["type"] == "improve"]
    assert run_json(zero, check_log(zero))["events"] == run_json(log, check_log(log))["events"]
    assert zero.robots == log.robots


@pytest.mark.parametrize("bad", [-1, 1.5, "many", True])
def test_bad_budget_is_refused_naming_the_key(bad):
    with pytest.raises(ScenarioError, match="improve_queries"):
        scenario_from_dict(door_data(bad), "door.yaml")


def random_paths(rng, ws, n, length):
    free = sorted(ws.free_cells)
    out = []
    for _ in range(n):
        c = rng.choice(free)
        p = [c]
        for _ in range(rng.randrange(length)):
            x, y = p[-1]
            opts = [(x, y)] + [
                d for d in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)) if d in ws.free_cells
            ]
            p.append(rng.choice(opts))
        out.append(p)
    return out


@pytest.mark.parametrize("seed", range(6))
def test_table_asks_what_query_for_asks_and_checks_as_violations(seed):
    """The incremental reservations give the question and the verdicts of from_paths."""
    rng = random.Random(seed)
    ws = Workspace(7, 6, obstacle_cells={(3, 1), (3, 2), (3, 4)})
    ts = grid_transition_system(ws, (0, 0))
    parts = data_parts(ts, parse("G !obstacle & F G x6y5"))
    paths = random_paths(rng, ws, 6, 9)
    flags = [rng.random() < 0.8 for _ in paths]
    table = _Table()
    for i, (p, f) in enumerate(zip(paths, flags, strict=True)):
        table.add(i, p, f)
    table.add(99, paths[0], flags[0])  # added and removed again: leaves nothing behind
    table.remove(99, paths[0], flags[0])
    skip = frozenset({1, 4})
    kept = [i for i in range(len(paths)) if i not in skip]
    res = from_paths([paths[i] for i in kept], [flags[i] for i in kept])
    want = query_for(ts, parts, res)
    got = table.query(query_for(ts, parts), skip)
    for name in ("taken", "last", "moves"):
        assert set(getattr(got, name)) == set(getattr(want, name)), name
    # from_paths parks a robot that does not move from step 0; no check looks at step 0
    assert set(got.parked) == {(c, max(k, 1)) for c, k in want.parked}
    assert got.horizon == want.horizon
    starts = {p[0] for p in paths}
    for p in random_paths(rng, ws, 40, 9):
        if p[0] in starts:  # two robots never share a cell at step 0 (no check looks there)
            continue
        assert table.keeps(p, skip) == (not violations(p, res)), p


def test_import_movingai_sets_the_budget_and_the_run_spends_it(tmp_path):
    """``hri import-movingai --improve-queries N`` writes the key; ``hri run`` then improves."""
    import json
    from pathlib import Path

    import yaml
    from typer.testing import CliRunner

    from hri_formal.cli import app

    data = Path(__file__).resolve().parent / "data" / "movingai"
    files = [str(data / "room-32-32-4.map"), str(data / "room-32-32-4-random-1.scen")]
    runner = CliRunner()
    for budget in (0, 40):
        out = tmp_path / f"room{budget}.yaml"
        args = ["import-movingai", *files, "-k", "30", "--out", str(out), "-q"]
        res = runner.invoke(app, [*args, "--improve-queries", str(budget)])
        assert res.exit_code == 0, res.output
        protocol = yaml.safe_load(out.read_text()).get("protocol", {})
        assert protocol.get("improve_queries", 0) == budget
    res = runner.invoke(
        app,
        ["run", str(tmp_path / "room40.yaml"), "--out", str(tmp_path / "r"), "--no-figures", "-q"],
    )
    assert res.exit_code == 0, res.output
    events = json.loads((tmp_path / "r" / "run.json").read_text())["events"]
    improved = [e for e in events if e["type"] == "improve"]
    assert improved and sum(e["queries"] for e in improved) <= 40
    assert improved[0]["cost_after"] < improved[0]["cost_before"]  # 874 -> 860 here
