"""The console's HTTP API without a browser: bad requests, roles, token, deadlines."""

from __future__ import annotations

import json
import time

import httpx
import pytest
from _console import scenario_copy, served
from _support import SCENARIOS

from hri_formal.console.access import Access, is_loopback
from hri_formal.console.paths import check_drawn_path
from hri_formal.mission.session import read_session
from hri_formal.scenario import load_scenario

GAP = SCENARIOS / "gap_fault.yaml"


def wait_for(predicate, timeout=30.0, every=0.05):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = predicate()
        if value:
            return value
        time.sleep(every)
    raise AssertionError("timed out waiting")


def open_request(client, kind):
    def find():
        reqs = client.get("/api/requests").json()
        return next((r for r in reqs if r["kind"] == kind), None)

    return wait_for(find)


def test_bad_requests_get_4xx_naming_the_field_and_the_mission_goes_on(tmp_path):
    with served(GAP, tmp_path / "out", speed=20) as s:
        c = httpx.Client(base_url=s.url, timeout=10)
        key = c.post("/api/claim", json={}).json()["key"]
        h = {"X-Operator-Key": key}

        def post(path, body=None, raw=None, headers=None):
            kw = {"content": raw} if raw is not None else {"json": body}
            base = {**h, "Content-Type": "application/json"}
            return c.post(path, headers={**base, **(headers or {})}, **kw)

        cases = [
            ("/api/answer", {}, 400, "request"),
            ("/api/answer", {"request": "zero", "accept": True}, 400, "request"),
            ("/api/answer", {"request": 0, "accept": "yes"}, 400, "accept"),
            ("/api/answer", {"request": 0, "accept": True, "extra": 1}, 400, "extra"),
            ("/api/answer", {"request": 0, "path": [[1, 2]]}, 400, "path"),
            ("/api/answer", {"request": 0, "path": [[1, 2], [3]]}, 400, "path.1"),
            ("/api/answer", {"request": 999, "accept": True}, 404, "request"),
            ("/api/trust", {"robot": "r1"}, 400, "trust"),
            ("/api/trust", {"robot": "r1", "trust": 1.5}, 400, "trust"),
            ("/api/trust", {"robot": "r1", "trust": "high"}, 400, "trust"),
            ("/api/trust", {"robot": "nobody", "trust": 0.5}, 400, "robot"),
            ("/api/control", {"action": "fly"}, 400, "action"),
            ("/api/control", {"action": "speed"}, 400, None),
            ("/api/control", {"action": "speed", "speed": 1e9}, 400, "speed"),
        ]
        for path, body, status, field in cases:
            r = post(path, body)
            assert r.status_code == status, (path, body, r.text)
            doc = r.json()
            assert doc["error"] and doc["field"] == field, (path, body, doc)
            if field:
                assert field.split(".")[0] in doc["error"]
        r = post("/api/trust", raw=b'{"robot": "r1", "trust": NaN}')
        assert r.status_code == 400 and "not JSON" in r.json()["error"]
        r = post("/api/trust", raw=b"robot=r1")
        assert r.status_code == 400
        r = post("/api/trust", raw=b'{"robot": "r1", "trust": 0.5}',
                 headers={"Content-Type": "text/plain"})
        assert r.status_code == 415 and r.json()["field"] == "Content-Type"
        huge = json.dumps({"request": 0, "path": [[1.0, 1.0]] * 20000}).encode()
        r = post("/api/answer", raw=huge)
        assert r.status_code == 413 and "larger than" in r.json()["error"]

        # a path through a known obstacle is refused with the reason, and logged
        assert post("/api/control", {"action": "resume"}).status_code == 200
        consent = open_request(c, "consent")
        assert post("/api/control", {"action": "pause"}).status_code == 200  # however loaded
        assert post("/api/answer", {"request": consent["id"], "path": [[0, 0], [1, 1]]}
                    ).status_code == 400
        assert post("/api/answer", {"request": consent["id"], "accept": True}).status_code == 200
        again = post("/api/answer", {"request": consent["id"], "accept": True})
        assert again.status_code == 409 and "answered" in again.json()["error"]
        assert post("/api/control", {"action": "step"}).status_code == 200
        path = open_request(c, "path")
        start = path["details"]["start"]
        r = post("/api/answer", {"request": path["id"], "path": [start, [2.5, 1.5], [4.5, 4.5]]})
        assert r.status_code == 422 and "known obstacle" in r.json()["error"]
        r = post("/api/answer", {"request": path["id"], "path": [start, [4.5, 2.5], [3.5, 3.5]]})
        assert r.status_code == 422 and "goal cell [4, 4]" in r.json()["error"]
        r = post("/api/answer", {"request": path["id"], "path": [[0.1, 5.9], [4.5, 4.5]]})
        assert r.status_code == 422 and "start at the robot" in r.json()["error"]
        # the mission is unharmed: it runs to its end and writes run.json
        assert post("/api/answer", {"request": path["id"], "accept": False}).status_code == 200
        assert post("/api/control", {"action": "resume"}).status_code == 200
        assert s.runner.wait_done(60)
        assert s.runner.error is None
        state = c.get("/api/state").json()
        assert state["done"] is True and state["done_reason"] == "all goals reached"
        assert (s.out / "run.json").exists()
    session = read_session(s.out / "session.jsonl")
    refused = session.of_type("refused")
    assert [r["request"] for r in refused] == [path["id"]] * 3
    assert "known obstacle" in refused[0]["reason"]
    answers = [r["answer"] for r in session.of_type("answer")]
    assert [(a["request"], a["accept"]) for a in answers] == [(consent["id"], True),
                                                              (path["id"], False)]
    run = json.loads((s.out / "run.json").read_text())
    assert not [e for e in run["events"] if e["type"] == "human_plan_start"]


