"""The mission as an object that steps, saves and resumes; the operator behind its interface."""

import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest
from _support import ROOT, SCENARIOS
from typer.testing import CliRunner

from hri_formal.cli import app
from hri_formal.cli.common import dumps_json
from hri_formal.errors import ScenarioError, SimulationError
from hri_formal.mission import (
    Mission,
    Operator,
    OperatorAnswer,
    OperatorRequest,
    ReplayOperator,
    SimulatedOperator,
    check_log,
    run_json,
    run_mission,
)
from hri_formal.mission.kinematics import LqrLaw
from hri_formal.mission.supervisor import drawn_plan
from hri_formal.scenario import load_scenario, scenario_from_dict


def record(log):
    return dumps_json(run_json(log, check_log(log)))


def scenario(name, **changes):
    sc = load_scenario(SCENARIOS / f"{name}.yaml")
    if not changes:
        return sc
    data = dict(sc.raw)
    for key, value in changes.items():
        data[key] = dict(data.get(key, {}), **value)
    return scenario_from_dict(data, sc.source)


class Delayed(Operator):
    """The simulated operator, each answer given ``delay`` simulation steps late."""

    def __init__(self, delay, threshold=0.6):
        self.inner = SimulatedOperator(threshold)
        self.delay = delay
        self.waiting = []

    def ask(self, request, context):
        self.inner.ask(request, context)
        late = [dataclasses.replace(a, step=a.step + self.delay) for a in self.inner.poll(10**9)]
        self.waiting += late

    def poll(self, step):
        ready = [a for a in self.waiting if a.step <= step]
        self.waiting = [a for a in self.waiting if a.step > step]
        return ready


class Silent(Operator):
    def __init__(self):
        self.asked = []
        self.told = []

    def ask(self, request, context):
        self.asked.append(request)

    def poll(self, step):
        return []

    def notify(self, kind, step, data):
        self.told.append((kind, step))


# -- stepping ------------------------------------------------------------------------------


def test_mission_steps_with_immutable_snapshots():
    sc = scenario("gap_fault")
    m = Mission(sc)
    assert not m.done and m.done_reason is None
    views = []
    while not m.done:
        first = len(m.log.events)
        view = m.step()
        assert list(map(dict, view.events)) == m.log.events[first:]
        views.append(view)
    assert m.done_reason == "all goals reached" and m.log.finished
    assert views[-1].done and views[-1].done_reason == "all goals reached"
    assert [v.decision for v in views] == list(range(1, len(views) + 1))
    assert views[-1].step == m.log.steps == len(views) * sc.protocol.steps_per_move
    human = [v for v in views if v.robots["r1"].mode == "human"]
    assert human and human[0].robots["r1"].human_path and human[0].operator.paired == "r1"
    r1 = views[0].robots["r1"]
    with pytest.raises(dataclasses.FrozenInstanceError):
        r1.cell = (0, 0)
    with pytest.raises(TypeError):
        views[0].robots["r2"] = r1
    assert views[0].robots["r1"].cell == tuple(m.log.robots["r1"].cells[10][1:])
    json.dumps(views[3].to_json())  # plain data for a viewer
    with pytest.raises(RuntimeError, match="done"):
        m.step()
    assert record(m.log) == record(run_mission(sc))  # stepping is run_mission


