"""Eq. 4.2 on the record: the collision term, moves of the transition system, truncated runs,
the seeded human model of the simulated operator."""

import copy
import json

import pytest
from _support import SCENARIOS
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from hri_formal.cli import app
from hri_formal.cli.common import dumps_json
from hri_formal.mission import HumanModel, check_log, run_json, run_mission
from hri_formal.mission.messages import OperatorRequest
from hri_formal.mission.protocol import Intent, resolve
from hri_formal.scenario import load_scenario, scenario_from_dict


def scenario(name, **changes):
    sc = load_scenario(SCENARIOS / f"{name}.yaml")
    data = copy.deepcopy(dict(sc.raw))
    for key, value in changes.items():
        data[key] = dict(data.get(key, {}), **value) if isinstance(value, dict) else value
    return scenario_from_dict(data, sc.source)


@pytest.fixture(scope="module")
def crossing_log():
    return run_mission(load_scenario(SCENARIOS / "crossing.yaml"))


# -- (1) the collision term G (c & o -> !u) ---------------------------------------------------


def test_right_of_way_robot_does_not_observe_a_conflict_it_does_not_yield_on():
    a = Intent("a", (0, 1), ((1, 1),), (), priority=2)
    b = Intent("b", (1, 0), ((1, 1),), (), priority=1)
    d = resolve({"a": a, "b": b}, lambda i, j: True)
    assert d["b"].observation and not d["b"].control and d["b"].action == "wait"
    assert d["a"].communication and not d["a"].observation and d["a"].control


def test_a_robot_on_a_human_path_holds_its_cell_and_enters_no_occupied_cell():
    # r2 follows a human path west out of [3, 5]; r3 wants [3, 5] from below. Between cell
    # midpoints r3 could follow a leaving robot, but r2 may stay in [3, 5] for much of the
    # move (seed 77 of the random missions came within 0.38 m): r3 waits.
    human = Intent("r2", (3, 5), ((2, 5),), (), priority=0, free=True)
    below = Intent("r3", (3, 4), ((3, 5),), (), priority=9)
    d = resolve({"r2": human, "r3": below}, lambda i, j: True)
    assert d["r3"].action == "wait" and d["r3"].conflict == "blocked" and d["r2"].action == "go"
    plain = Intent("r2", (3, 5), ((2, 5),), (), priority=0)
    assert resolve({"r2": plain, "r3": below}, lambda i, j: True)["r3"].action == "go"
    # and on a human path it does not enter the cell of a robot that is leaving it
    leaving = Intent("r4", (2, 5), ((1, 5),), (), priority=0)
    d = resolve({"r2": human, "r4": leaving}, lambda i, j: True)
    assert d["r2"].action == "wait" and d["r4"].action == "go"
    assert d["r2"].observation and not d["r2"].control and not d["r4"].observation


def test_collision_term_holds_on_a_run_with_conflicts(crossing_log):
    result = check_log(crossing_log)
    observed = [
        row for rl in crossing_log.robots.values() for row in rl.propositions if row[1] and row[2]
    ]
    assert observed, "crossing.yaml should make a robot observe a conflict"
    assert all(not row[3] for row in observed)
    assert result["collision_term"] == {"r1": True, "r2": True}
    assert result["verdict"] == "satisfied" and result["spec_satisfied"]


def test_collision_term_broken_in_the_trace_fails_the_check(crossing_log):
    log = copy.deepcopy(crossing_log)
    rid, k = next(
        (rid, k)
        for rid, rl in log.robots.items()
        for k, row in enumerate(rl.propositions)
        if row[1] and row[2]
    )
    log.robots[rid].propositions[k][3] = True  # kept control although it observed a conflict
    result = check_log(log)
    assert result["collision_term"][rid] is False
    assert result["collision_term_steps"][rid] == [log.robots[rid].propositions[k][0]]
    assert result["verdict"] == "violated" and not result["spec_satisfied"]
    assert any("G (c & o -> !u)" in v or "c & o" in v for v in result["violations"])


# -- (3) moves of the transition system, from the trace ---------------------------------------


