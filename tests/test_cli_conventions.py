"""One command-line convention everywhere, start-up, progress and redrawing figures."""

import json
import re
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from _support import ROOT, SCENARIOS
from PIL import Image
from typer.testing import CliRunner

import hri_formal
from hri_formal.cli import app
from hri_formal.cli.common import OUT_HELP, Engine
from hri_formal.planning.engines import ENGINES

runner = CliRunner()
COMMANDS = ["plan", "smv", "verify", "run", "import-movingai", "figures", "report", "schema"]


def hri(*args):
    return runner.invoke(app, [str(a) for a in args])


def help_of(*cmd):
    res = hri(*cmd, "--help")
    assert res.exit_code == 0, res.output
    return res.output


def test_version():
    res = hri("--version")
    assert res.exit_code == 0 and res.output.strip() == f"hri-formal {hri_formal.__version__}"
    from importlib.metadata import version

    assert version("hri-formal") == hri_formal.__version__


@pytest.mark.parametrize("cmd", COMMANDS)
def test_help_has_no_placeholders_or_broken_lines(cmd):
    text = help_of(cmd)
    # no typer placeholders: {SCENARIO}, <bool>, <path>, <int> (a JSON example may use braces)
    assert not re.search(r"\{[A-Za-z_]+\}|<[a-z ]+>", text), text
    body = text.split("Arguments:")[0].split("Options:")[0]
    # paragraphs are wrapped by the formatter: no line of the description ends mid-sentence
    # on a hard break from the docstring (those would leave a line much shorter than the width)
    lines = [ln for ln in body.splitlines()[2:] if ln.strip()]
    paragraphs = re.split(r"\n\s*\n", body)
    for para in paragraphs[1:]:
        rows = [r for r in para.splitlines() if r.strip()]
        for row in rows[:-1]:
            assert len(row) > 60, (cmd, row)
    assert lines


def test_writing_commands_share_out_quiet_and_drawing_commands_format():
    for cmd in ("plan", "run", "verify"):
        text = " ".join(help_of(cmd).split())
        assert "-o, --out DIR" in text and " ".join(OUT_HELP.split()) in text, cmd
        assert "-q, --quiet" in text, cmd
    for cmd in ("plan", "run", "figures"):
        assert "--format [png|svg|pdf]" in help_of(cmd), cmd
    for cmd in ("plan", "run"):
        assert "--figures / --no-figures" in help_of(cmd), cmd
    assert "-q, --quiet" in help_of("import-movingai")
    for cmd in ("plan", "run", "verify"):
        assert "--timeout SECONDS" in help_of(cmd), cmd


def test_engine_choices_follow_the_planning_module():
    assert tuple(e.value for e in Engine) == ENGINES
    text = help_of("plan")
    assert f"--engine [{'|'.join(ENGINES)}]" in text
    res = hri("plan", SCENARIOS / "demo.yaml", "-o", "/tmp/never", "--engine", "magic")
    assert res.exit_code == 2 and "magic" in res.output


