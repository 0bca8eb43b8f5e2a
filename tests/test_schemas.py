"""Published JSON Schemas of the outputs (``hri schema``), and that they catch bad outputs."""

import json

import jsonschema
import pytest
from _support import SCENARIOS, validate_outputs
from typer.testing import CliRunner

from hri_formal.cli import app
from hri_formal.schemas import schema_of

runner = CliRunner()


@pytest.mark.parametrize("kind", ["plan", "run", "verify", "metrics", "timeseries"])
def test_hri_schema_prints_a_valid_json_schema(kind):
    res = runner.invoke(app, ["schema", kind])
    assert res.exit_code == 0
    schema = json.loads(res.output)
    jsonschema.Draft202012Validator.check_schema(schema)
    assert schema == schema_of(kind) and schema["title"] == f"{kind}.json"


def test_unknown_schema_is_an_input_error():
    res = runner.invoke(app, ["schema", "nothing"])
    assert res.exit_code == 2 and "nothing" in res.output


@pytest.mark.invalid_outputs
def test_schemas_reject_what_is_wrong(tmp_path):
    out = tmp_path / "o"
    assert runner.invoke(app, ["plan", str(SCENARIOS / "fig44.yaml"), "-o", str(out), "-q",
                               "--no-figures"]).exit_code == 0
    assert validate_outputs(tmp_path) == 1
    doc = json.loads((out / "plan.json").read_text())
    validator = jsonschema.Draft202012Validator(schema_of("plan"))
    for broken in (
        {**doc, "status": "maybe"},
        {**doc, "extra_key": 1},
        {**doc, "robots": {"r1": {**doc["robots"]["r1"], "loop_moves": -1}}},
        {**doc, "robots": {"r1": {**doc["robots"]["r1"], "path": [[0, 0, 0]]}}},
        {k: v for k, v in doc.items() if k != "scenario_data"},
    ):
        assert not validator.is_valid(broken)
    (out / "plan.json").write_text(json.dumps({**doc, "status": "maybe"}))
    with pytest.raises(AssertionError, match="does not match the plan schema"):
        validate_outputs(tmp_path)


def test_run_and_verify_outputs_match(tmp_path):
    res = runner.invoke(app, ["run", str(SCENARIOS / "gap_fault.yaml"), "-o", str(tmp_path / "r"),
                              "-q", "--no-figures"])
    assert res.exit_code == 0
    res = runner.invoke(app, ["verify", str(SCENARIOS / "fig43_dropped_goal.yaml"), "-o",
                              str(tmp_path / "v"), "-q"])
    assert res.exit_code == 1
    assert validate_outputs(tmp_path) == 2
    run = json.loads((tmp_path / "r" / "run.json").read_text())
    validator = jsonschema.Draft202012Validator(schema_of("run"))
    bad_event = {**run, "events": [{"type": "fault"}]}  # no step
    bad_mode = {**run, "robots": {"r1": {**run["robots"]["r1"], "modes": [[0, "flying"]]}}}
    assert not validator.is_valid(bad_event) and not validator.is_valid(bad_mode)
