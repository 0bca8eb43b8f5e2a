"""The trust fit (hri fit-trust) and the session log it reads."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from hri_formal.cli import app
from hri_formal.errors import SessionLogError
from hri_formal.mission.session import SessionWriter, read_session
from hri_formal.mission.trust import TrustModel
from hri_formal.mission.trust_fit import (
    BOUNDS,
    THESIS_COEFFICIENTS,
    fit_sessions,
    simulate_trust,
    trust_series,
)
from hri_formal.scenario.load import scenario_from_dict
from hri_formal.scenario.model import TrustParams

cli = CliRunner()

# Known coefficients of the synthetic participant; trust stays inside (0, 1) with them.
TRUTH = TrustParams(A=0.96, B1=0.03, B2=0.025, C1=0.08, C2=0.05, D1=0.15, D2=0.05,
                    C_O=1.0, C_G=2.0, C_H=-1.0)


def synthetic_inputs(rng, k, faults=True):
    """Random but plausible trust-model inputs: growing counts, a fault, varying P_H."""
    obstacles = np.cumsum(rng.random(k) < 0.15)
    goals = np.cumsum(rng.random(k) < 0.04)
    fault = np.zeros(k, dtype=int)
    if faults:
        fault[rng.integers(k // 4, 3 * k // 4):] = 1
    p_human = np.clip(1.0 - np.abs(np.cumsum(rng.normal(0, 0.06, k))), 0.3, 1.0)
    return obstacles, goals, fault, p_human


def write_session(path, coef, robots, rng, k=60, noise=0.01, faults=True, every=1,
                  true_initial=0.5):
    """Write a session log whose trust reports are ``coef``'s model trust plus noise.

    The model trust comes from the mission's own TrustModel (not from the fit's code); the
    header says the initial trust is 0.5, the participant starts from ``true_initial``.
    """
    initial = {r: 0.5 for r in robots}
    writer = SessionWriter(
        path,
        {"source": "simulated", "scenario": "synthetic", "seed": 0, "dt": 0.1,
         "robots": list(robots), "initial_trust": initial, "trust": dataclasses.asdict(coef)},
        0.1,
    )
    model = TrustModel(coef, {r: true_initial for r in robots})
    inputs = {r: synthetic_inputs(rng, k, faults) for r in robots}
    truth = {r: [] for r in robots}
    for j in range(k):
        step = 10 * (j + 1)
        values = {}
        for r in robots:
            n_o, n_g, n_h, ph = (int(inputs[r][0][j]), int(inputs[r][1][j]),
                                 int(inputs[r][2][j]), float(inputs[r][3][j]))
            t = model.update(r, n_o, n_g, ph, n_h)
            truth[r].append(t)
            values[r] = {"obstacles": n_o, "goals": n_g, "faults": n_h, "p_human": ph, "trust": t}
        writer.write("decision", step, gamma=0.0, robots=values)
        if j % every == 0:
            for r in robots:
                y = float(np.clip(values[r]["trust"] + rng.normal(0, noise), 0, 1))
                writer.write("trust_report", step + 3, robot=r, trust=y)
    writer.close()
    return truth


def test_simulate_trust_is_the_missions_trust_model(tmp_path):
    rng = np.random.default_rng(3)
    truth = write_session(tmp_path / "s.jsonl", TRUTH, ["r1", "r2"], rng)
    for s in trust_series(read_session(tmp_path / "s.jsonl")):
        ours = simulate_trust(dataclasses.asdict(TRUTH), s)
        assert ours[0] == 0.5
        np.testing.assert_allclose(ours[1:], truth[s.robot], rtol=0, atol=1e-12)
        np.testing.assert_allclose(ours[1:], s.model_trust, rtol=0, atol=1e-12)


def test_known_answer_synthetic(tmp_path):
    """Coefficients come back within 0.01 (A, B, D) and 0.03 (C) from 3 noisy sessions."""
    rng = np.random.default_rng(11)
    paths = []
    for i in range(3):
        p = tmp_path / f"s{i}.jsonl"
        write_session(p, TRUTH, ["r1", "r2"], rng, noise=0.01)
        paths.append(p)
    fit = fit_sessions([read_session(p) for p in paths])
    got = fit.coefficients()
    tol = {"A": 0.01, "B1": 0.01, "B2": 0.01, "C1": 0.03, "C2": 0.03, "D1": 0.01, "D2": 0.01}
    for name in THESIS_COEFFICIENTS:
        assert abs(got[name] - getattr(TRUTH, name)) <= tol[name], (name, got[name])
    assert fit.overall.rmse < 0.015
    assert fit.overall.r2 is not None and fit.overall.r2 > 0.95
    assert set(fit.per_robot) == {"r1", "r2"}
    assert not [w for w in fit.warnings if "not identifiable" in w]


def test_no_fault_makes_the_fault_coefficients_unidentifiable(tmp_path):
    rng = np.random.default_rng(5)
    write_session(tmp_path / "s.jsonl", TRUTH, ["r1"], rng, faults=False)
    fit = fit_sessions([read_session(tmp_path / "s.jsonl")])
    text = "\n".join(fit.warnings)
    assert "D1 is not identifiable: no fault happened" in text
    assert "D2 is not identifiable: no fault happened" in text
    assert np.isinf(fit.standard_errors["D1"])
    # the others are still fitted
    assert abs(fit.coefficients()["A"] - TRUTH.A) < 0.02


def test_rewards_and_gains_only_as_products(tmp_path):
    """B1, B2 with both rewards free: only B * C is identifiable; the fit says so."""
    rng = np.random.default_rng(8)
    write_session(tmp_path / "s.jsonl", TRUTH, ["r1", "r2"], rng)
    fit = fit_sessions([read_session(tmp_path / "s.jsonl")],
                       free=["A", "B1", "B2", "C_O", "C_G"])
    assert any("not identifiable apart from" in w for w in fit.warnings), fit.warnings
    named = " ".join(w for w in fit.warnings if "apart from" in w)
    assert {"B1", "C_O"} <= set(named.replace(",", " ").replace(":", " ").split()) or \
        {"B2", "C_G"} <= set(named.replace(",", " ").replace(":", " ").split())


def test_fit_keeps_the_bounds_and_says_which_it_reached(tmp_path):
    """Trust that grows by itself (A = 1.02) is outside the model's bounds: A stops at 1."""
    rng = np.random.default_rng(2)
    grows = dataclasses.replace(TRUTH, A=1.02, C1=0.0, C2=0.0)
    write_session(tmp_path / "s.jsonl", grows, ["r1"], rng, faults=False, k=30)
    fit = fit_sessions([read_session(tmp_path / "s.jsonl")])
    for name, value in fit.coefficients().items():
        lo, hi = BOUNDS[name]
        assert lo <= value <= hi
    assert fit.coefficients()["A"] == pytest.approx(1.0)
    assert "A" in fit.at_bound