def test_decision_cells_that_are_not_a_move_fail_the_check(crossing_log):
    log = copy.deepcopy(crossing_log)
    per = log.scenario.protocol.steps_per_move
    cells = log.robots["r1"].cells
    k = next(i for i, row in enumerate(cells) if row[0] == 2 * per)
    x, y = cells[k][1:]
    for row in cells[k - per + 1 : k + 1]:  # the same cell: not a jump between samples
        row[1], row[2] = x, y
    jump = next(
        (x + dx, y + dy)
        for dx, dy in ((2, 0), (-2, 0), (0, 2), (0, -2))
        if 0 <= x + dx < 8 and 0 <= y + dy < 8
    )
    for row in cells[k + 1 : k + per + 1]:
        row[1], row[2] = jump
    result = check_log(log)
    assert {"robot": "r1", "step": 3 * per, "from": [x, y], "to": list(jump)} in result[
        "illegal_moves"
    ]
    assert result["verdict"] == "violated"


def test_diagonal_decision_moves_are_illegal_in_robot_mode(crossing_log):
    log = copy.deepcopy(crossing_log)
    per = log.scenario.protocol.steps_per_move
    cells = log.robots["r2"].cells
    k = next(i for i, row in enumerate(cells) if row[0] == per)
    x, y = cells[k - per][1:]
    for row in cells[k - per + 1 : k + 1]:
        row[1], row[2] = x + 1, y + 1
    assert check_log(log)["illegal_moves"]
    assert not check_log(crossing_log)["illegal_moves"]


# -- (4) truncated runs -----------------------------------------------------------------------


def test_liveness_on_a_truncated_run_is_unknown(crossing_log):
    log = copy.deepcopy(crossing_log)
    assert check_log(log)["verdict"] == "satisfied"
    log.done_reason = "max_steps"  # the same trace, stopped by the step bound
    result = check_log(log)
    assert result["truncated"] and result["verdict"] == "unknown"
    assert not result["spec_satisfied"]
    assert any(u.startswith("F G") for u in result["unknown"])


def test_truncated_run_exits_3(tmp_path):
    sc = load_scenario(SCENARIOS / "crossing.yaml")
    data = copy.deepcopy(dict(sc.raw))
    data["max_steps"] = 20
    path = tmp_path / "short.yaml"
    path.write_text(json.dumps(data))
    res = CliRunner().invoke(app, ["run", str(path), "--out", str(tmp_path / "o"), "--no-figures"])
    assert res.exit_code == 3, res.output
    assert "max_steps" in res.output
    out = json.loads((tmp_path / "o" / "run.json").read_text())
    assert out["done_reason"] == "max_steps" and out["result"]["verdict"] == "unknown"


# -- (5) the seed drives the human model ------------------------------------------------------


def _record(log):
    return dumps_json(run_json(log, check_log(log)))


@pytest.fixture(scope="module")
def gap_runs():
    sc = load_scenario(SCENARIOS / "gap_fault.yaml")
    return {s: run_mission(sc, seed=s) for s in (0, 7)}


def test_same_seed_same_run(gap_runs):
    again = run_mission(load_scenario(SCENARIOS / "gap_fault.yaml"), seed=0)
    assert _record(again) == _record(gap_runs[0])


def test_different_seeds_different_operator_timing(gap_runs):
    def timing(log):
        return [
            (e["request"]["kind"], e["answer"] and e["answer"]["step"]) for e in log.operator_log
        ]

    assert gap_runs[0].operator_log and gap_runs[7].operator_log
    assert timing(gap_runs[0]) != timing(gap_runs[7])
    for log in gap_runs.values():  # an answer comes after its request
        assert all(
            e["answer"] is None or e["answer"]["step"] > e["request"]["step"]
            for e in log.operator_log
        )
        assert check_log(log)["verdict"] == "satisfied"


def test_ideal_operator_ignores_the_seed():
    sc = scenario("gap_fault", operator={"model": "ideal"})
    a, b = run_mission(sc, seed=0), run_mission(sc, seed=7)
    ja, jb = run_json(a, check_log(a)), run_json(b, check_log(b))
    assert ja.pop("seed") == 0 and jb.pop("seed") == 7
    assert dumps_json(ja) == dumps_json(jb)
    assert all(e["answer"]["step"] == e["request"]["step"] for e in a.operator_log)