def test_help_imports_no_heavy_library():
    code = (
        "import sys; import hri_formal.cli; "
        "print(sorted(m for m in ('numpy', 'networkx', 'shapely', 'matplotlib', 'pynusmv', "
        "'scipy', 'cvxpy', 'yaml', 'hri_formal.checker.nusmv') if m in sys.modules))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"


def test_the_cli_timeout_default_is_the_checkers():
    from hri_formal.checker.nusmv import DEFAULT_TIMEOUT
    from hri_formal.cli.common import COMMAND_TIMEOUT

    assert COMMAND_TIMEOUT == DEFAULT_TIMEOUT


PATROL = (
    "name: patrol\nworkspace: {cols: 4, rows: 3, obstacles: [[1, 1]]}\n"
    "robots: [{id: r1, start: [0, 0]}]\nspec: 'G F x3y2 & G F x0y2'\n"
)


def test_plan_reports_prefix_and_loop_moves(tmp_path):
    sc = tmp_path / "patrol.yaml"
    sc.write_text(PATROL)
    res = hri("plan", sc, "-o", tmp_path / "o", "--engine", "ltl", "--no-figures")
    assert res.exit_code == 0, res.output
    entry = json.loads((tmp_path / "o" / "plan.json").read_text())["robots"]["r1"]
    path, k = [tuple(c) for c in entry["path"]], entry["loop_start"]
    loop = len(path) - k  # the loop's moves, the one back to its first state included
    assert entry["moves"] == entry["prefix_moves"] == k
    assert entry["loop_moves"] == loop and loop >= 6  # round the obstacle and back
    assert entry["cost"] == k + loop
    assert f"r1: prefix {k} + loop {loop} moves, cost {k + loop} (ltl" in res.output


def test_plan_that_stays_put_reports_plain_moves(tmp_path):
    res = hri("plan", SCENARIOS / "fig44.yaml", "-o", tmp_path, "--no-figures")
    entry = json.loads((tmp_path / "plan.json").read_text())["robots"]["r1"]
    # the loop is the one stay in the last cell
    assert entry["loop_moves"] == 1 and entry["path"][-1] == entry["path"][entry["loop_start"]]
    assert "r1: 10 moves, cost 11 (shortest" in res.output


def test_format_option(tmp_path):
    res = hri("plan", SCENARIOS / "fig44.yaml", "-o", tmp_path, "-q", "--format", "svg")
    assert res.exit_code == 0
    assert (tmp_path / "plan.svg").read_text().lstrip().startswith("<?xml")
    assert not (tmp_path / "plan.png").exists()
    res = hri("figures", tmp_path, "-q", "--format", "pdf")
    assert res.exit_code == 0 and (tmp_path / "plan.pdf").read_bytes().startswith(b"%PDF")


def test_figures_redraws_from_the_outputs_alone(tmp_path):
    sc = tmp_path / "fig44.yaml"
    sc.write_text((SCENARIOS / "fig44.yaml").read_text())
    out = tmp_path / "o"
    assert hri("plan", sc, "-o", out, "-q").exit_code == 0
    first = np.asarray(Image.open(out / "plan.png"))
    (out / "plan.png").unlink()
    sc.unlink()  # the scenario is gone: plan.json must be enough
    res = hri("figures", tmp_path, "-q")  # the parent folder: finds o/
    assert res.exit_code == 0, res.output
    assert np.array_equal(np.asarray(Image.open(out / "plan.png")), first)


def test_figures_of_a_folder_without_outputs(tmp_path):
    res = hri("figures", tmp_path)
    assert res.exit_code == 2 and "no plan.json or run.json" in res.output
    res = hri("figures", tmp_path / "missing")
    assert res.exit_code == 2 and "not a folder" in res.output


@pytest.mark.invalid_outputs
def test_figures_of_an_old_run_json_says_what_is_missing(tmp_path):
    (tmp_path / "run.json").write_text(json.dumps({"scenario": "old", "robots": {}}))
    res = hri("figures", tmp_path)
    assert res.exit_code == 2
    assert f"{tmp_path / 'run.json'}: scenario_data: missing key" in res.output
    assert "Traceback" not in res.output


def test_progress_bar_and_quiet(tmp_path):
    res = hri("run", SCENARIOS / "crossing.yaml", "-o", tmp_path / "a", "--no-figures")
    assert res.exit_code == 0
    assert re.search(r"crossing: 0/0 goals, step .* 70/70 .*eta", res.output), res.output
    res = hri("run", SCENARIOS / "crossing.yaml", "-o", tmp_path / "b", "--no-figures", "-q")
    assert res.exit_code == 0 and res.output == ""
    a = (tmp_path / "a" / "run.json").read_text()
    assert a == (tmp_path / "b" / "run.json").read_text()


def test_readme_import_movingai_example_works_from_the_repository(tmp_path, monkeypatch):
    readme = (ROOT / "README.md").read_text()
    block = re.search(r"```sh\n(hri import-movingai .*?)\n```", readme, re.S)
    assert block, "the README has an import-movingai example"
    command = block.group(1).replace("\\\n", " ").splitlines()[0]
    args = shlex.split(command)[1:]
    out = args[args.index("--out") + 1]
    args[args.index("--out") + 1] = str(tmp_path / out)
    for path in args[1:3]:  # files shipped in the repository, not outside it
        assert (ROOT / path).resolve().is_relative_to(ROOT) and (ROOT / path).is_file(), path
    monkeypatch.chdir(ROOT)  # the example's paths are relative to a fresh clone
    res = hri(*args)
    assert res.exit_code == 0, res.output
    from hri_formal.scenario import load_scenario

    sc = load_scenario(tmp_path / out)
    assert len(sc.robots) == int(args[args.index("--agents") + 1])


def test_import_movingai_reports_progress_within_a_map(tmp_path):
    from hri_formal.scenario.movingai import scenario_data

    data_dir = Path(__file__).resolve().parent / "data" / "movingai"
    calls = []
    scenario_data(
        data_dir / "random-32-32-10.map",
        data_dir / "random-32-32-10-random-1.scen",
        5,
        progress=lambda what, done, total: calls.append((what, done, total)),
    )
    rows = [(d, t) for w, d, t in calls if w == "map rows"]
    assert rows[-1] == (32, 32) and [d for d, _ in rows] == sorted({d for d, _ in rows})
    assert [c for c in calls if c[0] == "agents"][-1] == ("agents", 5, 5)
    lines = [c for c in calls if c[0] == "scenario lines"]
    assert lines and lines[-1][1] == lines[-1][2] and len(lines) <= 2 * 100 + 1
    # through the command: the bar unless --quiet, which prints nothing at all
    args = [
        "import-movingai",
        str(data_dir / "random-32-32-10.map"),
        str(data_dir / "random-32-32-10-random-1.scen"),
        "-k",
        "5",
    ]
    loud = hri(*args, "-o", tmp_path / "a.yaml")
    assert loud.exit_code == 0 and "wrote" in loud.output
    quiet = hri(*args, "-o", tmp_path / "b.yaml", "--quiet")
    assert quiet.exit_code == 0 and quiet.output == ""
    assert (tmp_path / "a.yaml").read_text() == (tmp_path / "b.yaml").read_text()
