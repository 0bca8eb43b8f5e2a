import copy
import json

import numpy as np
import pytest
import scipy.linalg
from _support import SCENARIOS
from typer.testing import CliRunner

from hri_formal.cli import app
from hri_formal.errors import ScenarioError, SimulationError
from hri_formal.mission import check_log, run_json, run_mission
from hri_formal.mission.assignment import trust_assignment, trust_shares
from hri_formal.mission.kinematics import LqrLaw, lqr_law
from hri_formal.mission.protocol import Intent, resolve
from hri_formal.mission.trust import TrustModel, human_performance, utilization
from hri_formal.scenario import Goal, TrustParams, load_scenario, scenario_from_dict

# -- trust (eqs. 4.3-4.7) ---------------------------------------------------------------------


def test_trust_equation_by_hand():
    p = TrustParams(
        A=0.9, B1=0.1, B2=0.05, C1=0.2, C2=0.1, D1=0.3, D2=0.2, C_O=1.0, C_G=2.0, C_H=-1.0
    )
    m = TrustModel(p, {"r": 0.5})
    # k=1: P_R = 1*2 + 2*1 = 4, P_H = 0.8, F = -1*0; previous P_R = 0, P_H = 1, F = 0
    t1 = m.update("r", obstacles_detected=2, goals_reached=1, p_human=0.8, faults=0)
    assert t1 == pytest.approx(0.9 * 0.5 + 0.1 * 4 - 0 + 0.2 * 0.8 - 0.1 * 1.0 + 0 - 0)
    # k=2: one fault: F = -1; P_R = 4 (unchanged), P_H = 0.8
    t2 = m.update("r", 2, 1, 0.8, 1)
    expected = 0.9 * t1 + 0.1 * 4 - 0.05 * 4 + 0.2 * 0.8 - 0.1 * 0.8 + 0.3 * -1 - 0.2 * 0
    assert t2 == pytest.approx(min(1.0, max(0.0, expected)))


def test_trust_is_clipped_and_faults_lower_it():
    m = TrustModel(TrustParams(), {"r": 0.5})
    before = m.update("r", 3, 0, 1.0, 0)
    after = m.update("r", 3, 0, 1.0, 1)
    assert after == pytest.approx(before - 0.2)
    for _ in range(100):
        m.update("r", 1000, 1000, 1.0, 1)
    assert 0.0 <= m.trust("r") <= 1.0


def test_utilization_and_human_performance():
    g = 0.0
    for _ in range(200):
        g = utilization(g, 1, 20.0)
        assert 0.0 <= g <= 1.0
    assert g == pytest.approx(1 - (1 - 1 / 20) ** 200)
    for _ in range(100):
        g = utilization(g, 0, 20.0)
    assert g < 0.01
    assert human_performance(0.5, True, 0) == pytest.approx(0.5)
    assert human_performance(0.5, True, 3) == pytest.approx(1 - 0.5**4)
    assert human_performance(0.3, False, 3) == pytest.approx(0.7)


# -- assignment ---------------------------------------------------------------------------------


def test_shares_follow_trust():
    assert trust_shares({"a": 0.5, "b": 0.5, "c": 0.5}, 6) == {"a": 2, "b": 2, "c": 2}
    s = trust_shares({"a": 0.9, "b": 0.3, "c": 0.3}, 6)
    assert sum(s.values()) == 6 and s["a"] > s["b"] and s["a"] > s["c"]
    assert trust_shares({"a": 0.8, "b": 0.0}, 3) == {"a": 3, "b": 0}
    more = trust_shares({"a": 0.7, "b": 0.5}, 10)
    assert more["a"] >= more["b"]


def test_assignment_minimizes_distance_within_shares():
    goals = [Goal(f"g{i}", frozenset({(i, 0)})) for i in range(4)]
    pos = {"a": 0, "b": 3}
    asg = trust_assignment(
        goals, [], {"a": 0.5, "b": 0.5}, lambda r, g: abs(pos[r] - min(g.cells)[0])
    )
    assert {g.prop for g in asg["a"]} == {"g0", "g1"}
    assert {g.prop for g in asg["b"]} == {"g2", "g3"}