def test_human_model_delays_noise_and_declines():
    h = HumanModel(dt=0.1, reaction_time=1.0, reaction_spread=0.5, seed=3)
    reqs = [OperatorRequest(i, "consent", "r1", 0, 100, {}) for i in range(400)]
    delays = [h.delay(h.rng(r), 1.0, 0.5) for r in reqs]
    mean = sum(delays) / len(delays)
    assert 9 <= mean <= 12  # ~1 s at 0.1 s per step (ceil adds half a step)
    assert len(set(delays)) > 5
    assert delays == [h.delay(h.rng(r), 1.0, 0.5) for r in reqs]  # per request, reproducible
    other = HumanModel(dt=0.1, seed=4)
    assert delays != [other.delay(other.rng(r), 1.0, 0.5) for r in reqs]


# -- (2) only verified assignments are used; informative obligations ---------------------------


def _grid(**extra):
    data = {
        "name": "asg",
        "workspace": {"cols": 6, "rows": 6, "obstacles": [[1, 0], [0, 1], [1, 1]]},
        "robots": [
            {"id": "r1", "start": [0, 0], "initial_trust": 0.1},
            {"id": "r2", "start": [5, 0], "initial_trust": 0.9},
        ],
        "goals": [[4, 4]],
        "obstacles_known": True,
        "operator": {"model": "ideal"},
    }
    data.update(extra)
    return scenario_from_dict(data, "<test>")


def test_an_assignment_that_fails_its_obligations_is_not_used():
    # r1 is walled in: the scenario's assignment gives it a goal it cannot reach
    log = run_mission(_grid(assignment={"r1": [[4, 4]]}))
    rejected = [e for e in log.events if e["type"] == "assignment_rejected"]
    assert rejected and rejected[0]["candidate"] == "scenario"
    assert "r1 implements its contract" in rejected[0]["failed"]
    used = log.assignments[0]
    assert used["verified"] and used["candidate"] == "trust"
    assert used["goals"] == {"r1": [], "r2": [[4, 4]]}
    result = check_log(log)
    assert result["verdict"] == "satisfied"
    assert [4, 4] in log.robots["r2"].goals_reached


def test_no_verified_assignment_leaves_the_goals_unassigned():
    sc = _grid(  # equal trust: each robot gets one goal, r1's is out of its reach
        goals=[[4, 4], [5, 5]],
        robots=[{"id": "r1", "start": [0, 0]}, {"id": "r2", "start": [5, 0]}],
    )
    log = run_mission(sc)
    assert [e["candidate"] for e in log.events if e["type"] == "assignment_rejected"] == [
        "trust"
    ]  # "balanced" is the same split
    assert log.assignments[0]["verified"] is False
    assert log.assignments[0]["goals"] == {"r1": [], "r2": []}
    assert check_log(log)["verdict"] == "violated"


def _obligations(data, assignment=None):
    from hri_formal.contracts.decomposition import check_obligations, decompose

    sc = scenario_from_dict(data, "<test>")
    return {
        (o.kind, o.robot): o.holds
        for o in check_obligations(decompose(sc, assignment), 30).obligations
    }


def test_environment_obligation_fails_for_overlapping_final_goals():
    base = {
        "name": "env",
        "workspace": {"cols": 5, "rows": 5},
        "robots": [
            {"id": "r1", "start": [0, 0], "final_goals": [[2, 2]]},
            {"id": "r2", "start": [4, 4], "final_goals": [[4, 0]]},
        ],
    }
    ok = _obligations(base)
    assert ok[("environment", "r1")] and ok[("environment", "r2")]
    assert ok[("implementation", "r1")] and ok[("implementation", "r2")]
    clash = copy.deepcopy(base)
    clash["robots"][1]["final_goals"] = [[2, 2]]  # both must end in [2, 2]
    bad = _obligations(clash)
    assert bad[("environment", "r1")] is False and bad[("environment", "r2")] is False


def test_implementation_and_coverage_fail_for_bad_decompositions():
    data = {
        "name": "cov",
        "workspace": {"cols": 5, "rows": 5, "obstacles": [[1, 0], [0, 1], [1, 1]]},
        "robots": [{"id": "r1", "start": [0, 0]}, {"id": "r2", "start": [4, 4]}],
        "goals": [[3, 3]],
        "obstacles_known": True,
    }
    g = scenario_from_dict(data, "<test>").goals[0]
    walled = _obligations(data, {"r1": (g,), "r2": ()})
    assert walled[("implementation", "r1")] is False
    missing = _obligations(data, {"r1": (), "r2": ()})
    assert missing[("coverage", None)] is False and missing[("composition", None)] is False
    good = _obligations(data, {"r1": (), "r2": (g,)})
    assert all(v is True for v in good.values())


