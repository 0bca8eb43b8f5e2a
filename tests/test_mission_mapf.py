"""Robots that plan around each other in time, and Moving AI path-finding instances."""

from pathlib import Path

import networkx as nx
import pytest
import yaml
from typer.testing import CliRunner

from hri_formal.cli import app
from hri_formal.core.transition import grid_transition_system
from hri_formal.errors import ScenarioError
from hri_formal.mission import check_log, run_mission
from hri_formal.mission.protocol import Intent, meet, resolve
from hri_formal.mission.report import arrival_step, decision_cells
from hri_formal.scenario import scenario_from_dict
from hri_formal.scenario.movingai import read_map, read_scen, scenario_data

BENCH = Path(__file__).resolve().parent / "data" / "movingai"  # copies, see its README


def test_timed_look_aheads_that_do_not_meet_are_no_head_on():
    # b waits in the side cell [2, 2] while a passes along row 1, then follows behind
    a = Intent("a", (1, 1), ((2, 1),), ((3, 1), (4, 1)), 2)
    b = Intent("b", (2, 2), (), ((2, 2), (2, 1), (1, 1)), 1)
    assert not meet(a, b)
    moving_b = Intent("b", (3, 2), ((2, 2),), ((2, 2), (2, 1), (1, 1)), 1)
    d = resolve({"a": a, "b": moving_b}, lambda i, j: True)
    assert d["b"].conflict != "head_on" and d["a"].action == "go"
    # straight at each other: they meet (one cell at one step) and the lower one replans
    c = Intent("c", (4, 1), ((3, 1),), ((2, 1), (1, 1)), 1)
    assert meet(a, c)
    assert resolve({"a": a, "c": c}, lambda i, j: True)["c"].action == "replan"


def corridor_scenario(comm_range):
    walls = [[x, 0] for x in range(7)] + [[x, 2] for x in range(7) if x != 4]
    return scenario_from_dict(
        {
            "name": "corridor",
            "obstacles_known": True,
            "workspace": {"cols": 7, "rows": 3, "obstacles": walls},
            "robots": [
                {
                    "id": "r1",
                    "start": [0, 1],
                    "final_goals": [[6, 1]],
                    "priority": 2,
                    "comm_range": comm_range,
                },
                {
                    "id": "r2",
                    "start": [6, 1],
                    "final_goals": [[0, 1]],
                    "priority": 1,
                    "comm_range": comm_range,
                },
            ],
            "max_steps": 600,
        },
        "corridor.yaml",
    )


def test_robots_in_range_plan_around_each_other_in_time():
    """r2 hears r1's plan from the start: it plans to wait in the pocket [4, 2]."""
    log = run_mission(corridor_scenario(10.0))
    res = check_log(log)
    assert res["all_goals_reached"] and res["collisions"] == 0, res
    first = [e for e in log.events if e["type"] == "replan" and e["robot"] == "r2"][0]
    assert first["engine"] == "timed" and first["step"] == 0
    assert not [e for e in log.events if e["type"] in ("wait", "supervisor")]
    assert (4, 2) in decision_cells(log, "r2")
    arrivals = [
        arrival_step(decision_cells(log, r), g) for r, g in (("r1", (6, 1)), ("r2", (0, 1)))
    ]
    assert arrivals == [6, 9]  # r1 straight through; r2 into the pocket, waits, follows r1


def test_robots_out_of_range_meet_head_on_instead():
    log = run_mission(corridor_scenario(2.0))
    res = check_log(log)
    assert res["all_goals_reached"] and res["collisions"] == 0, res
    assert [e for e in log.events if e["type"] == "replan" and "head_on" in e["reason"]]


def write_instance(tmp_path: Path) -> tuple[Path, Path]:
    m = tmp_path / "tiny.map"
    m.write_text("type octile\nheight 3\nwidth 4\nmap\n....\n.@@.\n....\n")
    s = tmp_path / "tiny.scen"
    s.write_text(
        "version 1\n"
        "0\ttiny.map\t4\t3\t0\t0\t3\t2\t5\n"  # top-left to bottom-right (map rows from the top)
        "0\ttiny.map\t4\t3\t3\t0\t0\t2\t5\n"
    )
    return m, s


