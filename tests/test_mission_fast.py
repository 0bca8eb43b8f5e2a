"""The mission's speed-ups keep its behaviour (issue 14): --fast, ranges, the protocol."""

import itertools
import random
from pathlib import Path

import numpy as np
import pytest
from _support import SCENARIOS

from hri_formal.mission import Mission, check_log, knowledge, protocol, run_mission
from hri_formal.mission.protocol import Intent, resolve
from hri_formal.mission.report import decision_cells
from hri_formal.scenario import load_scenario, scenario_from_dict
from hri_formal.scenario.movingai import scenario_data

DATA = Path(__file__).resolve().parent / "data" / "movingai"


def _mapf(k):
    data = scenario_data(DATA / "empty-8-8.map", DATA / "empty-8-8-random-1.scen", k)
    return scenario_from_dict(data, f"empty-8-8 k={k}")


@pytest.mark.parametrize("scenario", ["mapf", "crossing.yaml", "deadlock.yaml", "gap_fault.yaml"])
def test_fast_gives_the_same_discrete_record(scenario):
    sc = _mapf(12) if scenario == "mapf" else load_scenario(SCENARIOS / scenario)
    full = run_mission(sc)
    fast = run_mission(sc, fast=True)
    per = sc.protocol.steps_per_move
    assert fast.events == full.events
    assert fast.decisions == full.decisions and fast.steps == full.steps
    for rid in full.robots:
        assert decision_cells(fast, rid) == decision_cells(full, rid)
        assert fast.robots[rid].trust == full.robots[rid].trust
        assert fast.robots[rid].propositions == full.robots[rid].propositions
    assert check_log(fast)["collisions"] == check_log(full)["collisions"] == 0
    if scenario == "mapf":  # robot mode throughout: one sample per decision step
        for rid in full.robots:
            steps = [s for s, _x, _y in fast.robots[rid].cells]
            assert all(s % per == 0 for s in steps) and len(steps) == fast.decisions + 1
            assert len(full.robots[rid].cells) == full.steps + 1
            sampled = [t for t in full.robots[rid].trajectory if round(t[0] / sc.dt) % per == 0]
            assert fast.robots[rid].trajectory == sampled  # the same positions, bit for bit


def test_fast_still_checks_the_abstraction(monkeypatch):
    from hri_formal.errors import SimulationError
    from hri_formal.mission import motion

    m = Mission(_mapf(4), fast=True)
    m.step()
    real = motion.intents

    def astray(state):
        wants, moves = real(state)
        rid = state.order[0]
        path, refs = moves[rid]
        far = np.array(refs[-1]) + np.array([3.0 * state.ws.cell_size, 0.0])
        moves[rid] = (path, [far] * len(refs))  # a reference three cells off its move
        return wants, moves

    monkeypatch.setattr("hri_formal.mission.conflicts.intents", astray)
    with pytest.raises(SimulationError, match="bisimulation broken"):
        for _ in range(5):
            m.step()


def test_in_range_follows_the_robots():
    m = Mission(_mapf(6))
    sc = m.scenario
    for _ in range(3):
        state = m.state
        for a, b in itertools.permutations(state.order, 2):
            ra, rb = state.robots[a], state.robots[b]
            reach = min(ra.spec.comm_range, rb.spec.comm_range)
            near = float(np.linalg.norm(ra.motion.pos - rb.motion.pos)) <= reach + 1e-9
            assert knowledge.in_range(state, a, b) == near
            assert (b in knowledge.partners(state, a)) == near
        m.step()
    assert sc.robots


def test_in_range_with_short_ranges():
    data = dict(scenario_data(DATA / "empty-8-8.map", DATA / "empty-8-8-random-1.scen", 6, 2.5))
    m = Mission(scenario_from_dict(data, "short"))
    state = m.state
    pairs = list(itertools.permutations(state.order, 2))
    got = [knowledge.in_range(state, a, b) for a, b in pairs]
    assert any(got) and not all(got)  # some pairs out of range: the matrix is not trivial
    for (a, b), ok in zip(pairs, got, strict=True):
        d = np.linalg.norm(state.robots[a].motion.pos - state.robots[b].motion.pos)
        assert ok == (d <= 2.5 + 1e-9)