# -- (3) the abstraction check in the loop, both ways; human paths ------------------------------


def test_a_move_that_does_not_complete_is_a_simulation_error(monkeypatch):
    import numpy as np

    import hri_formal.mission.loop as loop
    from hri_formal.errors import SimulationError
    from hri_formal.mission.kinematics import LqrLaw

    # a sluggish law: after one move the robot is still 0.6 m short of the next midpoint
    monkeypatch.setattr(loop, "lqr_law", lambda dt: LqrLaw(0.1, np.eye(2) * 0.5))
    with pytest.raises(SimulationError, match="did not complete"):
        run_mission(load_scenario(SCENARIOS / "head_on.yaml"))


@pytest.fixture(scope="module")
def human_log():
    return run_mission(scenario("fig44_high", operator={"model": "ideal"}))


def test_human_path_cells_are_checked_against_the_operators_path(human_log):
    start = next(e for e in human_log.events if e["type"] == "human_plan_start")
    assert not check_log(human_log)["illegal_moves"]
    log = copy.deepcopy(human_log)
    allowed = {tuple(c) for c in start["cells"]}
    rid = start["robot"]
    row = next(r for r in log.robots[rid].cells if r[0] == start["step"] + 3)
    off = next(
        (row[1] + dx, row[2] + dy)
        for dx, dy in ((1, 1), (-1, 1), (1, -1), (-1, -1), (0, 1), (1, 0), (0, -1), (-1, 0))
        if (row[1] + dx, row[2] + dy) not in allowed and 0 <= row[1] + dx < 5
    )
    row[1], row[2] = off
    bad = check_log(log)["illegal_moves"]
    assert {"robot": rid, "step": row[0], "from": bad[0]["from"], "to": list(off)} in bad


class LoopingOperator:
    """The ideal operator, but its paths first loop inside the robot's cell (1.4 m)."""

    def __new__(cls, threshold):
        from hri_formal.mission import Operator, OperatorAnswer, SimulatedOperator

        class _Op(Operator):
            def __init__(self):
                self.inner = SimulatedOperator(threshold)

            def ask(self, request, context):
                self.inner.ask(request, context)

            def poll(self, step):
                out = []
                for a in self.inner.poll(step):
                    if a.path:
                        (x, y), q = a.path[0], 0.35
                        loop_ = [(x, y), (x + q, y), (x + q, y + q), (x - q, y + q), (x - q, y)]
                        a = OperatorAnswer(a.request, a.accept, a.step, (*loop_, *a.path))
                    out.append(a)
                return out

        return _Op()


def test_a_human_path_always_advances_also_inside_one_cell():
    sc = scenario("fig44_high", operator={"model": "ideal"})
    log = run_mission(sc, operator=LoopingOperator(sc.operator.consent_threshold))
    start = next(e for e in log.events if e["type"] == "human_plan_start")
    assert start["length_m"] > 1.4
    reached = [e for e in log.events if e["type"] == "goal_reached"]
    assert reached and reached[0]["robot"] == start["robot"]  # on the human path
    assert dict(log.robots[start["robot"]].modes)[start["step"]] == "human"
    assert log.done_reason == "all goals reached"
    assert check_log(log)["verdict"] == "satisfied"


def _consecutive_waits(log, rid):
    steps = [e["decision"] for e in log.events if e["type"] == "wait" and e["robot"] == rid]
    best = run = 0
    for a, b in zip([None, *steps], steps, strict=False):
        run = run + 1 if a is not None and b == a + 1 else 1
        best = max(best, run)
    return best


def _assert_eq_4_2(log):
    result = check_log(log)
    assert log.done_reason == "all goals reached"
    assert result["verdict"] == "satisfied", result["violations"]
    assert result["collisions"] == result["obstacle_contacts"] == 0
    assert all(result["collision_term"].values()) and not result["illegal_moves"]


