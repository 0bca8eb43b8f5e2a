"""No change of mission behaviour: run.json as recorded before the mission engine's split.

See ``tests/data/golden_runs/README.md``. Each case runs the mission and compares its
``run.json`` text with the recorded one byte for byte, leaving out the fields added since.
"""

import gzip
import json
import os
from pathlib import Path

import pytest
from _support import SCENARIOS

from hri_formal.cli.common import dumps_json
from hri_formal.mission import check_log, run_json, run_mission
from hri_formal.scenario import load_scenario, scenario_from_dict
from hri_formal.scenario.movingai import scenario_data

DATA = Path(__file__).resolve().parent / "data"
GOLDEN = DATA / "golden_runs"
CASES = json.loads((GOLDEN / "cases.json").read_text())
ADDED = ("operator_log", "obstacles", "scenario_data")  # run.json fields added since
ADDED_TO_EVENTS = {  # event fields added since
    "replan": ("plan",),
    "supervisor": ("plans",),
    "assignment_rejected": ("attempt",),
}
ADDED_TO_RESULT = ("tasks",)  # result fields added since (issue 13: per-conjunct task verdicts)
SLOW = {name for name, case in CASES.items() if "movingai" in case}


def case_scenario(name):
    case = CASES[name]
    if "scenario" in case:
        return load_scenario(SCENARIOS / case["scenario"])
    if "data" in case:
        return scenario_from_dict(case["data"], name)
    map_name, scen_name, agents = case["movingai"]
    data = scenario_data(DATA / "movingai" / map_name, DATA / "movingai" / scen_name, agents)
    return scenario_from_dict(dict(data, **case.get("override", {})), name)


def recorded_text(doc):
    """The run.json text without the fields added since the recording."""
    events = [
        {k: v for k, v in e.items() if k not in ADDED_TO_EVENTS.get(e["type"], ())}
        for e in doc["events"]
    ]
    kept = {k: (events if k == "events" else v) for k, v in doc.items() if k not in ADDED}
    kept["result"] = {k: v for k, v in doc["result"].items() if k not in ADDED_TO_RESULT}
    return dumps_json(kept) + "\n"


@pytest.mark.parametrize(
    "name", [pytest.param(n, marks=pytest.mark.slow) if n in SLOW else n for n in CASES]
)
def test_run_json_as_recorded(name):
    log = run_mission(case_scenario(name))
    doc = run_json(log, check_log(log))
    assert set(ADDED) <= set(doc)  # the new fields are there
    assert set(ADDED_TO_RESULT) <= set(doc["result"])
    for e in doc["events"]:
        assert set(ADDED_TO_EVENTS.get(e["type"], ())) <= set(e) or e.get("outcome") == "no_plan"
    text = recorded_text(doc)
    path = GOLDEN / f"{name}.json.gz"
    if os.environ.get("HRI_UPDATE_GOLDEN"):
        path.write_bytes(gzip.compress(text.encode(), compresslevel=9, mtime=0))
    expected = gzip.decompress(path.read_bytes()).decode()
    if text != expected:  # show the first differing line, not two 500 kB strings
        got, want = text.splitlines(), expected.splitlines()
        k = next(
            (i for i, (a, b) in enumerate(zip(got, want, strict=False)) if a != b),
            min(len(got), len(want)),
        )
        pytest.fail(
            f"{name}: run.json differs from the recording at line {k + 1}:\n"
            f"  recorded: {want[k] if k < len(want) else '<end>'}\n"
            f"  now:      {got[k] if k < len(got) else '<end>'}"
        )