@pytest.mark.parametrize(
    ("line", "expect"),
    [
        ("not json", "line 2: not JSON"),
        ('{"type": "trust_report", "wall": "x", "elapsed": 1, "step": 3, "time": 0.3, '
         '"robot": "r1"}', "line 2: missing 'trust'"),
        ('{"type": "trust_report", "wall": "x", "elapsed": 1, "step": 3, "time": 0.3, '
         '"robot": "r9", "trust": 0.5}', "line 2: unknown robot 'r9'"),
        ('{"type": "trust_report", "wall": "x", "elapsed": 1, "step": 3, "time": 0.3, '
         '"robot": "r1", "trust": 1.5}', "line 2: trust must lie in [0, 1]"),
        ('{"type": "decision", "wall": "x", "elapsed": 1, "step": 3, "time": 0.3, "gamma": 0, '
         '"robots": {"r1": {"obstacles": 0, "goals": 0, "faults": 0, "trust": 0.5}}}',
         "line 2: missing 'robots.r1.p_human'"),
        ('{"type": "nope", "wall": "x", "elapsed": 1, "step": 3, "time": 0.3}',
         "line 2: unknown record type 'nope'"),
    ],
)
def test_bad_session_lines_are_named(tmp_path, line, expect):
    p = tmp_path / "bad.jsonl"
    header = {"type": "session", "wall": "x", "elapsed": 0, "step": 0, "time": 0, "version": 1,
              "source": "console", "scenario": "s", "seed": 0, "dt": 0.1, "robots": ["r1"],
              "initial_trust": {"r1": 0.5}, "trust": dataclasses.asdict(TRUTH)}
    p.write_text(json.dumps(header) + "\n" + line + "\n")
    with pytest.raises(SessionLogError) as err:
        read_session(p)
    assert str(err.value).startswith(str(p)) and expect in str(err.value)