def test_snapshot_restores_in_a_fresh_process(tmp_path):
    """The ISR mission run half way, saved as JSON, finished in another process."""
    sc = scenario("isr")
    straight = run_mission(sc)
    m = Mission(sc)
    for _ in range(straight.decisions // 2):
        m.step()
    saved = tmp_path / "half.json"
    saved.write_text(json.dumps(m.snapshot()))
    out = tmp_path / "run.json"
    code = (
        "import json, sys\n"
        "from hri_formal.cli.common import dumps_json\n"
        "from hri_formal.mission import Mission, check_log, run_json\n"
        "m = Mission.restore(json.loads(open(sys.argv[1]).read()))\n"
        "assert m.log.decisions == int(sys.argv[3]) and not m.done\n"
        "while not m.done:\n"
        "    m.step()\n"
        "open(sys.argv[2], 'w').write(dumps_json(run_json(m.log, check_log(m.log))))\n"
    )
    args = [sys.executable, "-c", code, str(saved), str(out), str(straight.decisions // 2)]
    res = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert out.read_text() == record(straight)


def test_snapshot_on_a_human_path_and_bad_snapshots():
    sc = scenario("gap_fault", operator={"model": "ideal"})
    m = Mission(sc)
    m.step()
    assert m.state.robots["r1"].motion.mode == "human"
    data = json.loads(json.dumps(m.snapshot()))
    again = Mission.restore(data)
    while not again.done:
        again.step()
    assert record(again.log) == record(run_mission(sc))
    with pytest.raises(ScenarioError, match="not a mission snapshot"):
        Mission.restore({"format": "something else"})
    other = dict(data, state=dict(data["state"], robots={"x": data["state"]["robots"]["r1"]}))
    with pytest.raises(ScenarioError, match="robots"):
        Mission.restore(other)


# -- the operator ----------------------------------------------------------------------------


def test_requests_and_answers_round_trip_through_json():
    req = OperatorRequest(
        3, "arbitrate", "r1", 40, 240, {"joint_plan": {"r1": [(1, 2)]}}, ("r1", "r2")
    )
    back = OperatorRequest.from_json(json.loads(json.dumps(req.to_json())))
    assert back == req and back.details["joint_plan"]["r1"] == ((1, 2),)
    ans = OperatorAnswer(3, True, 50, paths={"r1": [(0.5, 1.5), (1.5, 1.5)]})
    assert OperatorAnswer.from_json(json.loads(json.dumps(ans.to_json()))) == ans
    with pytest.raises(ValueError, match="kind"):
        OperatorRequest(0, "coffee", "r1", 0, 0)
    with pytest.raises(ValueError, match="deadline"):
        OperatorRequest(0, "path", "r1", 10, 5)
    with pytest.raises(ValueError, match="accept"):
        OperatorAnswer.from_json({"request": 0, "accept": "yes", "step": 0})
    with pytest.raises(ValueError, match="request"):
        OperatorAnswer.from_json({"accept": True, "step": 0})


def test_every_run_logs_its_operator_exchanges():
    log = run_mission(scenario("fig44_high", operator={"model": "ideal"}))
    kinds = [(e["request"]["kind"], e["answer"]["accept"]) for e in log.operator_log]
    assert kinds == [("consent", True), ("path", True)]
    path = log.operator_log[1]
    start = [e for e in log.events if e["type"] == "human_plan_start"]
    assert len(start) == 1 and start[0]["step"] == path["step"] == path["answer"]["step"]
    assert path["answer"]["path"][0] == path["request"]["details"]["start"]
    assert path["request"]["details"]["clearance"] == pytest.approx(start[0]["clearance"], abs=1e-4)


def test_stricter_operator_declines_consent():
    log = run_mission(scenario("fig44_high"), operator=SimulatedOperator(consent_threshold=0.95))
    assert log.operator_log and all(e["request"]["kind"] == "consent" for e in log.operator_log)
    assert not any(e["answer"]["accept"] for e in log.operator_log)
    assert not [e for e in log.events if e["type"] == "human_plan_start"]
    res = check_log(log)
    assert res["spec_satisfied"] and (4, 1) not in {tuple(c[1:]) for c in log.robots["r1"].cells}


def test_an_operator_that_never_answers_counts_as_declining():
    sc = scenario("fig44_high", operator={"response_budget": 25})
    op = Silent()
    log = run_mission(sc, operator=op)
    assert op.asked and len(log.operator_log) == len(op.asked)
    for e in log.operator_log:
        assert e["answer"] is None
        assert 0 < e["step"] - e["request"]["deadline"] <= sc.protocol.steps_per_move
    assert not [e for e in log.events if e["type"] == "human_plan_start"]
    assert check_log(log)["spec_satisfied"] and log.finished
    # a replay of it (no answers recorded) expires the same requests
    replayed = run_mission(sc, operator=ReplayOperator.from_log(log.operator_log))
    assert record(replayed) == record(log)


def test_late_answers_are_applied_when_they_come():
    """Consent and path 20 steps late: the robot moves on, then holds for its path."""
    sc = scenario("fig44_high")
    log = run_mission(sc, operator=Delayed(20))
    consent, path = log.operator_log[:2]
    assert consent["step"] == consent["request"]["step"] + 20
    assert (
        path["request"]["step"] == consent["step"] and path["step"] == path["request"]["step"] + 20
    )
    start = [e for e in log.events if e["type"] == "human_plan_start"][0]
    assert start["step"] == path["step"]
    cells = {s: (x, y) for s, x, y in log.robots["r1"].cells}
    assert cells[consent["request"]["step"]] != cells[path["request"]["step"]]  # it moved on
    held = {cells[s] for s in range(path["request"]["step"], path["step"] + 1)}
    assert held == {cells[path["step"]]}  # and held still for the path
    assert check_log(log)["spec_satisfied"]


def test_operator_is_told_of_faults_and_reassignments():
    op = Silent()
    run_mission(scenario("gap_fault"), operator=op)
    assert not [k for k, _ in op.told if k == "fault"]  # no human path without answers
    told = []

    class Listening(SimulatedOperator):
        def notify(self, kind, step, data):
            told.append((kind, step, data["robot"]))

    log = run_mission(scenario("gap_fault"), operator=Listening(0.6))
    fault = [e for e in log.events if e["type"] == "fault"][0]
    assert ("fault", fault["step"], "r1") in told
    assert ("human_plan_release", fault["step"], "r1") in told
    assert [k for k, *_ in told if k == "reassignment"]


# -- replay -----------------------------------------------------------------------------------


def test_replay_of_gap_fault_gives_the_same_record(tmp_path):
    runner = CliRunner()
    first, second = tmp_path / "first", tmp_path / "second"
    res = runner.invoke(
        app, ["run", str(SCENARIOS / "gap_fault.yaml"), "-o", str(first), "--no-figures", "-q"]
    )
    assert res.exit_code == 0, res.output
    doc = json.loads((first / "run.json").read_text())
    assert [e["request"]["kind"] for e in doc["operator_log"]] == ["consent", "path"]
    replay = ["run", str(SCENARIOS / "gap_fault.yaml"), "-o", str(second), "--no-figures", "-q"]
    res = runner.invoke(app, [*replay, "--replay", str(first / "run.json")])
    assert res.exit_code == 0, res.output
    assert (second / "run.json").read_text() == (first / "run.json").read_text()


def test_replay_uses_the_recorded_answers_not_its_own(tmp_path):
    """A recorded human path that differs from the simulated operator's is followed."""
    sc = scenario("gap_fault")
    log = run_mission(sc)
    entries = json.loads(json.dumps(log.operator_log))
    pts = entries[1]["answer"]["path"]
    bent = [pts[0], [pts[0][0] + 0.1, (pts[0][1] + pts[-1][1]) / 2], pts[-1]]
    entries[1]["answer"]["path"] = bent
    replayed = run_mission(sc, operator=ReplayOperator.from_log(entries))
    assert replayed.operator_log[1]["answer"]["path"] == bent
    start = [e for e in replayed.events if e["type"] == "human_plan_start"][0]
    assert start["length_m"] == pytest.approx(
        float(np.linalg.norm(np.diff(np.array(bent), axis=0), axis=1).sum()), abs=1e-3
    )
    assert record(replayed) != record(log)


def test_replay_that_drifts_from_its_recording_is_an_error(tmp_path):
    runner = CliRunner()
    res = runner.invoke(
        app,
        ["run", str(SCENARIOS / "gap_fault.yaml"), "-o", str(tmp_path / "a"), "--no-figures", "-q"],
    )
    doc = json.loads((tmp_path / "a" / "run.json").read_text())
    doc["operator_log"][0]["answer"]["accept"] = False  # no consent: the path request never comes
    bad = tmp_path / "declined.json"
    bad.write_text(json.dumps(doc))
    out = tmp_path / "b"
    res = runner.invoke(
        app,
        [
            "run",
            str(SCENARIOS / "gap_fault.yaml"),
            "-o",
            str(out),
            "--no-figures",
            "--replay",
            str(bad),
        ],
    )
    assert res.exit_code == 2 and "Traceback" not in res.output
    assert (
        "declined.json" in res.output and "operator_log" in res.output and "request 1" in res.output
    )
    assert not (out / "run.json").exists()
    for text, what in (("{", "invalid JSON"), ('{"x": 1}', "not an operator recording")):
        bad.write_text(text)
        res = runner.invoke(
            app, ["run", str(SCENARIOS / "gap_fault.yaml"), "-o", str(out), "--replay", str(bad)]
        )
        assert res.exit_code == 2 and what in res.output and "Traceback" not in res.output
    bad.write_text('{"answers": [{"request": 0, "accept": true}]}')
    res = runner.invoke(
        app, ["run", str(SCENARIOS / "gap_fault.yaml"), "-o", str(out), "--replay", str(bad)]
    )
    assert res.exit_code == 2 and "step" in res.output


def test_session_log_feeds_a_replay():
    """A console's log: answers only (a real person's, e.g. no consent at first)."""
    sc = scenario("fig44_high")
    base = run_mission(sc)
    consent, path = base.operator_log
    answers = [
        OperatorAnswer(0, False, consent["step"]),  # declined at first
        OperatorAnswer(1, True, 10),  # the next consent request
    ]
    op = ReplayOperator(answers)
    log = run_mission(sc, operator=op)
    kinds = [
        (e["request"]["id"], e["request"]["kind"], e["answer"] and e["answer"]["accept"])
        for e in log.operator_log
    ]
    assert kinds[:2] == [(0, "consent", False), (1, "consent", True)]
    assert kinds[2][:2] == (2, "path") and kinds[2][2] is None  # no path recorded: expired


# -- the supervisor's arbitration ----------------------------------------------------------------


class Drawing(SimulatedOperator):
    """Accepts arbitration by drawing the joint plan (cell midpoints, repeated for waits)."""

    def __init__(self, ws):
        super().__init__(0.6)
        self.ws = ws

    def ask(self, request, context):
        plan = request.details.get("joint_plan") if request.kind == "arbitrate" else None
        if plan is None:
            return super().ask(request, context)
        paths = {r: [self.ws.center(tuple(c)) for c in cells] for r, cells in plan.items()}
        self._ready.append(OperatorAnswer(request.id, True, request.step, paths=paths))


def test_arbitration_by_drawn_paths_follows_them():
    sc = scenario("deadlock", operator={"model": "ideal"})
    base = run_mission(sc)
    drawn = run_mission(sc, operator=Drawing(sc.workspace))
    sup = [e for e in drawn.events if e["type"] == "supervisor"]
    assert sup and sup[-1]["outcome"] == "operator_paths"
    assert [e["request"]["kind"] for e in drawn.operator_log] == ["arbitrate"]
    for rid in ("r1", "r2"):
        assert drawn.robots[rid].cells == base.robots[rid].cells
    assert check_log(drawn)["spec_satisfied"]


def test_drawn_plans_are_checked():
    m = Mission(scenario("deadlock")).state
    c = m.ws.center
    ok, why = drawn_plan(
        m,
        ["r1", "r2"],
        {"r1": [c((0, 1)), c((1, 1))], "r2": [c((6, 1)), c((5, 1)), c((5, 1)), c((4, 1))]},
    )
    assert ok == {"r1": [(1, 1), (1, 1), (1, 1)], "r2": [(5, 1), (5, 1), (4, 1)]} and not why
    bad = {
        "in one cell": {"r1": [c((0, 1)), c((3, 1))], "r2": [c((6, 1)), c((3, 1))]},
        "in one move": {"r1": [c((0, 1)), (1.5, 2.5)], "r2": [c((6, 1)), c((5, 1))]},
        "obstacle cell": {"r1": [c((0, 1)), c((1, 1)), c((1, 0))], "r2": [c((6, 1)), c((5, 1))]},
        "not in its cell": {"r1": [c((1, 1)), c((2, 1))], "r2": [c((6, 1)), c((5, 1))]},
        "no path drawn for r2": {"r1": [c((0, 1)), c((1, 1))]},
        "leaves the workspace": {"r1": [c((0, 1)), (-1.0, 1.5)], "r2": [c((6, 1)), c((5, 1))]},
    }
    for what, paths in bad.items():
        plan, why = drawn_plan(m, ["r1", "r2"], paths)
        assert plan is None and what in why, (what, why)


# -- parameters once magic numbers -----------------------------------------------------------------


def test_protocol_parameters_take_effect():
    base = run_mission(scenario("deadlock"))
    far = run_mission(scenario("deadlock", protocol={"supervisor_reach": 1}))
    assert record(far) != record(base)
    reach = [e for e in far.events if e["type"] == "supervisor" and e["outcome"] == "planned"]
    assert reach and all(e["makespan"] <= 3 for e in reach)
    with pytest.raises(ScenarioError, match="protocol.conflict_limit"):
        scenario("deadlock", protocol={"conflict_limit": 1})
    with pytest.raises(ScenarioError, match="operator.response_budget"):
        scenario("deadlock", operator={"response_budget": -1})
    for key, value in (("lookahead", 0), ("blocked_patience", 1), ("supervisor_timeout", 1e-3)):
        assert record(run_mission(scenario("deadlock", protocol={key: value}))) != record(base)
    timed_out = run_mission(scenario("deadlock", protocol={"supervisor_timeout": 1e-3}))
    sup = [e for e in timed_out.events if e["type"] == "supervisor"]
    assert sup and all(e["outcome"] == "no_plan" for e in sup)


def test_supervisor_sub_spaces_follow_the_protocol(monkeypatch):
    """The sub-spaces tried: local_margin + each supervisor margin, then the whole map."""
    import hri_formal.mission.supervisor as supervisor
    from hri_formal.errors import NoPlanError

    tried = []

    def no_plan(systems, specs, timeout, title):
        tried.append((len(systems), max(ts.graph.number_of_nodes() for ts in systems.values())))
        raise NoPlanError("none")

    monkeypatch.setattr(supervisor, "plan_joint", no_plan)
    walls = [[x, y] for x in range(12) for y in (0, 2)]
    data = {"name": "c", "obstacles_known": True, "workspace": {"cols": 12, "rows": 5}}
    data["workspace"]["obstacles"] = walls
    data["robots"] = [{"id": "r1", "start": [5, 1]}, {"id": "r2", "start": [6, 1]}]
    for protocol, sizes in (  # cells of x 5..6, y 1 grown by the margin, clipped to 12 x 5
        ({}, [(2, 8 * 5), (2, 12 * 5), (2, 12 * 5)]),  # margins 3, 6, then the whole map
        ({"supervisor_margins": [0], "supervisor_full_map": 1}, [(2, 6 * 4)]),
        (
            {"local_margin": 0, "supervisor_margins": [1, 2, 3]},
            [(2, 12), (2, 24), (2, 40), (2, 60)],
        ),
    ):
        tried.clear()
        m = Mission(scenario_from_dict(dict(data, protocol=protocol))).state
        assert supervisor._joint_plan(m, ["r1", "r2"]) == (None, "none")
        assert tried == sizes, protocol


def test_conflict_sets_follow_the_limit():
    from hri_formal.mission.protocol import Decision
    from hri_formal.mission.supervisor import conflict_set

    robots = [{"id": f"r{i}", "start": [i, 0]} for i in range(5)]
    sc = scenario_from_dict(
        {"name": "chain", "workspace": {"cols": 5, "rows": 1}, "robots": robots}
    )
    m = Mission(sc).state
    gives_way = {f"r{i}": (f"r{i + 1}",) if i < 4 else () for i in range(5)}
    decisions = {
        r: Decision(r, True, True, False, "wait", "blocked", o) for r, o in gives_way.items()
    }
    assert conflict_set(m, "r0", decisions) == ["r0", "r1", "r2", "r3"]  # default limit 4
    m2 = Mission(scenario_from_dict(dict(sc.raw, protocol={"conflict_limit": 2}))).state
    assert conflict_set(m2, "r0", decisions) == ["r0", "r1"]


def test_a_robot_without_a_plan_retries_after_retry_after(monkeypatch):
    """The spec forbids the only way to the goal: no plan; it tries again every N steps."""
    import hri_formal.mission.replanning as replanning

    calls = []
    real = replanning.plan

    def counting(*args, **kw):
        calls.append(1)
        return real(*args, **kw)

    monkeypatch.setattr(replanning, "plan", counting)
    data = {
        "name": "stuck",
        "obstacles_known": True,
        "workspace": {"cols": 4, "rows": 1},
        "robots": [{"id": "r1", "start": [0, 0], "goals": [[3, 0]]}],
        "spec": "G !x2y0",
        "max_steps": 200,
    }
    counts = {}
    for n in (1, 5):
        calls.clear()
        log = run_mission(scenario_from_dict(dict(data, protocol={"retry_after": n})))
        assert [e["type"] for e in log.events].count("no_plan") == 1 and log.decisions == 20
        counts[n] = len(calls)
    assert counts[1] > 3 * counts[5] > 0


def test_simulation_error_exits_four_through_the_one_map(monkeypatch, tmp_path):
    import hri_formal.mission.loop as loop

    monkeypatch.setattr(loop, "lqr_law", lambda dt: LqrLaw(0.1, np.eye(2) * 19.0))
    with pytest.raises(SimulationError):
        run_mission(scenario("head_on"))
    res = CliRunner().invoke(
        app, ["run", str(SCENARIOS / "head_on.yaml"), "-o", str(tmp_path), "-q"]
    )
    assert res.exit_code == 4 and "bisimulation" in res.output and "Traceback" not in res.output


def test_readme_mission_example_runs(monkeypatch, capsys):
    text = (ROOT / "README.md").read_text()
    start = text.index("import json\nfrom hri_formal.mission import Mission")
    monkeypatch.chdir(ROOT)
    exec(compile(text[start : text.index("```", start)], "README.md", "exec"), {})
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("robot ['replan']")
    assert out[-1].startswith("all goals reached True ")  # round the obstacles, nothing accepted


def test_late_arbitration_holds_the_robots_until_it_comes():
    sc = scenario("deadlock")
    log = run_mission(sc, operator=Delayed(30))
    (entry,) = log.operator_log  # asked once, not again while waiting
    assert entry["request"]["kind"] == "arbitrate" and entry["answer"]["accept"]
    asked, applied = entry["request"]["step"], entry["step"]
    assert applied == asked + 30
    for rid in ("r1", "r2"):
        cells = {s: (x, y) for s, x, y in log.robots[rid].cells}
        assert {cells[s] for s in range(asked, applied + 1)} == {cells[asked]}
    sup = [e for e in log.events if e["type"] == "supervisor"]
    assert sup[-1]["outcome"] == "planned" and sup[-1]["step"] == applied
    assert check_log(log)["spec_satisfied"]


class Misdrawn(SimulatedOperator):
    """Answers path and arbitrate requests with paths that do not fit."""

    def ask(self, request, context):
        if request.kind == "consent":
            return super().ask(request, context)
        d = request.details
        if request.kind == "path":  # ends one cell short of the goal
            end = (d["goal"][0], d["goal"][1] - 1.0)
            answer = OperatorAnswer(request.id, True, request.step, path=[d["start"], end])
        else:  # the two robots swap cells
            cells = {r: tuple(d["joint_plan"][r][0]) for r in request.robots}
            a, b = request.robots
            paths = {a: [context.workspace.center(cells[a]), context.workspace.center(cells[b])]}
            paths[b] = [context.workspace.center(cells[b]), context.workspace.center(cells[a])]
            answer = OperatorAnswer(request.id, True, request.step, paths=paths)
        self._ready.append(answer)


def test_answers_that_do_not_fit_are_not_used():
    log = run_mission(scenario("fig44_high"), operator=Misdrawn(0.6))
    rejected = [e for e in log.events if e["type"] == "operator_path_rejected"]
    assert rejected and "not in the goal cell" in rejected[0]["reason"]
    assert not [e for e in log.events if e["type"] == "human_plan_start"]
    assert check_log(log)["spec_satisfied"]  # the robot went round on its own
    log = run_mission(scenario("deadlock"), operator=Misdrawn(0.6))
    rejected = [e for e in log.events if e["type"] == "operator_plan_rejected"]
    assert rejected and "swap cells" in rejected[0]["reason"]
    assert not [e for e in log.events if e["type"] == "supervisor" and e["outcome"] != "no_plan"]


def _replay_cli(tmp_path, recording):
    rec = tmp_path / "rec.json"
    rec.write_text(json.dumps(recording))
    out = tmp_path / "out"
    res = CliRunner().invoke(
        app,
        [
            "run",
            str(SCENARIOS / "fig44_high.yaml"),
            "-o",
            str(out),
            "--no-figures",
            "-q",
            "--replay",
            str(rec),
        ],
    )
    assert "Traceback" not in res.output
    return rec, out, res


@pytest.mark.parametrize(
    ("recording", "needles"),
    [
        ({"operator_log": []}, ["operator_log", "request 0, a consent request for r1", "empty"]),
        ({"answers": []}, ["answers", "request 0, a consent request for r1", "empty"]),
        (  # an answer recorded before its request was asked
            {"answers": [{"request": 0, "accept": True, "step": -5}]},
            ["answers", "applied at step -5, before the request is asked"],
        ),
    ],
    ids=["empty_log", "empty_answers", "answer_before_request"],
)
def test_replay_of_an_empty_or_mismatched_recording_is_an_error(tmp_path, recording, needles):
    rec, out, res = _replay_cli(tmp_path, recording)
    assert res.exit_code == 2, res.output
    assert f"error: {rec}" in res.output
    for needle in needles:
        assert needle in res.output
    assert not out.exists()


def test_replay_of_answers_that_do_not_fit_warns_of_each_request(tmp_path):
    # answers of another mission: request 7 is never asked, requests 0 and 1 are not answered
    rec, out, res = _replay_cli(tmp_path, {"answers": [{"request": 7, "accept": True, "step": 3}]})
    assert res.exit_code == 0, res.output  # the robot plans alone: the mission still succeeds
    warnings = [line for line in res.output.splitlines() if line.startswith("warning:")]
    assert (
        f"warning: {rec}: answers: no recorded answer to request 0, a consent request for r1"
        in res.output
    )
    assert any("it expires at its deadline" in w for w in warnings)
    assert any("answer to request 7 was never used" in w for w in warnings)
    doc = json.loads((out / "run.json").read_text())
    assert not [e for e in doc["events"] if e["type"] == "human_plan_start"]
