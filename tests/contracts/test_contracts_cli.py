"""``hri verify`` through typer's CliRunner: table, verify.json, exit codes."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from hri_formal.cli import verify as cli_verify
from hri_formal.contracts import ltl_backend
from hri_formal.errors import CheckTimeout

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


@pytest.fixture(scope="module")
def app() -> typer.Typer:
    try:  # once the lead registers it, test the real command
        from hri_formal.cli import app as real

        if any(c.name == "verify" for c in real.registered_commands):
            return real
    except ImportError:  # pragma: no cover
        pass
    local = typer.Typer()
    local.command("verify")(cli_verify.verify)
    local.command("noop")(lambda: None)  # two commands: typer keeps "verify" as a subcommand
    return local


def run(app: typer.Typer, *args: str):
    return CliRunner().invoke(app, ["verify", *args])


def test_fig43_holds(app: typer.Typer, tmp_path: Path) -> None:
    r = run(app, str(SCENARIOS / "fig43.yaml"), "--out", str(tmp_path))
    assert r.exit_code == 0, r.output
    assert "r1 implements its contract" in r.output and "holds" in r.output
    assert "r1: assumes G !r2_obstacle; guarantees F r1_region4 & G !r1_obstacle" in r.output
    doc = json.loads((tmp_path / "verify.json").read_text())
    assert doc["scenario"] == "fig43" and doc["all_hold"] is True
    o = doc["obligations"][0]
    assert set(o) >= {"name", "robot", "kind", "formula", "holds", "seconds", "counterexample"}
    assert o["robot"] == "r1" and o["kind"] == "implementation" and o["holds"] is True
    assert o["counterexample"] is None


def test_wrong_decomposition_exits_1_with_counterexample(app: typer.Typer, tmp_path: Path) -> None:
    r = run(app, str(SCENARIOS / "fig43_blocked.yaml"), "--out", str(tmp_path))
    assert r.exit_code == 1, r.output
    assert "FAILS: r1 implements its contract" in r.output
    assert "counterexample" in r.output and "loop starts" in r.output
    doc = json.loads((tmp_path / "verify.json").read_text())
    assert doc["all_hold"] is False and doc["status"] == "fail"
    bad = [o for o in doc["obligations"] if o["holds"] is False]
    assert [(o["kind"], o["robot"]) for o in bad] == [("implementation", "r1")]
    cex = bad[0]["counterexample"]
    assert 0 <= cex["loop_start"] < len(cex["steps"])
    assert any(step["r1_obstacle"] for step in cex["steps"])


def test_unknown_exits_3(app: typer.Typer, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def slow(*args: object, **kwargs: object) -> list[object]:
        raise CheckTimeout("NuSMV did not finish within 1 s")

    for entry in ("check_ltl", "falsify", "check_ltl_race"):  # every check NuSMV makes
        monkeypatch.setattr(ltl_backend.nusmv, entry, slow)
    r = run(app, str(SCENARIOS / "fig43.yaml"), "--out", str(tmp_path), "--timeout", "1")
    assert r.exit_code == 3, r.output
    doc = json.loads((tmp_path / "verify.json").read_text())
    assert doc["status"] == "unknown" and doc["all_hold"] is False
    # Without NuSMV only what propositional logic proves (subsumption) can hold.
    checked = [o for o in doc["obligations"] if o["kind"] != "coverage"]
    assert all(o["holds"] is None or o["engine"] == "subsumption" for o in checked)
    assert any(o["holds"] is None for o in checked)


def test_bad_input_exits_2(app: typer.Typer, tmp_path: Path) -> None:
    r = run(app, str(tmp_path / "missing.yaml"), "--out", str(tmp_path))
    assert r.exit_code == 2
    assert "cannot read the file" in r.output
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nworkspace: {cols: 3, rows: 3}\nrobots: [{id: r1, start: [5, 5]}]\n")
    r = run(app, str(bad), "--out", str(tmp_path))
    assert r.exit_code == 2 and "robots[0].start" in r.output
    assert not (tmp_path / "verify.json").exists()


def test_default_out_is_the_current_folder(
    app: typer.Typer, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    r = run(app, str(SCENARIOS / "fig43.yaml"))
    assert r.exit_code == 0, r.output
    assert (tmp_path / "verify.json").exists()