def test_a_human_path_blocked_by_a_robot_with_work_left_is_cleared_after_the_wait_bound():
    # r1 follows the operator's path up a one-cell corridor; r2 (higher priority, its goal
    # at the corridor's foot) comes down it: head-on, r1 loses but cannot replan on a human
    # path, and r2 (not idle: it has a goal left) has no way round r1. It hung for ever.
    sc = load_scenario(SCENARIOS / "human_blocked.yaml")
    log = run_mission(sc)
    bound = sc.protocol.wait_bound
    start = next(e for e in log.events if e["type"] == "human_plan_start")
    assert start["robot"] == "r1"
    aside = [e for e in log.events if e["type"] == "give_way" and e.get("reason") == "wait_bound"]
    assert aside and aside[0]["robot"] == "r2" and aside[0]["to"] == "r1"
    assert tuple(aside[0]["cell"]) not in {tuple(c) for c in start["cells"]}
    # the wait bound, then one step while r2 leaves the cell r1 enters next (a robot on a
    # human path enters no cell another robot is in)
    assert _consecutive_waits(log, "r1") <= bound + 2
    # r1 kept the operator's path and reached its goal on it
    assert not [e for e in log.events if e["type"] == "human_plan_release"]
    reached = next(e for e in log.events if e["type"] == "goal_reached" and e["robot"] == "r1")
    end = next(e for e in log.events if e["type"] == "human_plan_end")
    assert reached["step"] == end["step"] and reached["goal"] == start["goal"]
    assert any(e["type"] == "goal_reached" and e["robot"] == "r2" for e in log.events)
    _assert_eq_4_2(log)


class NotifiedOperator:
    """The ideal operator, keeping what it is told."""

    def __new__(cls, threshold):
        from hri_formal.mission import Operator, SimulatedOperator

        class _Op(Operator):
            def __init__(self):
                self.inner = SimulatedOperator(threshold)
                self.told = []

            def ask(self, request, context):
                self.inner.ask(request, context)

            def poll(self, step):
                return self.inner.poll(step)

            def notify(self, kind, step, data):
                self.told.append((kind, dict(data)))

        return _Op()


def test_a_blocked_human_path_no_robot_can_clear_is_given_up_to_the_supervisor(monkeypatch):
    # as above, but no robot can move aside: r1 gives the operator's path up (not a fault),
    # the operator is told, and in robot mode the supervisor plans the two round each other
    import hri_formal.mission.conflicts as conflicts

    monkeypatch.setattr(conflicts, "_aside", lambda m, rb, keep: [])
    sc = load_scenario(SCENARIOS / "human_blocked.yaml")
    op = NotifiedOperator(sc.operator.consent_threshold)
    log = run_mission(sc, operator=op)
    rel = [e for e in log.events if e["type"] == "human_plan_release"]
    assert len(rel) >= 1 and rel[0]["robot"] == "r1"
    assert rel[0]["reason"] == "blocked" and rel[0]["others"] == ["r2"]
    assert rel[0]["waits"] == sc.protocol.wait_bound + 1
    assert ("human_plan_release", rel[0]) in op.told
    assert not [e for e in log.events if e["type"] == "fault"]
    before = [v for s, v in log.robots["r1"].trust if s < rel[0]["step"]][-1]
    after = [v for s, v in log.robots["r1"].trust if s >= rel[0]["step"]]
    assert min(after) > before - sc.trust.D1 / 2  # a fault would drop it by D1
    modes = dict(log.robots["r1"].modes)
    assert modes[rel[0]["step"]] == "robot"  # handed to planning from its (free) cell
    sup = [e for e in log.events if e["type"] == "supervisor" and e["step"] >= rel[0]["step"]]
    assert sup and set(sup[0]["robots"]) == {"r1", "r2"} and sup[0]["outcome"] == "planned"
    _assert_eq_4_2(log)


# -- (6, 7) the thesis's ISR storyline (section 4.5, Figs. 4.6-4.8) ----------------------------


@pytest.fixture(scope="module")
def isr_log():
    return run_mission(load_scenario(SCENARIOS / "isr.yaml"))


