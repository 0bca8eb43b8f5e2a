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
from hri_formal.auv.studies import run_comparison, run_crosscurrent, run_sweep, summarize_sweep

SCN = SCENARIO_DIR / "auv_crosscurrent.yaml"
IN_BAND = (3, 4)  # waypoints 4 and 5 (0-based) lie well inside the band (x = 0 and 75 m)


@pytest.fixture(scope="module")
def cross(design):
    return run_comparison(load_scenario(SCN), design)


@pytest.fixture(scope="module")
def smooth(design):
    """The same study with the band's edge ramped in over 50 m (auto and collaborative)."""
    scn = load_scenario(SCN)
    scn = scn.model_copy(update={"current": scn.current.model_copy(update={"edge_m": 50.0})})
    return {m: run_crosscurrent(scn, m, design) for m in ("auto", "collaborative")}


def _manual_share(r, inside):
    x = r.states[:, 0]
    sel = (np.abs(x) <= 100.0) if inside else (np.abs(x) > 130.0) & (r.t > 60.0)
    return float(np.mean(r.mode[sel] == 1))


def test_autonomy_cannot_hold_the_line_in_the_current(cross):
    r = cross["auto"]
    assert not r.finished and r.route_completed  # it gets round, but misses waypoints
    missed = [i for i, o in enumerate(r.outcomes) if o == "missed"]
    assert missed and set(missed) <= {2, 3, 4}  # only inside the band
    assert set(IN_BAND) <= set(missed)
    assert all(r.closest_m[i] > 5.0 for i in missed)
    # the standing offset is in the band, not outside
    x = r.states[:, 0]
    assert np.max(np.abs(r.cross_track[np.abs(x) < 100])) > 6.0
    assert np.max(np.abs(r.cross_track[(np.abs(x) > 150) & (r.t > 60)])) < 4.0
    assert r.operator_time_s == 0.0 and r.switches == ()


def test_manual_reaches_all_with_the_operator_throughout(cross):
    r = cross["manual"]
    assert r.finished and r.waypoints_reached == 8
    assert r.operator_time_s == pytest.approx(r.mission_time_s, abs=0.02)
    assert r.final_utilization == pytest.approx(1 - np.exp(-r.mission_time_s / 500), abs=2e-3)


def test_collaborative_reaches_all_with_a_fraction_of_the_operator_time(cross):
    c, m = cross["collaborative"], cross["manual"]
    assert c.finished and c.waypoints_reached == 8
    assert 0.0 < c.operator_time_s < 0.5 * m.operator_time_s
    assert c.max_utilization < 0.5 * m.max_utilization
    assert c.mission_time_s < 1.05 * m.mission_time_s
    assert all(0.0 <= g <= 1.0 for g in c.gamma)
    assert all(d is not None and d <= 5.0 for d in c.deviation_m)


def test_operator_is_used_where_tracking_degrades(cross):
    c = cross["collaborative"]
    # engaged mostly inside the band, where the autopilot alone loses the line
    assert _manual_share(c, inside=True) > 0.5
    assert _manual_share(c, inside=False) < 0.2
    # the switches to manual inside the band come with a drift estimate, not at the edge
    # (which the physics makes smooth: no jump of the measured velocities there)
    to_manual = [s for s in c.switches if s.to_mode == 1 and abs(s.position[0]) <= 100]
    assert to_manual
    assert all(abs(s.drift_mps) > 0.05 for s in to_manual)


def test_switch_log_matches_the_mode_record(cross):
    c = cross["collaborative"]
    assert len(c.switches) >= 2
    modes = [s.to_mode for s in c.switches]
    assert all(a != b for a, b in zip(modes, modes[1:], strict=False))  # alternating
    times = [s.time_s for s in c.switches]
    assert times == sorted(times)
    m = c.metrics()
    assert m["switches"] == len(c.switches) == len(m["switch_log"])
    assert set(m["switch_log"][0]) == {
        "time_s",
        "position_m",
        "cross_track_m",
        "drift_mps",
        "mode",
        "waypoint",
    }
    assert m["cross_track"]["max_abs_m"] >= m["cross_track"]["rms_m"] >= 0


