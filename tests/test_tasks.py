"""Robots' own LTL tasks (issue 13): automata part-way, plans that carry a task on, the
mission following lassos loop by loop, the judgement of the record, refusals and the CLI."""

from __future__ import annotations

import dataclasses
import json
import random

import pytest
from _support import SCENARIOS
from typer.testing import CliRunner

from hri_formal import Workspace, grid_transition_system, parse
from hri_formal.checker.smv import optimal_model
from hri_formal.cli import app
from hri_formal.contracts.decomposition import verify_scenario
from hri_formal.errors import ScenarioError
from hri_formal.ltl.buchi import buchi_automaton, conjunction, first_round, run_states
from hri_formal.ltl.evaluator import Lasso, evaluate_prefix, holds
from hri_formal.mission import Mission, check_log, run_mission
from hri_formal.mission.explain import failure_sentences
from hri_formal.mission.judge import is_safety
from hri_formal.mission.report import decision_cells, run_json
from hri_formal.mission.tasks import heading
from hri_formal.planning.single import TaskProgress, plan, verify_plan
from hri_formal.scenario import load_scenario, scenario_from_dict, with_horizon

runner = CliRunner()


def _letters(rng: random.Random, n: int, props: str = "abc") -> list[frozenset[str]]:
    return [frozenset(p for p in props if rng.random() < 0.4) for _ in range(n)]


# -- automata and the three-valued evaluator ------------------------------------------------


@pytest.mark.parametrize(
    "task, other",
    [("G F a & G F b", "G !c"), ("F (a & F (b & F c))", "G F c"), ("!b U a", "F G c")],
)
def test_conjunction_and_first_round_keep_the_language(task, other):
    a, b = buchi_automaton(parse(other)), buchi_automaton(parse(task))
    both = parse(f"({other}) & ({task})")
    rng = random.Random(7)
    for aut in (conjunction(a, b), first_round(conjunction(a, b))):
        for _ in range(300):
            word = _letters(rng, rng.randint(1, 5))
            loop = rng.randrange(len(word))
            want = holds(both, Lasso(tuple(word), loop))
            assert aut.accepts_lasso(word[:loop], word[loop:]) == want


def test_an_automaton_started_part_way_accepts_the_rest_of_the_words():
    task = parse("F (a & F (b & F c))")
    aut = buchi_automaton(task)
    rng = random.Random(3)
    for _ in range(300):
        done = _letters(rng, rng.randint(0, 4))
        rest = _letters(rng, rng.randint(1, 4))
        loop = rng.randrange(len(rest))
        resumed = aut.with_initial(run_states(aut, done))
        got = bool(resumed.states) and resumed.accepts_lasso(rest[:loop], rest[loop:])
        assert got == holds(task, Lasso(tuple(done + rest), len(done) + loop))


def test_evaluate_prefix_is_sound_and_decides_what_it_should():
    rng = random.Random(5)
    for text in ["F (a & F (b & F c))", "G F a & G F b", "!b U a", "G (a -> F b)", "a U (b U c)"]:
        f = parse(text)
        for _ in range(150):
            u = _letters(rng, rng.randint(1, 5))
            v = evaluate_prefix(f, u)[0]
            if v is None:
                continue
            for _ in range(10):  # every continuation agrees with a decided verdict
                w = _letters(rng, rng.randint(1, 3))
                assert holds(f, Lasso(tuple(u + w), len(u) + rng.randrange(len(w)))) == v
    a, b, c, empty = frozenset({"a"}), frozenset({"b"}), frozenset({"c"}), frozenset()
    seq = parse("F (a & F (b & F c))")
    assert evaluate_prefix(seq, [a, empty, b, c])[0] is True
    assert evaluate_prefix(seq, [b, c, a])[0] is None  # the order matters
    assert evaluate_prefix(parse("G F a"), [a, a, a])[0] is None  # never decided
    assert evaluate_prefix(parse("G !b"), [a, b])[0] is False
    assert is_safety(parse("G (a -> !b)")) and not is_safety(parse("G F a"))
    assert is_safety(parse("!(a U b)")) and not is_safety(parse("!G a"))


# -- plans that carry a task on ---------------------------------------------------------------