# -- protocol (section 4.3.1) --------------------------------------------------------------------


def intent(rid, cell, nxt=None, ahead=(), priority=1):
    return Intent(rid, cell, (nxt,) if nxt else (), tuple(ahead), priority)


always = lambda a, b: True  # noqa: E731


def test_crossing_lower_priority_waits():
    d = resolve(
        {
            "a": intent("a", (2, 3), (3, 3), priority=2),
            "b": intent("b", (3, 2), (3, 3), priority=1),
        },
        always,
    )
    assert d["a"].action == "go" and d["a"].control
    assert d["b"].action == "wait" and d["b"].conflict == "crossing" and not d["b"].control
    assert d["b"].communication and d["b"].observation


def test_head_on_lower_priority_replans():
    d = resolve(
        {
            "a": intent("a", (1, 1), (2, 1), [(3, 1)], 2),
            "b": intent("b", (3, 1), (2, 1), [(1, 1)], 1),
        },
        always,
    )
    assert d["b"].action == "replan" and d["b"].conflict == "head_on"
    assert d["a"].action in ("go", "wait")
    swap = resolve(
        {
            "a": intent("a", (1, 1), (2, 1), priority=1),
            "b": intent("b", (2, 1), (1, 1), priority=5),
        },
        always,
    )
    assert swap["a"].action == "replan" and swap["b"].action != "go"  # no swap happens


def test_blocked_chain_waits_and_following_goes():
    d = resolve(
        {
            "a": intent("a", (0, 0), (1, 0)),
            "b": intent("b", (1, 0), (2, 0)),
            "c": intent("c", (2, 0)),  # stays: b cannot enter, so a cannot either
        },
        always,
    )
    assert d["c"].action == "stay" and d["b"].action == "wait" and d["a"].action == "wait"
    follow = resolve({"a": intent("a", (0, 0), (1, 0)), "b": intent("b", (1, 0), (2, 0))}, always)
    assert follow["a"].action == follow["b"].action == "go"


def test_out_of_range_sees_nothing_and_groups_are_exempt():
    d = resolve(
        {"a": intent("a", (0, 0), (1, 1)), "b": intent("b", (2, 1), (1, 1))}, lambda a, b: False
    )
    assert not d["a"].communication and not d["b"].communication
    g = resolve(
        {
            "a": intent("a", (1, 1), (2, 1), [(3, 1)], 2),
            "b": intent("b", (3, 1), (3, 0), [(2, 1)], 1),
        },
        always,
        groups=[frozenset({"a", "b"})],
    )
    assert g["a"].action == "go" and g["b"].action == "go"


# -- kinematics ----------------------------------------------------------------------------------


def test_lqr_gain_matches_riccati():
    law = lqr_law(0.1, q=1.0, r=0.01)
    a, b = np.eye(2), 0.1 * np.eye(2)
    p = scipy.linalg.solve_discrete_are(a, b, np.eye(2), 0.01 * np.eye(2))
    k = np.linalg.inv(0.01 * np.eye(2) + b.T @ p @ b) @ b.T @ p
    np.testing.assert_allclose(law.K, k, rtol=1e-10)
    # scalar closed form: P = (q dt^2 + sqrt(q^2 dt^4 + 4 dt^2 q r)) / (2 dt^2)
    dt, q, r = 0.1, 1.0, 0.01
    pp = (q * dt**2 + np.sqrt(q**2 * dt**4 + 4 * dt**2 * q * r)) / (2 * dt**2)
    assert law.K[0, 0] == pytest.approx(dt * pp / (r + dt**2 * pp))
    assert 0 < law.contraction < 1


def test_lqr_moves_straight_without_overshoot():
    law = lqr_law(0.1)
    x = np.array([0.5, 0.5])
    target = np.array([1.5, 0.5])
    for _ in range(30):
        x, _ = law.step(x, target)
        assert 0.5 <= x[0] <= 1.5 and x[1] == pytest.approx(0.5)
    assert np.linalg.norm(x - target) < 1e-6


# -- missions --------------------------------------------------------------------------------------


def run(name, **kw):
    sc = load_scenario(SCENARIOS / f"{name}.yaml")
    log = run_mission(sc, **kw)
    return sc, log, check_log(log)