def test_header_must_come_first(tmp_path):
    p = tmp_path / "bad.jsonl"
    p.write_text('{"type": "control", "wall": "x", "elapsed": 0, "step": 0, "time": 0, '
                 '"action": "pause"}\n')
    with pytest.raises(SessionLogError, match="line 1: the first record must be the 'session'"):
        read_session(p)


def test_cli_writes_a_trust_block_a_scenario_accepts(tmp_path):
    rng = np.random.default_rng(4)
    write_session(tmp_path / "a.jsonl", TRUTH, ["r1", "r2"], rng)
    write_session(tmp_path / "b.jsonl", TRUTH, ["r1", "r2"], rng)
    out = tmp_path / "fit" / "trust.yaml"
    res = cli.invoke(app, ["fit-trust", str(tmp_path / "a.jsonl"), str(tmp_path / "b.jsonl"),
                           "--out", str(out), "--quiet"])
    assert res.exit_code == 0, res.output
    doc = yaml.safe_load(out.read_text())
    assert doc["fit"]["sessions"] == ["a.jsonl", "b.jsonl"]
    assert set(doc["fit"]["per_robot"]) == {"r1", "r2"}
    assert doc["fit"]["overall"]["reports"] == 240
    assert 0 < doc["fit"]["overall"]["rmse"] < 0.02
    assert (tmp_path / "fit" / "trust_fit.png").stat().st_size > 10_000
    sc = scenario_from_dict({
        "name": "t", "workspace": {"cols": 3, "rows": 3},
        "robots": [{"id": "r1", "start": [0, 0]}], "goals": [[2, 2]], "trust": doc["trust"],
    })
    assert sc.trust.A == pytest.approx(doc["trust"]["A"])
    assert "overall:" in res.output and "r1:" in res.output


def test_cli_bad_inputs_exit_2_and_write_nothing(tmp_path):
    bad = tmp_path / "bad.jsonl"
    bad.write_text("{}\n")
    out = tmp_path / "trust.yaml"
    res = cli.invoke(app, ["fit-trust", str(bad), "--out", str(out)])
    assert res.exit_code == 2 and "bad.jsonl, line 1" in res.output and not out.exists()
    res = cli.invoke(app, ["fit-trust", str(tmp_path / "missing.jsonl"), "--out", str(out)])
    assert res.exit_code == 2 and "cannot read" in res.output and not out.exists()
    rng = np.random.default_rng(1)
    write_session(tmp_path / "ok.jsonl", TRUTH, ["r1"], rng, k=5)
    res = cli.invoke(app, ["fit-trust", str(tmp_path / "ok.jsonl"), "--free", "A,Z9"])
    assert res.exit_code == 2 and "--free" in res.output and "Z9" in res.output
    assert "Traceback" not in res.output