def test_isr_tells_the_thesis_story(isr_log):
    log = isr_log
    ev = [e for e in log.events if e["type"] != "obstacle_detected"]
    kinds = [(e["type"], e.get("robot")) for e in ev]

    def first(kind, robot=None, after=-1):
        return next(
            i
            for i, (k, r) in enumerate(kinds)
            if i > after and k == kind and (robot is None or r == robot)
        )

    def trust(rid, step):
        return [v for s, v in log.robots[rid].trust if s <= step][-1]

    # r2 gains trust first and is paired with the operator; its path is released near an
    # obstacle it had not sensed, a fault that drops its trust
    paired = first("human_plan_start")
    assert kinds[paired][1] == "r2"
    released = first("human_plan_release", "r2", paired)
    fault = first("fault", "r2", released - 1)
    step = ev[fault]["step"]
    before = [v for s, v in log.robots["r2"].trust if s < step][-1]
    after = [v for s, v in log.robots["r2"].trust if s > step][0]
    assert after < before
    # its goal moves to r1, trusted more than the faulty r2, by the documented rule (the
    # shares by trust, the goals to the slots by least total distance: see below)
    goal = ev[paired]["goal"]
    again = first("reassignment", None, fault)
    assert goal in ev[again]["goals"]["r1"] and goal not in ev[again]["goals"]["r2"]
    at = ev[again]["step"]
    assert trust("r1", at) > trust("r2", at)
    assert not ev[again]["goals"]["r2"]  # the faulty robot's load decreased to nothing
    # r1 is paired and reaches that goal itself, following the operator's plan
    second = first("human_plan_start", "r1", again)
    assert ev[second]["goal"] == goal
    reached = next(e for e in ev if e["type"] == "goal_reached" and e["goal"] == goal)
    assert reached["robot"] == "r1"
    human = [s for s, mode in log.robots["r1"].modes if mode == "human"]
    back = [s for s, mode in log.robots["r1"].modes if mode == "robot" and s > human[-1]]
    assert human[-1] <= reached["step"] <= (back[0] if back else log.steps)
    assert goal in log.robots["r1"].goals_reached
    # r3 finishes with autonomous planning only
    assert all(mode != "human" for _s, mode in log.robots["r3"].modes)
    assert len(log.robots["r3"].goals_reached) >= 2
    result = check_log(log)
    assert log.done_reason == "all goals reached"
    assert result["verdict"] == "satisfied" and result["collisions"] == 0
    assert all(result["collision_term"].values()) and not result["illegal_moves"]


def _largest_remainder(trust, n):
    total = sum(trust.values())
    exact = {r: n * t / total for r, t in trust.items()}
    shares = {r: int(v) for r, v in exact.items()}
    rest = sorted(trust, key=lambda r: (-(exact[r] - shares[r]), -trust[r], r))
    for r in rest[: n - sum(shares.values())]:
        shares[r] += 1
    return shares


def _grid_distance(ws, blocked, a, b):
    seen, frontier, d = {a}, [a], 0
    while frontier:
        if b in frontier:
            return d
        d += 1
        nxt = []
        for x, y in frontier:
            for c in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
                ok = 0 <= c[0] < ws.cols and 0 <= c[1] < ws.rows
                if ok and c not in blocked and c not in seen:
                    seen.add(c)
                    nxt.append(c)
        frontier = nxt
    return float("inf")


def test_isr_reassignment_follows_the_documented_rule(isr_log):
    """After r2's fault: shares in proportion to trust (largest remainder), then the goals
    to the robots' slots by least total distance on the map the team knows; the operator is
    paired with the most trusted robot that asks (thesis section 4.5 says r1 "has the
    highest trust"; here r3 is slightly more trusted, but r1 is the nearer robot with a
    share, and the only one whose way to its goal crosses a gap)."""
    import itertools

    from hri_formal.mission.sensing import obstacles_of

    log = isr_log
    sc = load_scenario(SCENARIOS / "isr.yaml")
    again = next(e for e in log.events if e["type"] == "reassignment")
    step = again["step"]
    trust = {r: [v for s, v in log.robots[r].trust if s <= step][-1] for r in log.robots}
    goals = again["goals"]
    n = sum(len(g) for g in goals.values())
    assert {r: len(g) for r, g in goals.items()} == _largest_remainder(trust, n)
    # the goals to the slots: least total distance from where each robot is, on the cells
    # of the obstacles detected so far
    truth = {o.index: o for o in obstacles_of(sc.workspace)}
    known = {
        e["obstacle"] for e in log.events if e["type"] == "obstacle_detected" and e["step"] <= step
    }
    blocked = {c for i in known for c in truth[i].cells}
    here = {
        r: tuple([row for row in log.robots[r].cells if row[0] <= step][-1][1:]) for r in log.robots
    }
    slots = [r for r, g in goals.items() for _ in g]
    chosen = sum(
        _grid_distance(sc.workspace, blocked, here[r], tuple(g))
        for r, gs in goals.items()
        for g in gs
    )
    flat = [tuple(g) for gs in goals.values() for g in gs]
    best = min(
        sum(
            _grid_distance(sc.workspace, blocked, here[r], g)
            for r, g in zip(slots, perm, strict=True)
        )
        for perm in itertools.permutations(flat)
    )
    assert chosen == best
    # the operator is paired with the most trusted of the robots that ask
    asked = [
        o
        for o in log.operator_log
        if o["request"]["kind"] == "consent" and o["request"]["step"] >= step
    ]
    assert asked and asked[0]["request"]["robot"] == "r1"
    same_step = [o for o in asked if o["request"]["step"] == asked[0]["request"]["step"]]
    assert len(same_step) == 1  # the only robot that asked then