WS = Workspace(
    6,
    4,
    obstacle_cells={(2, 1), (2, 2)},
    regions={"a": frozenset({(0, 0)}), "b": frozenset({(5, 3)}), "c": frozenset({(5, 0)})},
)


def test_a_sequence_part_way_done_is_not_restarted():
    task = parse("F (a & F (b & F c))")
    ts = grid_transition_system(WS, (3, 0))
    history = tuple(WS.labels(c) for c in [(0, 0), (1, 0), (2, 0)])  # a was visited
    p = plan(ts, parse("G !obstacle"), task=TaskProgress(task, history))
    assert (0, 0) not in p.path  # it goes on to b, then c
    assert p.path.index((5, 3)) < p.path.index((5, 0), p.path.index((5, 3)))
    assert holds(task, Lasso(history + p.lasso(ts).states, len(history) + p.loop_start))
    assert not holds(task, p.lasso(ts))  # the plan alone does not satisfy the task
    fresh = plan(ts, parse("G !obstacle"), task=TaskProgress(task))
    assert (0, 0) in fresh.path  # from the start, the sequence needs a again
    broken = type(p)(p.path, p.loop_start, p.engine, p.spec, 0.0, p.model, 1.0,
                     TaskProgress(task, ()))  # the same plan without its history fails
    with pytest.raises(Exception, match="violates the task"):
        verify_plan(ts, broken)


def test_a_patrol_part_way_goes_on_to_the_other_region_and_the_model_starts_part_way():
    task = parse("G F a & G F b")
    ts = grid_transition_system(WS, (1, 0))
    after_a = TaskProgress(task, (WS.labels((0, 0)),))
    p = plan(ts, parse("G !obstacle"), task=after_a)
    assert p.path.index((5, 3)) < p.path.index((0, 0))  # b before going back to a
    fresh = plan(ts, parse("G !obstacle & G F a & G F b"), "optimal")
    assert fresh.path.index((0, 0)) < fresh.path.index((5, 3))  # a plan from scratch: a first
    aut = buchi_automaton(task)
    model = optimal_model(ts, task, aut, initial=run_states(aut, after_a.history))
    assert model.text != optimal_model(ts, task, aut).text and "INIT" in model.text


# -- scenarios -------------------------------------------------------------------------------

BASE = {
    "name": "tasks",
    "workspace": {"cols": 5, "rows": 4, "regions": {"a": [[0, 0]], "b": [[4, 3]]}},
    "robots": [{"id": "r1", "start": [2, 1]}],
    "operator": {"model": "ideal"},
}


def scenario(**changes):
    data = json.loads(json.dumps(BASE))
    robot = changes.pop("robot", {})
    data["robots"][0].update(robot)
    data.update(changes)
    return scenario_from_dict(data, "tasks.yaml")


def test_scenario_keys_for_tasks_and_horizons():
    sc = scenario(robot={"spec": "G F a & G F b"}, horizon=2)
    assert str(sc.robots[0].spec) == "G F a & G F b" and sc.horizon == 2
    with pytest.raises(ScenarioError, match=r"robots\[0\]\.spec.*unknown proposition.*dock"):
        scenario(robot={"spec": "G F dock"})
    with pytest.raises(ScenarioError, match="horizon"):
        scenario(horizon=0)
    with pytest.raises(ScenarioError, match=r"robots\[0\]\.spec"):
        scenario(robot={"spec": "G F (a &"})
    assert with_horizon(sc, 5).raw["horizon"] == 5


@pytest.mark.parametrize(
    "spec, key, words",
    [
        ("G F a & G (a -> X b)", r"robots\[0\]\.spec", "uses X"),
        ("F risky", r"robots\[0\]\.spec", "outside an invariant"),
        ("G F a & G !a", r"robots\[0\]\.spec", "unsatisfiable"),
    ],
)
def test_tasks_the_mission_cannot_carry_out_are_refused(spec, key, words):
    with pytest.raises(ScenarioError, match=f"tasks.yaml: {key}: .*{words}"):
        Mission(scenario(robot={"spec": spec}))


