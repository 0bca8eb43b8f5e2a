import json
import subprocess
import sys

import pytest
from _support import ROOT, SCENARIOS
from typer.testing import CliRunner

from hri_formal.cli import app
from hri_formal.ltl import holds, parse
from hri_formal.planning.team import robot_system
from hri_formal.scenario import load_scenario

runner = CliRunner()


def run(*args):
    return runner.invoke(app, [str(a) for a in args])


def test_plan_writes_json_smv_and_figure(tmp_path):
    out = tmp_path / "out"
    res = run("plan", SCENARIOS / "fig43.yaml", "--out", out, "--quiet")
    assert res.exit_code == 0, res.output
    doc = json.loads((out / "plan.json").read_text())
    assert doc["scenario"] == "fig43" and doc["status"] == "planned"
    sc = load_scenario(SCENARIOS / "fig43.yaml")
    for rid, entry in doc["robots"].items():
        assert (out / entry["smv"]).read_text().startswith("-- hri-formal")
        path = [tuple(c) for c in entry["path"]]
        ts = robot_system(sc, rid)
        lasso_ok = holds(
            parse(entry["spec"]),
            __import__("hri_formal").Lasso(tuple(ts.labels(c) for c in path), entry["loop_start"]),
        )
        assert lasso_ok
        assert entry["moves"] == entry["loop_start"] == 2
        assert entry["engine"] == "shortest"
    assert (out / "plan.png").stat().st_size > 1000


def test_plan_engines(tmp_path):
    for engine in ("ltl", "shortest", "auto"):
        res = run(
            "plan",
            SCENARIOS / "fig44.yaml",
            "--out",
            tmp_path / engine,
            "--engine",
            engine,
            "-q",
            "--no-figures",
        )
        assert res.exit_code == 0, res.output
        doc = json.loads((tmp_path / engine / "plan.json").read_text())
        assert doc["robots"]["r1"]["engine"] == ("ltl" if engine == "ltl" else "shortest")
        assert doc["robots"]["r1"]["path"][-1] == [4, 2] or engine == "ltl"


def test_no_plan_exit_1_with_reason(tmp_path):
    sc = tmp_path / "walled.yaml"
    sc.write_text(
        "name: walled\nworkspace: {cols: 4, rows: 4, obstacles: [[2, 3], [3, 2], [2, 2]]}\n"
        "robots: [{id: r1, start: [0, 0]}]\ngoals: [[3, 3]]\n"
    )
    res = run("plan", sc, "--out", tmp_path / "o", "-q")
    assert res.exit_code == 1
    assert "cannot be reached from [0, 0] without crossing an obstacle" in res.output
    doc = json.loads((tmp_path / "o" / "plan.json").read_text())
    assert doc["status"] == "no_plan"
    assert "x3y3 ([3, 3]) cannot be reached" in doc["robots"]["r1"]["reason"]


@pytest.mark.invalid_outputs
def test_bad_input_exit_2_no_traceback_outputs_intact(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    (out / "plan.json").write_text("previous run")
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: b\nworkspace: {cols: 3, rows: 3}\nrobots: [{id: r1, start: [0, 7]}]\n")
    res = run("plan", bad, "--out", out)
    assert res.exit_code == 2
    assert f"{bad}: robots[0].start: cell [0, 7] is off the 3 x 3 grid" in res.output
    assert "Traceback" not in res.output
    assert (out / "plan.json").read_text() == "previous run"


def test_bad_engine_and_missing_file(tmp_path):
    res = run("plan", SCENARIOS / "fig43.yaml", "--out", tmp_path, "--engine", "magic")
    assert res.exit_code == 2 and "magic" not in "" and "--engine" in res.output
    res = run("plan", tmp_path / "none.yaml", "--out", tmp_path)
    assert res.exit_code == 2 and "cannot read the file" in res.output


def test_smv_prints_model_nusmv_accepts(tmp_path):
    res = run("smv", SCENARIOS / "demo.yaml")
    assert res.exit_code == 0
    assert "INVARSPEC" in res.output and "visited_1" in res.output
    res = run("smv", SCENARIOS / "fig43.yaml", "--robot", "r2", "--engine", "ltl")
    assert res.exit_code == 0 and "LTLSPEC" in res.output and "region8" in res.output
    model = tmp_path / "r2.smv"
    model.write_text(res.output)
    nusmv = ROOT / ".venv" / "bin" / "NuSMV"
    if not nusmv.exists():
        pytest.fail("the NuSMV executable is not installed in .venv/bin (tools/setup.sh does it)")
    done = subprocess.run([str(nusmv), str(model)], capture_output=True, text=True, timeout=60)
    assert "is false" in done.stdout  # the negated spec fails: a plan exists
    res = run("smv", SCENARIOS / "fig43.yaml", "--robot", "r9")
    assert res.exit_code == 2 and "no robot 'r9'" in res.output


def test_python_dash_m_entry_point(tmp_path):
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "hri_formal",
            "plan",
            str(SCENARIOS / "fig44.yaml"),
            "--out",
            str(tmp_path),
            "--no-figures",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert "r1: 10 moves, cost 11 (shortest" in done.stderr
    assert json.loads((tmp_path / "plan.json").read_text())["robots"]["r1"]["moves"] == 10