def test_known_answer_from_missions_with_the_simulated_operator(tmp_path):
    """Sessions of real missions (simulated operator, seeded report noise 0.01) fit back.

    Stated tolerance: A within 0.015; B1, B2, D1, D2 within 0.01; C1 - C2 within 0.01. C1
    and C2 apart are weakly identified by such short missions (P_H hardly moves): the fit
    must say so (large standard errors, or a warning) rather than claim them.
    """
    from _console import scenario_copy
    from _support import SCENARIOS

    from hri_formal.mission.simulated_session import simulate_session
    from hri_formal.scenario import load_scenario

    truth = {n: getattr(TRUTH, n) for n in THESIS_COEFFICIENTS}
    sessions = []
    for i, name in enumerate(("gap_fault", "isr", "fig44_low")):
        sc = load_scenario(scenario_copy(SCENARIOS / f"{name}.yaml", tmp_path, trust=truth))
        path = tmp_path / f"{name}.jsonl"
        simulate_session(sc, path, seed=i, noise=0.01)
        sessions.append(read_session(path))
        # the recorded inputs are the ones the mission's trust model used
        for s in trust_series(sessions[-1]):
            np.testing.assert_allclose(simulate_trust(dataclasses.asdict(sc.trust), s)[1:],
                                       s.model_trust, rtol=0, atol=1e-12)
    assert any(r["event"]["type"] == "fault" for r in sessions[0].of_type("event"))
    fit = fit_sessions(sessions)
    got = fit.coefficients()
    assert abs(got["A"] - TRUTH.A) <= 0.015
    for name in ("B1", "B2", "D1", "D2"):
        assert abs(got[name] - getattr(TRUTH, name)) <= 0.01, (name, got[name])
    assert abs((got["C1"] - got["C2"]) - (TRUTH.C1 - TRUTH.C2)) <= 0.01
    assert fit.overall.rmse < 0.012 and fit.overall.r2 > 0.99
    assert set(fit.per_robot) == {"r1", "r2", "r3"}
    # The fit claims no more than it knows: every coefficient it does not flag lies within
    # three of its standard errors of the truth, and C1, C2 apart (P_H hardly moves) carry
    # standard errors far above those of the coefficients the data pins down.
    poorly = {w.split()[0] for w in fit.warnings if "poorly determined" in w}
    assert poorly <= {"C1", "C2"}
    se = fit.standard_errors
    for name in THESIS_COEFFICIENTS:
        assert name in poorly or abs(got[name] - truth[name]) <= 3 * se[name], (name, got, se)
    pinned = max(se[n] for n in ("A", "B1", "B2", "D1", "D2"))
    assert min(se["C1"], se["C2"]) > 5 * pinned, se


def test_cli_simulate_session_then_fit(tmp_path):
    from _support import SCENARIOS

    log = tmp_path / "sim" / "s.jsonl"
    res = cli.invoke(app, ["simulate-session", str(SCENARIOS / "gap_fault.yaml"), "--out",
                           str(log), "--noise", "0", "--report-every", "2", "--quiet"])
    assert res.exit_code == 0, res.output
    session = read_session(log)
    decisions, reports = session.of_type("decision"), session.of_type("trust_report")
    assert len(reports) == len(decisions) // 2 > 5
    by_step = {d["step"]: d["robots"]["r1"]["trust"] for d in decisions}
    assert all(r["trust"] == pytest.approx(by_step[r["step"]]) for r in reports)  # no noise
    assert session.of_type("request") and session.of_type("answer")
    assert session.header["source"] == "simulated" and session.header["scenario_sha256"]
    res = cli.invoke(app, ["fit-trust", str(log), "--out", str(tmp_path / "t.yaml"),
                           "--free", "A,B1,D1", "--no-figures", "--quiet"])
    assert res.exit_code == 0, res.output
    doc = yaml.safe_load((tmp_path / "t.yaml").read_text())
    assert doc["fit"]["fitted"] == ["A", "B1", "D1"] and doc["fit"]["overall"]["rmse"] < 0.05
    res = cli.invoke(app, ["simulate-session", str(tmp_path / "none.yaml"), "--out", str(log)])
    assert res.exit_code == 2 and "none.yaml" in res.output


def test_fit_initial_trust(tmp_path):
    rng = np.random.default_rng(9)
    write_session(tmp_path / "s.jsonl", TRUTH, ["r1", "r2"], rng, true_initial=0.75)
    session = read_session(tmp_path / "s.jsonl")
    held = fit_sessions([session])
    fitted = fit_sessions([session], fit_initial=True)
    assert fitted.overall.rmse < 0.015 < held.overall.rmse
    for value in fitted.initial.values():
        assert value == pytest.approx(0.75, abs=0.03)
    from hri_formal.mission.trust_fit import fit_report

    assert set(fit_report(fitted)["fit"]["initial_trust"]) == {"s.jsonl/r1", "s.jsonl/r2"}
    assert "initial_trust" not in fit_report(held)["fit"]