def test_a_visit_by_another_robot_does_not_count(isr_log):
    visits = [e for e in isr_log.events if e["type"] == "goal_visited"]
    for v in visits:
        assert v["robot"] != v["assigned_to"]
        assert v["goal"] not in isr_log.robots[v["robot"]].goals_reached
    reached = [e["goal"] for e in isr_log.events if e["type"] == "goal_reached"]
    assert len(reached) == len({json.dumps(g) for g in reached})


# -- the mission loop over random small team missions (hypothesis) -----------------------------


@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(min_value=0, max_value=10**6))
def test_random_team_missions_meet_eq_4_2(seed):
    from hri_formal.scenario.random import free_component, mission_bound, random_scenario

    sc = random_scenario(seed, size=(6, 16), robots=(2, 5), final_goals=seed % 2)
    assert 6 <= sc.workspace.cols <= 16 and 2 <= len(sc.robots) <= 5
    assert not sc.obstacles_known
    log = run_mission(sc, timeout=30)
    bound = mission_bound(len(free_component(sc.workspace)), len(sc.robots), len(sc.goals))
    assert log.done_reason == "all goals reached" and log.decisions <= bound
    result = check_log(log)
    assert result["verdict"] == "satisfied", result["violations"]
    assert result["vertex_conflicts"] == result["swaps"] == result["collisions"] == 0
    assert result["obstacle_contacts"] == 0
    assert all(result["collision_term"].values()) and not result["illegal_moves"]
    owner = {}
    for record in log.assignments:
        for rid, goals in record["goals"].items():
            owner.update({json.dumps(g): rid for g in goals})
    for g in sc.goals:  # every goal reached by its robot
        rid = owner[json.dumps(g.to_json())]
        assert g.to_json() in log.robots[rid].goals_reached


@pytest.mark.parametrize("seed", range(40))
def test_random_missions_are_valid_by_construction(seed):
    from hri_formal.scenario.random import ROBOTS, SIZE, free_component, random_scenario

    sc = random_scenario(seed, final_goals=2)
    ws = sc.workspace
    assert SIZE[0] <= ws.cols <= SIZE[1] and SIZE[0] <= ws.rows <= SIZE[1]
    assert ROBOTS[0] <= len(sc.robots) <= ROBOTS[1]
    part = set(free_component(ws))
    starts = [r.start for r in sc.robots]
    finals = [c for r in sc.robots for g in r.final_goals for c in g.cells]
    goals = [c for g in sc.goals for c in g.cells]
    cells = starts + finals + goals
    assert len(cells) == len(set(cells))  # distinct starts, final goals and goals
    assert set(cells) <= part  # every one reachable from every start on the grid
    assert len(finals) == min(2, len(sc.robots)) and goals
    assert all(len(r.final_goals) <= 1 for r in sc.robots)
    assert not sc.obstacles_known and sc.max_steps > 0
    assert {r.initial_trust for r in sc.robots} <= {t / 1000 for t in range(450, 851)}


def test_random_missions_have_gaps_for_the_operator():
    from hri_formal.scenario.random import random_scenario

    risky = [len(random_scenario(seed).workspace.risky) for seed in range(20)]
    assert sum(r > 0 for r in risky) >= 10