def test_second_client_is_read_only(tmp_path):
    with served(GAP, tmp_path / "out") as s:
        a = httpx.Client(base_url=s.url, timeout=10)
        b = httpx.Client(base_url=s.url, timeout=10)
        key = a.post("/api/claim", json={}).json()["key"]
        r = b.post("/api/claim", json={})
        assert r.status_code == 409 and r.json()["role"] == "viewer"
        r = b.post("/api/control", json={"action": "resume"})
        assert r.status_code == 403 and "read-only" in r.json()["error"]
        assert b.post("/api/trust", json={"robot": "r1", "trust": 0.2}).status_code == 403
        assert b.get("/api/state").status_code == 200  # viewers see everything
        again = a.post("/api/claim", json={}, headers={"X-Operator-Key": key})
        assert again.json()["key"] == key
        assert s.runner.paused and not s.runner.reports
        # once the operator lets go, the other client may take over
        assert a.post("/api/release", headers={"X-Operator-Key": key}).json()["released"]
        assert b.post("/api/claim", json={}).status_code == 200


def test_token_is_required_unless_loopback(tmp_path):
    assert is_loopback("127.0.0.1") and is_loopback("::1") and is_loopback("localhost")
    assert not is_loopback("0.0.0.0") and not is_loopback("192.168.1.4")
    assert Access.for_host("127.0.0.1").token is None
    assert len(Access.for_host("0.0.0.0").token or "") >= 24
    with served(GAP, tmp_path / "out", token="s3cret-token") as s:
        c = httpx.Client(base_url=s.url, timeout=10)
        for path in ("/", "/static/console.js", "/api/state", "/api/scenario"):
            r = c.get(path)
            assert r.status_code == 403 and r.json()["field"] == "token"
        assert c.get("/api/state?token=wrong").status_code == 403
        assert c.get("/api/state?token=s3cret-token").status_code == 200
        assert c.get("/api/state", headers={"X-Token": "s3cret-token"}).status_code == 200
        r = c.post("/api/claim", json={}, headers={"Authorization": "Bearer s3cret-token"})
        assert r.status_code == 200
        # the page's address carries the token; its files and stream then go by a cookie
        page = httpx.Client(base_url=s.url, timeout=10)
        assert page.get("/?token=s3cret-token").status_code == 200
        assert page.get("/static/console.js").status_code == 200
        assert page.get("/api/state").status_code == 200
    with served(GAP, tmp_path / "out2") as s:
        c = httpx.Client(base_url=s.url, timeout=10)
        assert c.get("/api/state").status_code == 200
        # a loopback console answers loopback host names only (against DNS rebinding)
        assert c.get("/api/state", headers={"Host": "evil.example"}).status_code == 400
        assert c.get("/api/state", headers={"Host": "localhost"}).status_code == 200
        # a POST must be JSON: a plain form post from another site is refused
        r = c.post("/api/claim", content=b"x=1",
                   headers={"Content-Type": "application/x-www-form-urlencoded"})
        assert r.status_code == 415