def test_a_task_with_no_path_on_the_start_map_is_refused_with_exit_2(tmp_path):
    data = json.loads(json.dumps(BASE))
    data["workspace"]["obstacles"] = [[3, 3], [4, 2]]
    data["obstacles_known"] = True
    data["robots"][0]["spec"] = "F b"
    path = tmp_path / "walled.yaml"
    path.write_text(json.dumps(data))
    res = runner.invoke(app, ["run", str(path), "--out", str(tmp_path / "o"), "--no-figures"])
    assert res.exit_code == 2
    assert "robots[0].spec" in res.output and "cannot be carried out" in res.output
    assert not (tmp_path / "o").exists()


def test_a_team_patrol_runs_and_its_horizon_is_a_flag_and_a_key(tmp_path):
    """The issue's case: spec G F a & G F b once ran 0 steps; now it patrols."""
    data = json.loads(json.dumps(BASE))
    data["spec"] = "G F a & G F b"
    data["max_steps"] = 400
    path = tmp_path / "team.yaml"
    path.write_text(json.dumps(data))
    out = tmp_path / "o"
    res = runner.invoke(app, ["run", str(path), "--out", str(out), "--no-figures", "-q"])
    assert res.exit_code == 3, res.output  # no horizon: patrols until max_steps, undecided
    doc = json.loads((out / "run.json").read_text())
    assert doc["steps"] == 400 and doc["result"]["verdict"] == "unknown"
    assert {r["verdict"] for r in doc["result"]["tasks"]["r1"]} == {"unknown"}
    runs = {}
    for n in (1, 2):
        res = runner.invoke(
            app, ["run", str(path), "--out", str(out), "--no-figures", "-q", "--horizon", str(n)]
        )
        assert res.exit_code == 0, res.output
        runs[n] = json.loads((out / "run.json").read_text())
    assert runs[1]["steps"] < runs[2]["steps"] < 400
    for n, doc in runs.items():
        loops = [e for e in doc["events"] if e["type"] == "loop_completed"]
        assert len(loops) == n and doc["scenario_data"]["horizon"] == n
        assert all(r["judged"] == "loops" for r in doc["result"]["tasks"]["r1"])
    data["horizon"] = 2  # the key, and the flag overriding it
    path.write_text(json.dumps(data))
    res = runner.invoke(app, ["run", str(path), "--out", str(out), "--no-figures", "-q"])
    assert json.loads((out / "run.json").read_text())["steps"] == runs[2]["steps"]
    res = runner.invoke(
        app, ["run", str(path), "--out", str(out), "--no-figures", "-q", "--horizon", "1"]
    )
    assert json.loads((out / "run.json").read_text())["steps"] == runs[1]["steps"]
    res = runner.invoke(app, ["run", str(path), "--out", str(out), "--horizon", "0"])
    assert res.exit_code == 2 and "--horizon" in res.output


def test_the_judgement_fails_a_loop_that_misses_a_region_and_a_cut_off_sequence():
    log = run_mission(scenario(robot={"spec": "G F a & G F b"}, horizon=1))
    assert check_log(log)["verdict"] == "satisfied"
    (loop,) = [e for e in log.events if e["type"] == "loop_completed"]
    cells = decision_cells(log, "r1")
    a_at = [k for k in range(loop["start"], loop["end"]) if cells[k] == (0, 0)]
    loop["end"] = a_at[0]  # a loop recorded short of a: G F a is not met on it
    result = check_log(log)
    verdicts = {r["conjunct"]: r["verdict"] for r in result["tasks"]["r1"]}
    assert verdicts["G F a"] == "violated" and result["verdict"] == "violated"
    sentences = failure_sentences(run_json(log, result), log.scenario)
    assert any("breaks the conjunct G F a of its task: loop 1" in s for s in sentences)
    again = run_mission(scenario(robot={"spec": "G F a & G F b"}, horizon=1))
    (loop,) = [e for e in again.events if e["type"] == "loop_completed"]
    again.events.append(dict(loop))  # one good loop recorded twice does not make two
    again.scenario = dataclasses.replace(again.scenario, horizon=2)
    rows = check_log(again)["tasks"]["r1"]
    assert all(r["verdict"] == "violated" and "overlaps" in r["detail"] for r in rows)
    parked = check_log(run_mission(scenario(robot={"spec": "F G a & G !x1y1"})))
    judged = {r["conjunct"]: (r["judged"], r["verdict"]) for r in parked["tasks"]["r1"]}
    assert judged == {"F G a": ("final cell", "satisfied"), "G !x1y1": ("safety", "satisfied")}
    cut = run_mission(scenario(robot={"spec": "F (a & F b)"}, max_steps=30))
    result = check_log(cut)
    assert result["truncated"] and result["verdict"] == "unknown"
    assert result["tasks"]["r1"][0]["judged"] == "undecided"