def test_human_model_path_noise_stays_within_the_clearance_and_declines():
    from shapely.geometry import LineString, box

    from hri_formal.core.workspace import Workspace
    from hri_formal.mission import SimulatedOperator
    from hri_formal.mission.operator import OperatorContext

    ws = Workspace(6, 6)
    ctx = OperatorContext(ws, (box(2.0, 2.0, 3.0, 3.0),), 0)
    exact = ((0.5, 0.5), (1.6, 1.6), (1.6, 3.4), (4.5, 4.5))
    h = HumanModel(dt=0.1, path_noise=0.5, seed=1)
    for i in range(20):
        pts = h.unsteady(h.rng(OperatorRequest(i, "path", "r1", 0, 9, {})), exact, 0.3, ctx)
        assert pts[0] == exact[0] and pts[-1] == exact[-1]
        assert all(
            ((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2) ** 0.5 <= 0.15 + 1e-9
            for a, b in zip(pts, exact, strict=True)
        )
        assert LineString(pts).distance(ctx.reported[0]) >= 0.15 - 1e-9
    noisy = [
        h.unsteady(h.rng(OperatorRequest(i, "path", "r1", 0, 9, {})), exact, 0.3, ctx)
        for i in range(5)
    ]
    assert any(p != exact for p in noisy)
    op = SimulatedOperator(0.5, HumanModel(dt=0.1, decline_rate=1.0))
    op.ask(OperatorRequest(1, "consent", "r1", 0, 99, {"trust": 0.9}), ctx)
    (answer,) = op.poll(10**6)
    assert not answer.accept and answer.step > 0


def test_an_assignment_left_unknown_by_a_time_out_is_tried_again(monkeypatch):
    import hri_formal.mission.assignment as assignment

    real = assignment.verify_assignment
    calls = []

    def flaky(m, ws, asg, fin):
        calls.append(m.k)
        if len(calls) <= len(assignment.candidates(m)) and m.k == 0:
            # the first round of candidates at the start: the checks ran out of time
            return False, "the plan of r1 implements its contract: unknown: time limit reached"
        return real(m, ws, asg, fin)

    monkeypatch.setattr(assignment, "verify_assignment", flaky)
    log = run_mission(load_scenario(SCENARIOS / "isr.yaml"))
    first = log.assignments[0]
    assert first["reason"] == "start" and first["verified"]
    rejected = [e for e in log.events if e["type"] == "assignment_rejected" and e["step"] == 0]
    assert len(rejected) == len(set(e["candidate"] for e in rejected)) >= 1
    assert {e["attempt"] for e in rejected} == {1}
    assert log.done_reason == "all goals reached"


def test_a_failing_assignment_is_not_tried_again(monkeypatch):
    import hri_formal.mission.assignment as assignment

    monkeypatch.setattr(
        assignment, "verify_assignment", lambda *a: (False, "coverage: region8 is not assigned")
    )
    log = run_mission(load_scenario(SCENARIOS / "fig43.yaml"))
    rejected = [e for e in log.events if e["type"] == "assignment_rejected"]
    assert rejected and {e["attempt"] for e in rejected} == {1}
    assert not log.assignments[0]["verified"]


def test_human_path_cells_include_a_corner_the_path_clips():
    # random mission 1013: the operator's line passed 1 mm inside the corner of a cell that
    # the sampled cells missed; the robot tracking it was there, and the independent check
    # (held to the path's cells) failed the run
    from hri_formal.core.workspace import Workspace
    from hri_formal.mission.human import crossed_cells, human_path, path_cells

    ws = Workspace(3, 3)
    pts = [(0.5, 0.501), (1.5, 1.501)]
    assert (0, 1) not in path_cells(ws, pts)
    assert crossed_cells(ws, pts) == ((0, 0), (0, 1), (1, 1))
    assert human_path(ws, pts, 0.1).cells == ((0, 0), (0, 1), (1, 1))
    assert crossed_cells(ws, [(0.5, 0.5), (2.5, 0.5), (2.5, 2.5)]) == (
        (0, 0), (1, 0), (2, 0), (2, 1), (2, 2),
    )
    # through a grid vertex exactly: the cells the sampling gives, nothing skipped
    assert set(path_cells(ws, [(0.5, 0.5), (1.5, 1.5)])) <= set(
        crossed_cells(ws, [(0.5, 0.5), (1.5, 1.5)])
    )
