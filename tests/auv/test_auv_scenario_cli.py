import json
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from hri_formal.auv.scenario import SCENARIO_DIR, load_scenario, parse_scenario
from hri_formal.cli.auv import app
from hri_formal.errors import ScenarioError

KINDS = ["crosscurrent", "sweep", "obstacles", "figure8"]


@pytest.mark.parametrize("kind", KINDS)
def test_shipped_scenarios_load(kind):
    scn = load_scenario(SCENARIO_DIR / f"auv_{kind}.yaml", kind=kind)
    assert scn.kind == kind


def _base(kind="crosscurrent"):
    return yaml.safe_load((SCENARIO_DIR / f"auv_{kind}.yaml").read_text())


@pytest.mark.parametrize(
    "edit,key,match",
    [
        (lambda d: d.update(colour="red"), "colour", "unknown key"),
        (lambda d: d["control"].update(r_auto=[1000, "x", 1]), "control.r_auto[1]", "number"),
        (lambda d: d["control"].update(r_auto=[1000, 500]), "control.r_auto", "at least 3"),
        (
            lambda d: d["control"].update(r_auto=[1000, -5, 1]),
            "control.r_auto[1]",
            "greater than 0",
        ),
        (lambda d: d.update(max_time_s="long"), "max_time_s", "number"),
        (lambda d: d["start"].update(psi="north"), "start.psi", "unknown key"),
        (lambda d: d.update(mode="telepathic"), "mode", "auto"),
        (lambda d: d["waypoints"].__setitem__(0, [1.0, 2.0]), "waypoints[0]", "at least 3"),
        (lambda d: d.update(kind="picnic"), "kind", "unknown or missing kind"),
    ],
)
def test_bad_input_names_file_and_key(tmp_path, edit, key, match):
    d = _base()
    edit(d)
    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump(d))
    with pytest.raises(ScenarioError, match=match) as info:
        load_scenario(p)
    assert info.value.key == key
    assert info.value.source == str(p)
    assert str(p) in str(info.value) and key in str(info.value)


def test_not_a_mapping_and_bad_yaml(tmp_path):
    p = tmp_path / "x.yaml"
    p.write_text("- 1\n- 2\n")
    with pytest.raises(ScenarioError, match="mapping"):
        load_scenario(p)
    p.write_text("a: [1, 2\n")
    with pytest.raises(ScenarioError, match="invalid YAML"):
        load_scenario(p)
    with pytest.raises(ScenarioError, match="cannot read"):
        load_scenario(tmp_path / "missing.yaml")


def test_kind_must_match_command():
    with pytest.raises(ScenarioError, match="needs kind 'sweep'") as info:
        parse_scenario(_base("crosscurrent"), kind="sweep")
    assert info.value.key == "kind"


def _apps():
    apps = [("cli_auv", app, [])]
    try:
        from hri_formal.cli import app as root

        apps.append(("hri", root, ["auv"]))
    except Exception:  # pragma: no cover - root CLI not available
        pass
    return apps


@pytest.mark.parametrize("name,cli,prefix", _apps())
def test_cli_bad_scenario_exits_2_without_traceback(tmp_path, name, cli, prefix):
    d = _base()
    d["control"]["q_xi"] = "lots"
    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump(d))
    res = CliRunner().invoke(cli, [*prefix, "crosscurrent", str(p), "--out", str(tmp_path / "o")])
    assert res.exit_code == 2
    text = res.output + (res.stderr if res.stderr_bytes is not None else "")
    assert "control.q_xi" in text and "Traceback" not in text
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("name,cli,prefix", _apps())
def test_cli_wrong_kind_and_help(tmp_path, name, cli, prefix):
    res = CliRunner().invoke(
        cli,
        [
            *prefix,
            "sweep",
            str(SCENARIO_DIR / "auv_figure8.yaml"),
            "--out",
            str(tmp_path),
        ],
    )
    assert res.exit_code == 2
    res = CliRunner().invoke(cli, [*prefix, "--help"])
    assert res.exit_code == 0
    for cmd in KINDS:
        assert cmd in res.output


def test_cli_figure8_short_run(tmp_path):
    d = _base("figure8")
    d["waypoints"] = d["waypoints"][:2]
    d["max_time_s"] = 200.0
    p = tmp_path / "f8.yaml"
    p.write_text(yaml.safe_dump(d))
    out = tmp_path / "out"
    res = CliRunner().invoke(app, ["figure8", str(p), "-o", str(out)])
    assert res.exit_code == 0, res.output
    m = json.loads((out / "metrics.json").read_text())
    assert m["waypoints_total"] == 2 and m["waypoints_reached"] == 2
    for f in ("path3d.png", "depth.png", "inputs.png", "cross_track.png", "plan.png"):
        assert (out / f).stat().st_size > 1000
    assert not (out / "utilization.png").exists()  # the operator is never engaged


def test_mode_option_is_validated(tmp_path):
    scn = str(SCENARIO_DIR / "auv_crosscurrent.yaml")
    res = CliRunner().invoke(app, ["crosscurrent", scn, "--mode", "psychic", "-o", str(tmp_path)])
    assert res.exit_code == 2
    res = CliRunner().invoke(app, ["crosscurrent", "--mode", "auto", "-o", str(tmp_path)])
    assert res.exit_code == 2  # the scenario is a required positional argument


def test_cli_mode_all_writes_the_comparison(tmp_path, design, riccati_dir):
    d = _base()
    d["max_time_s"] = 30.0
    p = tmp_path / "cc.yaml"
    p.write_text(yaml.safe_dump(d))
    out = tmp_path / "out"
    res = CliRunner().invoke(
        app,
        ["crosscurrent", str(p), "--mode", "all", "-o", str(out), "--cache-dir", str(riccati_dir)],
    )
    assert res.exit_code == 0, res.output
    data = json.loads((out / "comparison.json").read_text())
    assert set(data["modes"]) == {"auto", "manual", "collaborative"}
    assert (out / "comparison.png").stat().st_size > 10000
    for m in ("auto", "manual", "collaborative"):
        assert (out / m / "metrics.json").exists()


def test_scenario_dir_exists():
    assert Path(SCENARIO_DIR).is_dir()


def test_relative_vehicle_file_and_bad_vehicle_value(tmp_path):
    from hri_formal.auv.studies import run_figure8
    from hri_formal.auv.vehicle import DATA_FILE

    veh = tmp_path / "veh.yaml"
    veh.write_text(DATA_FILE.read_text().replace("mass: 30.48", "mass: heavy"))
    d = _base("figure8")
    d["vehicle_file"] = "veh.yaml"
    p = tmp_path / "f8.yaml"
    p.write_text(yaml.safe_dump(d))
    scn = load_scenario(p)
    assert scn.vehicle_file == str(tmp_path / "veh.yaml")
    with pytest.raises(ScenarioError, match="bad value") as info:
        run_figure8(scn)
    assert info.value.source == str(veh)


def test_auv_commands_share_the_conventions():
    from hri_formal.cli import app as hri

    runner = CliRunner()
    for cmd in ("crosscurrent", "sweep", "obstacles", "figure8", "epsilon-study", "calibrate"):
        res = runner.invoke(hri, ["auv", cmd, "--help"], env={"COLUMNS": "200"})
        text = res.output
        assert "-o, --out DIR" in text and "SCENARIO" in text, cmd
        assert "<" not in text and "{" not in text, (cmd, text)  # no placeholders
        if cmd != "figure8":
            assert "-q, --quiet" in text, cmd
        if cmd != "sweep":
            assert "--format [png|svg|pdf]" in text and "--figures / --no-figures" in text, cmd