# -- the shipped scenarios -------------------------------------------------------------------


def _visits(log, rid):
    return [(e["decision"], e["props"]) for e in log.events if e["type"] == "task_visit"
            and e["robot"] == rid]


def test_patrol_scenario_runs_to_the_end_with_every_conjunct_satisfied():
    sc = load_scenario(SCENARIOS / "patrol.yaml")
    log = run_mission(sc)
    result = check_log(log)
    assert log.done_reason == "all tasks done" and result["verdict"] == "satisfied"
    assert result["collisions"] == 0
    for rid in ("r1", "r2"):
        rows = result["tasks"][rid]
        assert len(rows) == 2 and all(r["verdict"] == "satisfied" for r in rows)
        assert all(r["judged"] == "loops" and r["loops"] == sc.horizon for r in rows)
    kinds = {e["type"] for e in log.events}
    assert {"obstacle_detected", "loop_completed", "task_done"} <= kinds


def test_a_patrol_keeps_its_order_when_an_obstacle_makes_it_replan():
    data = {
        "name": "corridor patrol",
        "workspace": {"cols": 9, "rows": 3, "obstacles": [[5, 1]],
                      "regions": {"a": [[0, 1]], "b": [[8, 1]]}},
        "robots": [{"id": "r1", "start": [7, 1], "sensor_range": 1.0, "comm_range": 2.0,
                    "spec": "G F a & G F b"}],
        "horizon": 2,
        "operator": {"model": "ideal"},
    }
    sc = scenario_from_dict(data, "corridor.yaml")
    log = run_mission(sc)
    assert check_log(log)["verdict"] == "satisfied"
    order = [props[0] for _, props in _visits(log, "r1")]
    assert order[:4] == ["b", "a", "b", "a"]  # alternating: no region twice in a row
    assert all(x != y for x, y in zip(order, order[1:], strict=False))
    first_b = _visits(log, "r1")[0][0]
    first_a = _visits(log, "r1")[1][0]
    replans = [e for e in log.events if e["type"] == "replan"
               and e["reason"] == "obstacle on the plan" and first_b < e["decision"] <= first_a]
    assert replans  # the obstacle was found on the way from b to a
    m = Mission(sc)  # half way from b to a, the region it is heading for comes first
    while not any(e["type"] == "task_visit" for e in m.log.events):
        m.step()
    m.step()
    assert str(heading(m.state, m.state.robots["r1"])) == "!b U a"
    k = replans[0]["decision"]
    cell = decision_cells(log, "r1")[k - 1]
    known = sc.workspace  # the obstacle is known by then; a plan from scratch goes back to b
    fresh = plan(grid_transition_system(known, cell), parse("G !obstacle & G F a & G F b"),
                 "optimal")
    assert fresh.path.index((8, 1)) < fresh.path.index((0, 1))


def test_sequence_scenario_runs_to_the_end_in_order_with_the_operator_helping():
    m = Mission(load_scenario(SCENARIOS / "sequence.yaml"))
    while not m.done:
        m.step()
    log = m.log
    assert m.state.robots["r1"].counters.goals_reached == 3  # each task visit counts (N_G)
    result = check_log(log)
    assert log.done_reason == "all tasks done" and result["verdict"] == "satisfied"
    (row,) = result["tasks"]["r1"]
    assert row["verdict"] == "satisfied" and row["judged"] == "prefix"
    assert [p for _, p in _visits(log, "r1")] == [["pickup"], ["dropoff"], ["home"]]
    helped = [e["goal"] for e in log.events if e["type"] == "human_plan_start"]
    assert helped == ["dropoff", "home"]
    trust = log.robots["r1"].trust
    assert trust[-1][1] > trust[0][1]  # task visits count as goals reached for trust


