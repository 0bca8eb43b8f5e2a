"""Integration tests: the qualitative results of chapters 2 and 3 on the real studies."""

import numpy as np
import pytest

from hri_formal.auv.missions import initial_state
from hri_formal.auv.obstacles import (
    BoxObstacle,
    ObstacleConfig,
    design_obstacle_controller,
    forward_range,
    plan_detour,
    simulate_obstacle_mission,
)
from hri_formal.auv.scenario import SCENARIO_DIR, load_scenario
from hri_formal.auv.studies import run_crosscurrent, run_sweep, summarize_sweep


@pytest.fixture(scope="module")
def cross(design):
    scn = load_scenario(SCENARIO_DIR / "auv_crosscurrent.yaml")
    return {m: run_crosscurrent(scn, m, design) for m in ("auto", "manual", "collaborative")}


def test_autonomy_alone_gets_stuck(cross):
    r = cross["auto"]
    assert not r.finished and r.waypoints_reached < 8
    assert r.mission_time_s == pytest.approx(1000.0, abs=0.02)  # stopped at the time limit
    assert r.operator_time_s == 0.0
    assert r.deviation_m[r.waypoints_reached :] == [None] * (8 - r.waypoints_reached)


def test_manual_finishes_with_operator_engaged_throughout(cross):
    r = cross["manual"]
    assert r.finished and r.waypoints_reached == 8
    assert r.operator_time_s == pytest.approx(r.mission_time_s, abs=0.02)
    assert r.final_utilization == pytest.approx(1 - np.exp(-r.mission_time_s / 500), abs=2e-3)


def test_collaborative_finishes_with_less_operator_time(cross):
    c, m = cross["collaborative"], cross["manual"]
    assert c.finished and c.waypoints_reached == 8
    assert c.operator_time_s < 0.8 * m.operator_time_s
    assert c.max_utilization < m.max_utilization
    assert c.mission_time_s < 1.1 * m.mission_time_s
    assert {1, 2} <= set(np.unique(c.mode).tolist())  # it really switched
    assert all(0.0 <= g <= 1.0 for g in c.gamma)
    metrics = c.metrics()
    for key in (
        "mode",
        "waypoints_total",
        "waypoints_reached",
        "deviation_m",
        "mission_time_s",
        "operator_time_s",
        "max_utilization",
        "final_utilization",
        "riccati_set_sizes",
    ):
        assert key in metrics
    assert all(d is not None and d <= 5.0 for d in metrics["deviation_m"])


def test_operator_is_engaged_in_the_current_band(cross):
    c = cross["collaborative"]
    x = c.states[:, 0]
    inside = (np.abs(x) < 80) & (c.t > 100)
    outside = (np.abs(x) > 150) & (c.t > 100)
    assert np.mean(c.mode[inside] == 1) > 0.5
    assert np.mean(c.mode[outside] == 1) < 0.2


def test_sweep_on_local_dask_two_cases(design):
    scn = load_scenario(SCENARIO_DIR / "auv_sweep.yaml")
    scn = scn.model_copy(update={"max_time_s": 60.0})
    res = run_sweep(
        scn,
        workers=2,
        progress=False,
        design=design,
        cases=[(100.0, -150.0, 0.1), (300.0, 150.0, 0.3)],
    )
    assert [r.index for r in res.runs] == [0, 1]
    assert res.workers == 2
    assert res.summary["runs"] == 2
    assert summarize_sweep(list(res.runs)) == res.summary


# --- chapter 3 ---------------------------------------------------------------------------


def test_forward_range_sees_box_ahead_only():
    ob = [BoxObstacle((20.0, 0.0), (4.0, 4.0))]
    assert forward_range(0, 0, 0.0, ob, 25.0) == (pytest.approx(18.0), 0)
    assert forward_range(0, 0, np.pi, ob, 25.0) == (25.0, -1)
    assert forward_range(-10, 0, 0.0, ob, 25.0) == (25.0, -1)  # out of range
    assert forward_range(0, 0, 0.0, ob, 25.0, frozenset({0})) == (25.0, -1)