def test_no_other_file_is_served(tmp_path):
    with served(GAP, tmp_path / "out") as s:
        c = httpx.Client(base_url=s.url, timeout=10)
        assert c.get("/").headers["content-type"].startswith("text/html")
        for path in ("/static/../server.py", "/static/index.html", "/static/%2e%2e/api.py",
                     "/static/console.js/../../paths.py", "/etc/passwd", "/api/../../x"):
            assert c.get(path).status_code == 404, path


def test_unanswered_request_counts_as_declined(tmp_path):
    scenario = scenario_copy(GAP, tmp_path, operator={"response_budget": 30})
    with served(scenario, tmp_path / "out", speed=20) as s:
        c = httpx.Client(base_url=s.url, timeout=10)
        h = {"X-Operator-Key": c.post("/api/claim", json={}).json()["key"]}
        assert c.post("/api/control", json={"action": "resume"}, headers=h).status_code == 200
        consent = open_request(c, "consent")
        wait_for(lambda: not c.get("/api/requests").json())
        r = c.post("/api/answer", json={"request": consent["id"], "accept": True}, headers=h)
        assert r.status_code == 409 and "expired" in r.json()["error"]
        assert s.runner.wait_done(60)
    session = read_session(s.out / "session.jsonl")
    expired = session.of_type("expired")
    assert expired and expired[0]["request"] == consent["id"]
    assert expired[0]["step"] > consent["deadline"] == consent["step"] + 30
    assert not session.of_type("answer")
    run = json.loads((s.out / "run.json").read_text())
    entry = next(e for e in run["operator_log"] if e["request"]["id"] == consent["id"])
    assert entry["answer"] is None and entry["step"] > consent["deadline"]


@pytest.mark.parametrize(
    ("points", "expect"),
    [
        ([[4.5, 0.5], [4.5, 4.5]], None),
        ([[4.5, 0.5]], "at least two points"),
        ([[4.5, 0.5], [4.5, 7.0]], "outside the workspace"),
        ([[3.5, 0.5], [4.5, 4.5]], "start at the robot"),
        ([[4.5, 0.5], [4.5, 3.5]], "end in the goal cell [4, 4]"),
        ([[4.5, 0.5], [4.2, 2.0], [4.5, 4.5]], "within 0.0"),
        ([[4.5, 0.5], [3.5, 0.5], [3.5, 4.5], [4.5, 4.5]], "within"),
    ],
)
def test_drawn_path_check(points, expect):
    sc = load_scenario(GAP)
    ws = sc.workspace
    reported = [ws.obstacle_polygons[0], ws.obstacle_polygons[1]]  # the gap's two sides
    details = {"start": [4.5, 0.5], "goal_cell": [4, 4], "clearance": 0.15}
    why = check_drawn_path(ws, reported, details, [tuple(p) for p in points])
    if expect is None:
        assert why is None
    else:
        assert why is not None and expect in why


def test_drawn_path_may_cross_only_risky_obstacle_cells():
    """A cell obstacle the team knows leaves no gap: crossing it is refused by name."""
    sc = load_scenario(SCENARIOS / "isr.yaml")
    ws = sc.workspace
    from shapely.geometry import box

    wall = [box(0, 6, 1, 7), box(1, 6, 2, 7)]  # cells [0, 6] and [1, 6]
    details = {"start": [0.5, 5.5], "goal_cell": [0, 8], "clearance": 0.0}
    why = check_drawn_path(ws, wall, details, [(0.5, 5.5), (0.5, 8.5)])
    assert why is not None and "obstacle" in why
    gap = [ws.obstacle_polygons[0], ws.obstacle_polygons[1]]
    details = {"start": [4.5, 5.5], "goal_cell": [4, 7], "clearance": 0.3}
    assert check_drawn_path(ws, gap, details, [(4.5, 5.5), (4.5, 7.5)]) is None