def _random_intents(rng, n, size=4):
    cells = [(x, y) for x in range(size) for y in range(size)]
    out = {}
    for i, c in enumerate(rng.sample(cells, n)):
        rid = f"r{i}"
        steps = [c]
        for _ in range(rng.randrange(5)):
            x, y = steps[-1]
            dx, dy = rng.choice([(0, 0), (1, 0), (-1, 0), (0, 1), (0, -1), (1, 0), (0, 1)])
            steps.append((min(max(x + dx, 0), size - 1), min(max(y + dy, 0), size - 1)))
        path = (steps[1],) if len(steps) > 1 and steps[1] != c else ()
        out[rid] = Intent(rid, c, path, tuple(steps[2:]), rng.randrange(2))
    return out


@pytest.mark.parametrize("seed", range(40))
def test_protocol_decides_as_when_every_pair_is_looked_at(seed, monkeypatch):
    rng = random.Random(seed)
    intents = _random_intents(rng, rng.randrange(2, 9))
    ids = sorted(intents)
    groups = [frozenset(ids[:2])] if seed % 3 == 0 else []
    far = {frozenset(p) for p in itertools.combinations(ids, 2) if rng.random() < 0.2}

    def in_range(a, b):
        return frozenset((a, b)) not in far

    fast = resolve(intents, in_range, groups)
    monkeypatch.setattr(protocol, "_near", lambda its, names: {i: set(names) - {i} for i in names})
    every = resolve(intents, in_range, groups)
    assert fast == every


def test_the_random_intents_meet_every_rule():
    # The cases above exercise waits and head-on replans, not only free moves.
    rng = random.Random(0)
    seen = set()
    for _ in range(40):
        intents = _random_intents(rng, rng.randrange(2, 9))
        seen.update(d.action for d in resolve(intents, lambda a, b: True).values())
        seen.update(d.conflict for d in resolve(intents, lambda a, b: True).values())
    assert {"go", "wait", "replan", "head_on", "crossing", "blocked"} <= seen


def test_obstacles_in_range_counted_at_once():
    from hri_formal.mission.sensing import ObstacleIndex, obstacles_of, sensed

    sc = load_scenario(SCENARIOS / "isr.yaml")
    index = ObstacleIndex(obstacles_of(sc.workspace))
    rng = np.random.default_rng(0)
    points = rng.uniform(0, sc.workspace.cols * sc.workspace.cell_size, size=(30, 2))
    reach = rng.uniform(0.5, 4.0, size=30)
    counts = index.counts_within(points, reach)
    expected = [len(sensed(index, tuple(p), r)) for p, r in zip(points, reach, strict=True)]
    assert counts.tolist() == expected and 0 < sum(expected)


def test_knowledge_key_follows_the_set():
    from hri_formal.mission.state import Knowledge

    k = Knowledge({1, 2})
    assert k.key == frozenset({1, 2})
    k.known.add(3)
    assert k.key == frozenset({1, 2, 3})
    k.known = {1, 2, 3, 4}
    assert k.key == frozenset({1, 2, 3, 4})


def test_hri_run_fast_writes_the_same_decisions(tmp_path):
    import json

    from typer.testing import CliRunner

    from hri_formal.cli import app

    runner = CliRunner()
    docs = {}
    for flag in ("--fast", "--full-rate"):
        out = tmp_path / flag.strip("-")
        res = runner.invoke(
            app,
            ["run", str(SCENARIOS / "head_on.yaml"), "--out", str(out), "--no-figures", "-q", flag],
        )
        assert res.exit_code == 0, res.output
        docs[flag] = json.loads((out / "run.json").read_text())
    fast, full = docs["--fast"], docs["--full-rate"]
    per = full["steps_per_move"]
    assert fast["events"] == full["events"]
    # the separation is measured on the samples recorded: fewer with --fast
    assert fast["result"]["min_distance_m"] >= full["result"]["min_distance_m"]
    same = {k: v for k, v in full["result"].items() if k != "min_distance_m"}
    assert {k: v for k, v in fast["result"].items() if k != "min_distance_m"} == same
    for rid, rec in full["robots"].items():
        assert fast["robots"][rid]["cells"] == [c for c in rec["cells"] if c[0] % per == 0]
        assert len(fast["robots"][rid]["cells"]) < len(rec["cells"])