def test_smoothed_band_edge_changes_nothing_that_matters(cross, smooth):
    a, c = smooth["auto"], smooth["collaborative"]
    assert not a.finished and set(IN_BAND) <= {i for i, o in enumerate(a.outcomes) if o == "missed"}
    assert c.finished
    assert c.operator_time_s < 0.5 * cross["manual"].operator_time_s
    sharp = cross["collaborative"]
    assert c.operator_time_s == pytest.approx(sharp.operator_time_s, rel=0.35)
    assert _manual_share(c, inside=True) > 0.5 and _manual_share(c, inside=False) < 0.2


def test_comparison_json(cross, tmp_path):
    import json

    from hri_formal.auv.studies import write_comparison

    files = write_comparison(cross, tmp_path)
    data = json.loads((tmp_path / "comparison.json").read_text())
    assert set(data["modes"]) == {"auto", "manual", "collaborative"}
    for mode, m in data["modes"].items():
        assert m["mode"] == mode
        assert m == json.loads((tmp_path / mode / "metrics.json").read_text())
        assert "switches" in m and "switch_log" in m and "cross_track" in m
    assert data["modes"]["collaborative"]["riccati"]["stop_reason"] == "step limit"
    assert tmp_path / "comparison.json" in files


def test_sweep_on_local_dask_two_cases(design):
    scn = load_scenario(SCENARIO_DIR / "auv_sweep.yaml")
    scn = scn.model_copy(update={"max_time_s": 60.0})
    res = run_sweep(
        scn,
        workers=2,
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


def test_obstacle_request_stop_and_detour(vehicle, tmp_path):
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
    _inputs_within_limits(res, vehicle)
    # eq. 3.9's U = 0 while the operator plans: the propeller off, the vehicle coasting
    stopped = res.mode == 1
    assert stopped.any() and np.all(res.inputs[stopped, 2] == 0.0)
    assert 0.0 < req.speed_at_answer_mps < 1.9  # slowed by its drag, not reversed
    # the record and the figures drawn from it alone: route, Fig. 3.2's stages, sensor/mode
    from hri_formal.auv.record import load_timeseries
    from hri_formal.auv.studies import write_obstacles
    from hri_formal.viz.auv import redraw_auv

    write_obstacles(res, tmp_path, ob, design.config.sensor_range_m)
    back = load_timeseries(tmp_path / "timeseries.json")
    assert back.requests[0]["obstacle"] == 0 and back.sensor_range_m == 25.0
    assert back.sensor.min() >= -25.0 - 1e-9 and back.sensor.max() <= 0.0
    assert np.any(back.sensor > -25.0) and np.array_equal(np.unique(back.mode), [1, 2])
    names = {f.name for f in redraw_auv(tmp_path)}
    assert names == {"route.png", "stages.png", "sensor_mode.png", "inputs.png"}
    assert (tmp_path / "stages.png").stat().st_size > 30000


def _inputs_within_limits(res, vehicle):
    u = res.inputs
    assert np.all(np.abs(u[:, :2]) <= vehicle.fin_max + 1e-12)
    assert np.all(u[:, 2] >= vehicle.rpm_min) and np.all(u[:, 2] <= vehicle.rpm_max)


def test_figures_from_the_recorded_runs(cross, tmp_path):
    from typer.testing import CliRunner

    from hri_formal.auv.currents import BandCurrent
    from hri_formal.auv.studies import write_comparison
    from hri_formal.cli import app

    write_comparison(cross, tmp_path, BandCurrent())
    assert not list(tmp_path.rglob("*.png"))
    # hri figures draws every figure from the records alone (what the commands draw too)
    res = CliRunner().invoke(app, ["figures", str(tmp_path), "-q"])
    assert res.exit_code == 0, res.output
    names = {m: {p.name for p in (tmp_path / m).glob("*.png")} for m in cross}
    assert {"path3d.png", "mode_time.png", "utilization.png", "cross_track.png"} <= names[
        "collaborative"
    ]
    assert "mode_preference.png" in names["collaborative"]
    assert "utilization.png" in names["manual"]
    assert "utilization.png" not in names["auto"]  # no flat utilization plot
    assert "mode_time.png" not in names["auto"] | names["manual"]
    assert (tmp_path / "comparison.png").stat().st_size > 10000
    assert sum(len(v) for v in names.values()) == 5 + 6 + 9
    res = CliRunner().invoke(app, ["figures", str(tmp_path / "auto"), "--format", "svg", "-q"])
    assert res.exit_code == 0
    assert {p.stem for p in (tmp_path / "auto").glob("*.svg")} == {
        p.removesuffix(".png") for p in names["auto"]
    }


def test_timeseries_round_trip(cross):
    from hri_formal.auv.record import MissionSeries, mission_timeseries, preference_map

    c = cross["collaborative"]
    doc = mission_timeseries(c, None, sample_s=0.2)
    got = MissionSeries.from_json(doc)
    idx = np.append(np.arange(0, len(c.t), 2), len(c.t) - 1)  # 0.1 s record, every other
    np.testing.assert_allclose(got.t, c.t[idx], atol=1e-3)
    np.testing.assert_allclose(got.states, c.states[idx], atol=1e-4)
    np.testing.assert_allclose(got.inputs[:, 2], c.inputs[idx, 2], atol=0.05)
    assert np.array_equal(got.mode, c.mode[idx])
    np.testing.assert_allclose(got.cross_track, c.cross_track[idx], atol=1e-4)
    assert got.outcomes == c.outcomes and got.reached_time_s == pytest.approx(c.reached_time_s)
    assert got.operator_time_s == pytest.approx(c.operator_time_s, abs=0.01)
    # the preferred-mode map agrees with eq. 2.13 evaluated directly
    es, ds, modes = got.preference_grid()
    srs = c.srs.final
    for i, j in [(0, 0), (40, 60), (80, 120), (60, 10)]:
        z = np.zeros(12)
        z[8], z[9], z[10], z[11] = es[j], ds[i], 0.1, 1.0
        assert modes[i, j] == srs.mode[int(np.argmin(srs.values(z)))]
    assert preference_map(srs)["rows"] == doc["preference"]["rows"]


def test_metrics_and_timeseries_schemas_refuse_unknown_keys(cross):
    import jsonschema

    from hri_formal.auv.record import mission_timeseries
    from hri_formal.schemas import schema_of

    m = cross["collaborative"].metrics()
    metrics = jsonschema.Draft202012Validator(schema_of("metrics"))
    assert metrics.is_valid(m)
    assert not metrics.is_valid({**m, "colour": "red"})
    assert not metrics.is_valid({**m, "cross_track": {**m["cross_track"], "median_m": 1.0}})
    assert not metrics.is_valid({k: v for k, v in m.items() if k != "switch_log"})
    ts = jsonschema.Draft202012Validator(schema_of("timeseries"))
    doc = mission_timeseries(cross["auto"], None)
    assert ts.is_valid(doc)
    assert not ts.is_valid({**doc, "extra": 1})
    assert not ts.is_valid({**doc, "series": {**doc["series"], "speed": [1.0]}})


@pytest.mark.invalid_outputs
def test_figures_refuse_a_broken_record(cross, tmp_path):
    import json

    from typer.testing import CliRunner

    from hri_formal.auv.studies import write_crosscurrent
    from hri_formal.cli import app

    write_crosscurrent(cross["auto"], tmp_path)
    path = tmp_path / "timeseries.json"
    doc = json.loads(path.read_text())
    del doc["series"]["rpm"]
    path.write_text(json.dumps(doc))
    res = CliRunner().invoke(app, ["figures", str(tmp_path)], env={"COLUMNS": "200"})
    assert res.exit_code == 2
    assert str(path) in res.output and "rpm" in res.output and "Traceback" not in res.output
    doc["series"]["rpm"] = [0.0]  # a column shorter than the others
    path.write_text(json.dumps(doc))
    res = CliRunner().invoke(app, ["figures", str(tmp_path)], env={"COLUMNS": "200"})
    assert res.exit_code == 2 and "differ in length" in res.output


def test_unfinished_run_reports_progress(design):
    scn = load_scenario(SCN).model_copy(update={"max_time_s": 50.0})
    m = run_crosscurrent(scn, "auto", design).metrics()
    assert m["finished"] is False and m["route_completed"] is False
    assert m["waypoint_outcomes"][0] == "pending"
    assert m["next_waypoint_distance_m"] > 5.0
    assert len(m["final_position_m"]) == 3


def test_obstacle_study_finishes_without_contact(vehicle):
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
    _inputs_within_limits(res, vehicle)
    assert np.all(res.inputs[res.mode == 1, 2] == 0.0)


def test_cli_sweep_small_grid(tmp_path):
    import json
    import re

    import yaml
    from typer.testing import CliRunner

    from hri_formal.cli.auv import app

    d = yaml.safe_load((SCENARIO_DIR / "auv_sweep.yaml").read_text())
    d["sweep"] = {"widths_m": [200.0], "centers_m": [0.0], "strengths_mps": [0.1, 0.3]}
    d["max_time_s"] = 40.0
    p = tmp_path / "sweep.yaml"
    p.write_text(yaml.safe_dump(d))
    out = tmp_path / "out"
    res = CliRunner().invoke(app, ["sweep", str(p), "-o", str(out), "--workers", "1"])
    assert res.exit_code == 0, res.output
    assert re.search(r"sweep .*2/2", res.stderr), res.stderr  # the rich progress bar
    quiet = CliRunner().invoke(app, ["sweep", str(p), "-o", str(tmp_path / "q"), "-q"])
    assert quiet.exit_code == 0 and quiet.stderr == ""
    assert quiet.stdout.splitlines()[0] == res.stdout.splitlines()[0]  # the same summary
    rows = (out / "runs.csv").read_text().strip().splitlines()
    assert len(rows) == 3  # header + 2 runs
    m = json.loads((out / "metrics.json").read_text())
    assert m["summary"]["runs"] == 2 and len(m["runs"]) == 2


def test_epsilon_study_table_and_plot(design, tmp_path):
    from hri_formal.auv.studies import run_epsilon_study, write_epsilon_study
    from hri_formal.viz.auv import plot_epsilon_study

    runs = run_epsilon_study(design, [0.3, 0.0], max_steps=2, samples=200)
    assert [r.epsilon for r in runs] == [0.3, 0.0]
    ref = runs[1]
    assert ref.suboptimality == 0.0 and ref.max_pruning_loss <= 1e-9  # eps = 0 is exact
    assert runs[0].final_size <= ref.final_size
    assert runs[0].suboptimality >= 0.0 and all(r.stop_reason == "step limit" for r in runs)
    files = write_epsilon_study(runs, tmp_path)
    rows = (tmp_path / "epsilon_study.csv").read_text().strip().splitlines()
    assert len(rows) == 3 and rows[0].startswith("epsilon,scaling,final_size")
    assert plot_epsilon_study(runs, tmp_path / "eps.png").stat().st_size > 5000
    assert len(files) == 2


def test_anti_chattering_matches_the_operators_reaction_time(design):
    """Without eq. 2.15's term the policy hands over faster than the operator can react."""
    import dataclasses

    scn = load_scenario(SCN).model_copy(update={"max_time_s": 260.0})  # into the band
    reaction = scn.operator.reaction_time_s
    assert reaction > 0

    def stints(d):
        r = run_crosscurrent(scn, "collaborative", d)
        sw = r.switches
        return [b.time_s - a.time_s for a, b in zip(sw, sw[1:], strict=False) if a.to_mode == 1]

    free = dataclasses.replace(design, config=dataclasses.replace(design.config, t_xi_s=0.0))
    short_free = [s for s in stints(free) if s < reaction]
    assert len(short_free) > 20  # manual stints the operator cannot even respond to
    damped = stints(design)
    assert damped and min(damped) > reaction