def test_arbitration_by_drawn_paths_and_replay(tmp_path):
    """The deadlock: a refused drawing (into a wall), then paths that pass; replay agrees."""
    from typer.testing import CliRunner

    from hri_formal.cli import app

    scenario = SCENARIOS / "deadlock.yaml"
    with served(scenario, tmp_path / "out", speed=20) as s:
        c = httpx.Client(base_url=s.url, timeout=10)
        h = {"X-Operator-Key": c.post("/api/claim", json={}).json()["key"]}
        c.post("/api/control", json={"action": "resume"}, headers=h)
        req = open_request(c, "arbitrate")
        c.post("/api/control", json={"action": "pause"}, headers=h)
        assert req["details"]["cells"] == {"r2": [4, 1], "r1": [3, 1]}
        assert req["details"]["joint_plan"] is not None

        def centres(cells):
            return [[x + 0.5, y + 0.5] for x, y in cells]

        wall = {"r1": centres([[3, 1], [3, 2]]), "r2": centres([[4, 1], [5, 1]])}
        r = c.post("/api/answer", json={"request": req["id"], "paths": wall}, headers=h)
        assert r.status_code == 422 and "obstacle cell [3, 2]" in r.json()["error"]
        clash = {"r1": centres([[3, 1], [5, 1]]), "r2": centres([[4, 1], [4, 1]])}
        r = c.post("/api/answer", json={"request": req["id"], "paths": clash}, headers=h)
        assert r.status_code == 422 and "two robots in one cell" in r.json()["error"]
        r = c.post("/api/answer", json={"request": req["id"], "paths": {"r9": wall["r1"]}},
                   headers=h)
        assert r.status_code == 400 and r.json()["field"] == "paths.r9"
        good = {
            "r1": centres([[3, 1], [3, 0], [3, 0], [3, 1], [4, 1], [5, 1], [6, 1]]),
            "r2": centres([[4, 1], [4, 1], [3, 1], [2, 1], [1, 1], [0, 1]]),
        }
        r = c.post("/api/answer", json={"request": req["id"], "paths": good}, headers=h)
        assert r.status_code == 200, r.text
        c.post("/api/control", json={"action": "resume"}, headers=h)
        assert s.runner.wait_done(60) and s.runner.error is None
    run = json.loads((s.out / "run.json").read_text())
    sup = [e for e in run["events"] if e["type"] == "supervisor"]
    assert sup and sup[0]["outcome"] == "operator_paths"
    assert run["result"]["spec_satisfied"]
    res = CliRunner().invoke(app, ["run", str(scenario), "--replay", str(s.out / "session.jsonl"),
                                   "--out", str(tmp_path / "replay"), "--no-figures", "--quiet"])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "replay" / "run.json").read_bytes() == (s.out / "run.json").read_bytes()


def test_pause_step_resume_and_speed(tmp_path):
    with served(GAP, tmp_path / "out", speed=20) as s:
        c = httpx.Client(base_url=s.url, timeout=10)
        h = {"X-Operator-Key": c.post("/api/claim", json={}).json()["key"]}
        state = c.get("/api/state").json()
        assert state["paused"] and not state["started"] and state["step"] == 0
        time.sleep(0.3)
        assert c.get("/api/state").json()["step"] == 0  # starts paused
        r = c.post("/api/control", json={"action": "step"}, headers=h)
        assert r.status_code == 200
        wait_for(lambda: c.get("/api/state").json()["mission_step"] == 10)
        time.sleep(0.3)
        assert s.runner.step == 10  # exactly one decision step
        assert c.post("/api/control", json={"action": "speed", "speed": 50},
                      headers=h).json()["speed"] == 50
        c.post("/api/control", json={"action": "resume"}, headers=h)
        r = c.post("/api/control", json={"action": "step"}, headers=h)
        assert r.status_code == 409 and "paused" in r.json()["error"]
        c.post("/api/control", json={"action": "pause"}, headers=h)
        time.sleep(0.3)
        held = s.runner.step
        time.sleep(0.5)
        assert s.runner.step == held
    actions = [(r["action"], r.get("speed")) for r in read_session(s.out / "session.jsonl")
               .of_type("control")]
    assert actions == [("step", None), ("speed", 50), ("resume", None), ("pause", None)]


def test_path_point_limit_and_hidden_obstacles(tmp_path):
    with served(GAP, tmp_path / "out", hide_unsensed=True) as s:
        c = httpx.Client(base_url=s.url, timeout=10)
        h = {"X-Operator-Key": c.post("/api/claim", json={}).json()["key"]}
        r = c.post("/api/answer", json={"request": 0, "path": [[0.5, 0.5]] * 201}, headers=h)
        assert r.status_code == 400 and r.json()["field"] == "path"
        state = c.get("/api/state").json()
        assert state["obstacles"] and all(o["known"] for o in state["obstacles"])
        assert len(state["obstacles"]) < len(load_scenario(GAP).workspace.obstacle_polygons)
        assert c.get("/api/scenario").json()["hide_unsensed"] is True