def test_detour_avoids_obstacle_with_clearance():
    from shapely.geometry import LineString

    ob = BoxObstacle((50.0, 0.0), (20.0, 20.0))
    path = plan_detour((0.0, 0.0), (100.0, 0.0), [ob], clearance=8.0)
    assert path
    line = LineString([(0.0, 0.0), *path, (100.0, 0.0)])
    assert line.distance(ob.polygon()) >= 0.9 * 8.0 - 1e-6
    assert plan_detour((0.0, 50.0), (100.0, 50.0), [ob], 8.0) == []


def test_obstacle_request_stop_and_detour(vehicle):
    design = design_obstacle_controller(vehicle, ObstacleConfig(max_riccati_steps=40))
    ob = [BoxObstacle((120.0, 0.0), (16.0, 16.0))]
    res = simulate_obstacle_mission(
        design,
        np.array([[200.0, 0.0, 5.0]]),
        ob,
        initial_state(0.0, 0.0, 5.0, 0.0, u=2.0),
        max_time_s=250.0,
    )
    assert res.finished and not res.collided
    assert len(res.requests) == 1
    req = res.requests[0]
    assert req.obstacle == 0 and 10.0 < req.distance_m < 25.0
    assert len(req.detour) >= 1
    assert res.min_clearance_m > 2.0


def test_crosscurrent_outputs(cross, tmp_path):
    import json

    from hri_formal.auv.currents import BandCurrent
    from hri_formal.auv.studies import write_crosscurrent

    files = write_crosscurrent(cross["collaborative"], tmp_path, BandCurrent())
    names = {f.name for f in files}
    assert {
        "metrics.json",
        "path3d.png",
        "mode_time.png",
        "mode_position.png",
        "utilization.png",
        "inputs.png",
        "depth.png",
    } <= names
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["mode"] == "collaborative" and m["waypoints_total"] == 8
    assert len(m["riccati_set_sizes"]) > 0


def test_unfinished_run_reports_progress(cross):
    m = cross["auto"].metrics()
    assert m["finished"] is False
    assert m["next_waypoint_distance_m"] > 5.0
    assert len(m["final_position_m"]) == 3


def test_obstacle_study_finishes_without_contact():
    from hri_formal.auv.studies import run_obstacles

    scn = load_scenario(SCENARIO_DIR / "auv_obstacles.yaml")
    res = run_obstacles(scn)
    assert res.finished and not res.collided
    assert res.min_clearance_m > 1.0
    assert len(res.reached_time_s) == 4
    assert sorted(r.obstacle for r in res.requests) == [0, 1, 2]
    for r in res.requests:
        assert 15.0 < r.distance_m < 25.0  # thesis: about 20 m
        assert r.stop_distance_m > 0.0 and len(r.detour) >= 1


def test_cli_sweep_small_grid(tmp_path):
    import json

    import yaml
    from typer.testing import CliRunner

    from hri_formal.cli.auv import app

    d = yaml.safe_load((SCENARIO_DIR / "auv_sweep.yaml").read_text())
    d["sweep"] = {"widths_m": [200.0], "centers_m": [0.0], "strengths_mps": [0.1, 0.3]}
    d["max_time_s"] = 40.0
    p = tmp_path / "sweep.yaml"
    p.write_text(yaml.safe_dump(d))
    out = tmp_path / "out"
    res = CliRunner().invoke(
        app, ["sweep", "--scenario", str(p), "--out", str(out), "--workers", "1"]
    )
    assert res.exit_code == 0, res.output
    rows = (out / "runs.csv").read_text().strip().splitlines()
    assert len(rows) == 3  # header + 2 runs
    m = json.loads((out / "metrics.json").read_text())
    assert m["summary"]["runs"] == 2 and len(m["runs"]) == 2