def kinds(log, kind):
    return [e for e in log.events if e["type"] == kind]


def assert_clean(result):
    assert result["all_goals_reached"], result
    assert result["collisions"] == 0 and result["obstacle_contacts"] == 0, result
    assert result["spec_satisfied"], result


def test_crossing_scenario():
    sc, log, res = run("crossing")
    assert_clean(res)
    waits = kinds(log, "wait")
    assert waits and all(e["robot"] == "r2" and e["conflict"] == "crossing" for e in waits)
    assert any(not row[3] for row in log.robots["r2"].propositions)  # control false while waiting
    assert res["min_distance_m"] >= sc.protocol.min_separation


def test_head_on_scenario():
    _, log, res = run("head_on")
    assert_clean(res)
    replans = [e for e in kinds(log, "replan") if "head_on" in e["reason"]]
    assert replans and all(e["robot"] == "r2" for e in replans)
    assert not kinds(log, "supervisor")


def test_deadlock_goes_to_the_supervisor():
    _, log, res = run("deadlock")
    assert_clean(res)
    sup = kinds(log, "supervisor")
    assert sup and sup[-1]["outcome"] == "planned"
    # one robot stepped into the pocket
    visited = {tuple(c[1:]) for rid in ("r1", "r2") for c in log.robots[rid].cells}
    assert (3, 0) in visited


def test_fig44_trust_decides_the_path():
    _, low, res_low = run("fig44_low")
    _, high, res_high = run("fig44_high")
    assert_clean(res_low) and assert_clean(res_high)
    assert not kinds(low, "human_plan_start")
    assert kinds(high, "human_plan_start")
    low_cells = {tuple(c[1:]) for c in low.robots["r1"].cells}
    high_cells = {tuple(c[1:]) for c in high.robots["r1"].cells}
    assert (4, 1) not in low_cells and (4, 1) in high_cells  # through the gap only with trust
    assert high.steps < low.steps


def test_release_fault_lowers_trust_and_reassigns():
    _, log, res = run("gap_fault")
    assert_clean(res)
    fault = kinds(log, "fault")
    assert len(fault) == 1
    assert kinds(log, "human_plan_release")[0]["distance"] <= 0.15
    step = fault[0]["step"]
    trust = log.robots["r1"].trust
    before = [t for s, t in trust if s < step][-1]
    after = [t for s, t in trust if s >= step][0]
    assert after < before - 0.15
    assert [e for e in kinds(log, "reassignment") if e["step"] >= step]
    # it went back to a free cell before planning again
    modes = [m for _, m in log.robots["r1"].modes]
    assert "returning" in modes


def test_replans_when_an_obstacle_appears_on_the_plan():
    sc = scenario_from_dict(
        {
            "name": "wall",
            "workspace": {"cols": 8, "rows": 5, "obstacles": [[4, 1], [4, 2], [4, 3]]},
            "robots": [
                {
                    "id": "r1",
                    "start": [0, 2],
                    "sensor_range": 1.5,
                    "comm_range": 3.0,
                    "final_goals": [[7, 2]],
                }
            ],
        }
    )
    log = run_mission(sc)
    res = check_log(log)
    assert_clean(res)
    assert any(e["reason"] == "obstacle on the plan" for e in kinds(log, "replan"))
    assert kinds(log, "obstacle_detected")


def test_isr_mission_end_to_end():
    _, log, res = run("isr")
    assert_clean(res)
    assert len(log.robots) == 3 and log.finished
    assert kinds(log, "human_plan_start") and kinds(log, "fault") and kinds(log, "reassignment")
    assert all(a["verified"] for a in log.assignments)
    # equal initial trust gives equal shares
    first = log.assignments[0]["goals"]
    assert sorted(len(v) for v in first.values()) == [2, 2, 2]


def test_same_seed_same_record():
    sc = load_scenario(SCENARIOS / "gap_fault.yaml")
    a, b = run_mission(sc), run_mission(sc)
    ja, jb = run_json(a, check_log(a)), run_json(b, check_log(b))
    assert json.dumps(ja) == json.dumps(jb)