def test_an_obstacle_found_mid_sequence_does_not_restart_it():
    sc = load_scenario(SCENARIOS / "sequence.yaml")
    data = json.loads(json.dumps(dict(sc.raw)))
    data["robots"][0]["initial_trust"] = 0.2  # no operator help: the long way round
    sc = scenario_from_dict(data, "sequence.yaml")
    log = run_mission(sc)
    assert check_log(log)["verdict"] == "satisfied"
    visits = _visits(log, "r1")
    assert [p for _, p in visits] == [["pickup"], ["dropoff"], ["home"]]
    cells = decision_cells(log, "r1")
    picked = visits[0][0]
    replans = [e for e in log.events if e["type"] == "replan"
               and e["reason"] == "obstacle on the plan" and e["decision"] > picked]
    assert replans and replans[0]["decision"] < visits[1][0]  # found between pickup and dropoff
    assert (7, 0) not in cells[picked + 1:]  # the pickup is not visited again
    assert not any(e["type"] == "human_plan_start" for e in log.events)
    k = replans[0]["decision"]
    fresh = plan(
        grid_transition_system(sc.workspace, cells[k - 1]),
        parse("G !obstacle"),
        task=TaskProgress(sc.robots[0].spec),  # from scratch it would fetch the pickup again
    )
    assert (7, 0) in fresh.path


def test_a_patrol_resumes_from_a_snapshot_as_it_would_have_gone_on():
    sc = scenario(robot={"spec": "G F a & G F b"}, horizon=2)
    whole = run_mission(sc)
    m = Mission(sc)
    for _ in range(9):
        m.step()
    again = Mission.restore(json.loads(json.dumps(m.snapshot())))
    while not again.done:
        again.step()
    assert again.log.events == whole.events
    assert again.log.robots["r1"].cells == whole.robots["r1"].cells


# -- contracts -------------------------------------------------------------------------------


def test_contracts_with_patrols_hold_and_fail_where_a_patrol_meets_a_final_goal():
    data = {
        "name": "patrols",
        "workspace": {"cols": 5, "rows": 4, "obstacles": [[2, 1]],
                      "regions": {"a": [[0, 0]], "b": [[0, 3]], "c": [[4, 0]], "d": [[4, 3]]}},
        "robots": [{"id": "r1", "start": [1, 1], "spec": "G F a & G F b"},
                   {"id": "r2", "start": [3, 1], "spec": "G F c & G F d"}],
    }
    v = verify_scenario(scenario_from_dict(data))
    assert v.status == "hold"
    assert "G F r1_a" in str(v.decomposition.robots["r1"].contract.guarantees)
    assert "G F r2_d" in str(v.decomposition.team_spec)
    data["robots"][1] = {"id": "r2", "start": [3, 1], "final_goals": [[0, 3]]}
    v = verify_scenario(scenario_from_dict(data))
    (failed,) = v.failed()
    assert failed.kind == "implementation" and failed.robot == "r1"
    assert "G F b" in failed.detail and "F G !x0y3" in failed.detail


def test_team_goals_keep_their_assignment_next_to_a_patrol():
    data = {
        "name": "mixed",
        "workspace": {"cols": 6, "rows": 5, "obstacles": [[2, 2], [3, 2]],
                      "regions": {"a": [[0, 0]], "b": [[5, 4]]}},
        "robots": [{"id": "r1", "start": [1, 1], "spec": "G F a & G F b"},
                   {"id": "r2", "start": [4, 1]}],
        "goals": [[0, 4], [5, 0]],
        "horizon": 2,
        "operator": {"model": "ideal"},
    }
    log = run_mission(scenario_from_dict(data))
    result = check_log(log)
    assert result["verdict"] == "satisfied" and result["all_goals_reached"]
    (first,) = log.assignments
    assert first["verified"] and all(first["goals"][r] for r in ("r1", "r2"))
    owner = {json.dumps(g): rid for rid, gs in first["goals"].items() for g in gs}
    for rid in ("r1", "r2"):  # each team goal reached by the robot it was assigned to
        assert {owner[json.dumps(g)] for g in log.robots[rid].goals_reached} == {rid}
    assert len([e for e in log.events if e["type"] == "loop_completed"]) == 2