def test_interrupted_console_keeps_its_log_and_writes_no_run(tmp_path):
    import signal
    import subprocess
    import sys

    out = tmp_path / "out"
    proc = subprocess.Popen(
        [sys.executable, "-m", "hri_formal", "console", str(GAP), "--out", str(out),
         "--port", "0"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    try:
        line = proc.stdout.readline()
        url = line.split("open ", 1)[1].strip()
        c = httpx.Client(base_url=url, timeout=10)
        h = {"X-Operator-Key": c.post("/api/claim", json={}).json()["key"]}
        c.post("/api/trust", json={"robot": "r1", "trust": 0.7}, headers=h)
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=20) == 130  # as an interrupted program does
    finally:
        if proc.poll() is None:
            proc.kill()
    session = read_session(out / "session.jsonl")
    assert [r["trust"] for r in session.of_type("trust_report")] == [0.7]
    assert session.records[-1]["type"] == "end"
    assert session.records[-1]["done_reason"] == "interrupted"
    assert not (out / "run.json").exists()


def test_replay_checks_the_recording(tmp_path):
    from typer.testing import CliRunner

    from hri_formal.cli import app
    from hri_formal.mission.simulated_session import simulate_session

    log = tmp_path / "s.jsonl"
    simulate_session(load_scenario(GAP), log, scenario_file=GAP)
    cli = CliRunner()
    res = cli.invoke(app, ["run", str(GAP), "--replay", str(log), "--out", str(tmp_path / "a"),
                           "--no-figures", "--quiet"])
    assert res.exit_code == 0, res.output
    # another scenario file (same content but a comment): a warning, the same run
    other = tmp_path / "copy.yaml"
    other.write_text(GAP.read_text() + "\n# a comment\n")
    res = cli.invoke(app, ["run", str(other), "--replay", str(log), "--out", str(tmp_path / "b"),
                           "--no-figures", "--quiet"])
    assert res.exit_code == 0 and "is not the scenario file" in res.output
    assert (tmp_path / "a" / "run.json").read_bytes() == (tmp_path / "b" / "run.json").read_bytes()
    # a recording the mission does not follow is an error, not another run
    lines = log.read_text().splitlines()
    for i, line in enumerate(lines):
        rec = json.loads(line)
        if rec["type"] == "request":
            rec["request"]["step"] += 10
            lines[i] = json.dumps(rec)
            break
    log.write_text("\n".join(lines) + "\n")
    res = cli.invoke(app, ["run", str(GAP), "--replay", str(log), "--out", str(tmp_path / "c"),
                           "--no-figures", "--quiet"])
    assert res.exit_code == 2 and "the recording has" in res.output
    assert not (tmp_path / "c" / "run.json").exists()


def test_console_cli_bad_input_exits_2(tmp_path):
    import socket

    from typer.testing import CliRunner

    from hri_formal.cli import app

    cli = CliRunner()
    res = cli.invoke(app, ["console", str(tmp_path / "none.yaml"), "--out", str(tmp_path / "o")])
    assert res.exit_code == 2 and "none.yaml" in res.output and "Traceback" not in res.output
    res = cli.invoke(app, ["console", str(GAP), "--out", str(tmp_path / "o"),
                           "--session-log", str(tmp_path / "no" / "such" / "s.jsonl")])
    assert res.exit_code == 2 and "--session-log" in res.output
    busy = socket.socket()
    busy.bind(("127.0.0.1", 0))
    busy.listen(1)
    try:
        res = cli.invoke(app, ["console", str(GAP), "--out", str(tmp_path / "o"), "--port",
                               str(busy.getsockname()[1])])
        assert res.exit_code == 2 and "cannot listen" in res.output
    finally:
        busy.close()
    for bad in ("0", "nan", "500", "fast"):
        res = cli.invoke(app, ["console", str(GAP), "--out", str(tmp_path / "o"), "--speed", bad])
        assert res.exit_code == 2 and "--speed" in res.output, (bad, res.output)
    res = cli.invoke(app, ["console", str(GAP), "--out", str(tmp_path / "o"), "--port", "70000"])
    assert res.exit_code == 2 and "--port" in res.output
    assert not (tmp_path / "o" / "session.jsonl").exists()
    # an earlier session's log is never overwritten
    (tmp_path / "o" / "session.jsonl").write_text("earlier\n")
    res = cli.invoke(app, ["console", str(GAP), "--out", str(tmp_path / "o"), "--port", "0"])
    assert res.exit_code == 2 and "never overwritten" in res.output
    assert (tmp_path / "o" / "session.jsonl").read_text() == "earlier\n"