def test_bisimulation_violation_is_an_error(monkeypatch):
    import hri_formal.mission.loop as loop

    overshoot = LqrLaw(0.1, np.eye(2) * 19.0)  # closed loop factor -0.9: overshoots
    monkeypatch.setattr(loop, "lqr_law", lambda dt: overshoot)
    sc = load_scenario(SCENARIOS / "head_on.yaml")
    with pytest.raises(SimulationError, match="bisimulation"):
        run_mission(sc)


def test_checker_sees_collisions_and_contacts():
    sc, log, res = run("crossing")
    bad = copy.deepcopy(log)
    # put r2 on r1's trajectory: every sample too close, and a shared cell
    bad.robots["r2"].trajectory = copy.deepcopy(log.robots["r1"].trajectory)
    bad.robots["r2"].cells = copy.deepcopy(log.robots["r1"].cells)
    res_bad = check_log(bad)
    assert res_bad["collisions"] > 0 and not res_bad["spec_satisfied"]
    sc44, log44, _ = run("fig44_low")
    bad44 = copy.deepcopy(log44)
    bad44.robots["r1"].trajectory[5] = [0.5, 2.0, 1.5]  # inside the first obstacle
    assert check_log(bad44)["obstacle_contacts"] == 1


def test_mission_rejects_eight_connectivity():
    sc = scenario_from_dict(
        {
            "name": "e",
            "workspace": {"cols": 3, "rows": 3, "connectivity": 8},
            "robots": [{"id": "r", "start": [0, 0]}],
        }
    )
    with pytest.raises(ScenarioError, match="connectivity 4"):
        run_mission(sc)


def test_hri_run_cli(tmp_path):
    runner = CliRunner()
    res = runner.invoke(
        app, ["run", str(SCENARIOS / "crossing.yaml"), "--out", str(tmp_path), "-q"]
    )
    assert res.exit_code == 0, res.output
    doc = json.loads((tmp_path / "run.json").read_text())
    assert doc["result"]["spec_satisfied"] and doc["scenario"] == "crossing"
    assert doc["robots"]["r1"]["cells"][0] == [0, 0, 3]
    assert doc["robots"]["r1"]["trajectory"][0] == [0.0, 0.5, 3.5]
    for f in ("paths.png", "trust.png", "snapshots.png", "run.gif"):
        assert (tmp_path / f).stat().st_size > 1000
    res = runner.invoke(
        app,
        [
            "run",
            str(SCENARIOS / "head_on.yaml"),
            "--out",
            str(tmp_path / "n"),
            "--no-figures",
            "-q",
            "--seed",
            "3",
        ],
    )
    assert res.exit_code == 0 and not (tmp_path / "n" / "run.gif").exists()
    assert json.loads((tmp_path / "n" / "run.json").read_text())["seed"] == 3
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "name: b\nworkspace: {cols: 3, rows: 3}\n"
        "robots: [{id: r, start: [0, 0], initial_trust: 2}]\n"
    )
    res = runner.invoke(app, ["run", str(bad), "--out", str(tmp_path / "b")])
    assert (
        res.exit_code == 2
        and "robots[0].initial_trust" in res.output
        and "Traceback" not in res.output
    )


def test_walled_in_goal_is_given_up_and_the_rest_is_done():
    """[0, 0] is walled in by obstacles r1 only finds on the way: it reaches [5, 4] anyway,
    gives [0, 0] up, and the mission ends long before max_steps, reported as not done."""
    sc = scenario_from_dict(
        {
            "name": "walled",
            "workspace": {"cols": 6, "rows": 5, "obstacles": [[1, 0], [0, 1], [1, 1]]},
            "robots": [{"id": "r1", "start": [4, 2], "goals": [[0, 0], [5, 4]]}],
            "max_steps": 4000,
        },
        "walled.yaml",
    )
    log = run_mission(sc)
    res = check_log(log)
    gave_up = kinds(log, "goal_unreachable")
    assert [e["goal"] for e in gave_up] == [[0, 0]]
    assert res["missing_goals"] == [[0, 0]] and not res["all_goals_reached"]
    assert log.robots["r1"].goals_reached == [[5, 4]]
    assert not log.finished and log.steps < 400