def test_import_flips_rows_and_lets_everyone_communicate(tmp_path):
    m, s = write_instance(tmp_path)
    mp = read_map(m)
    assert mp.blocked == {(1, 1), (2, 1)}
    agents = read_scen(s, mp.height)
    assert agents[0].start == (0, 2) and agents[0].goal == (3, 0)
    data = scenario_data(m, s, 2)
    assert data["robots"][0]["comm_range"] == 5.0  # ceil of the 4 x 3 diagonal
    assert scenario_data(m, s, 1, comm_range=3.0)["robots"][0]["comm_range"] == 3.0
    log = run_mission(scenario_from_dict(data, "tiny"))
    assert check_log(log)["all_goals_reached"]


def test_import_errors_name_the_file(tmp_path):
    m, s = write_instance(tmp_path)
    with pytest.raises(ScenarioError, match="only 2 agents"):
        scenario_data(m, s, 3)
    with pytest.raises(ScenarioError, match="at least 2"):
        scenario_data(m, s, 1, comm_range=1.0)
    bad = tmp_path / "bad.scen"
    bad.write_text("version 1\n0\ttiny.map\t4\t3\t1\t1\t3\t2\t5\n")  # start in a wall
    with pytest.raises(ScenarioError, match="blocked"):
        scenario_data(m, bad, 1)
    out = tmp_path / "out.yaml"
    r = CliRunner().invoke(app, ["import-movingai", str(m), str(bad), "--out", str(out), "-k", "1"])
    assert r.exit_code == 2 and "bad.scen" in r.output and "Traceback" not in r.output
    assert not out.exists()
    r = CliRunner().invoke(
        app, ["import-movingai", str(m), str(s), "--out", str(out), "-k", "2", "--comm-range", "4"]
    )
    assert r.exit_code == 0, r.output
    assert yaml.safe_load(out.read_text())["robots"][1]["comm_range"] == 4.0


@pytest.mark.parametrize("name", ["room-32-32-4", "random-32-32-10"])
def test_benchmark_sum_of_costs_within_ten_percent(name):
    """20 agents: no collision, every agent at its goal, sum of costs <= 1.1 x lower bound."""
    data = scenario_data(BENCH / f"{name}.map", BENCH / f"{name}-random-1.scen", 20)
    sc = scenario_from_dict(data, name)
    log = run_mission(sc)
    res = check_log(log)
    assert res["all_goals_reached"] and res["collisions"] == 0 and res["swaps"] == 0, res
    free = grid_transition_system(sc.workspace, sc.robots[0].start).graph.subgraph(
        sc.workspace.free_cells
    )
    soc = lb = 0
    for r in sc.robots:
        goal = next(iter(r.final_goals[0].cells))
        soc += arrival_step(decision_cells(log, r.id), goal)
        lb += nx.shortest_path_length(free, r.start, goal)
    assert lb <= soc <= 1.1 * lb, (soc, lb)


def test_dense_start_tries_other_planning_orders():
    """30 agents on 8 x 8: some find no plan around the others in priority order; with
    them first, every one does. Only the kept round's replans are recorded."""
    data = scenario_data(BENCH / "empty-8-8.map", BENCH / "empty-8-8-random-1.scen", 30)
    one = dict(data, protocol={"planning_rounds": 1})
    first = [
        e
        for e in run_mission(scenario_from_dict(one, "one round")).events
        if e["type"] == "replan" and e["step"] == 0
    ]
    assert sum(e["engine"] != "timed" for e in first) >= 2  # some planned alone
    assert len(first) > len(data["robots"])  # and others gave way
    log = run_mission(scenario_from_dict(data, "three rounds"))
    start = [e for e in log.events if e["type"] == "replan" and e["step"] == 0]
    assert sorted(e["robot"] for e in start) == sorted(r["id"] for r in data["robots"])
    assert all(e["engine"] == "timed" for e in start)
    res = check_log(log)
    assert res["all_goals_reached"] and res["collisions"] == 0 and res["swaps"] == 0, res
