"""Run failures as sentences: which robot, which conjunct, at which step."""

import copy
import json

import pytest
from _support import SCENARIOS
from typer.testing import CliRunner

from hri_formal.cli import app
from hri_formal.mission import run_mission
from hri_formal.mission.explain import failure_sentences
from hri_formal.mission.report import check_log, run_json
from hri_formal.scenario import load_scenario, scenario_from_dict


@pytest.fixture(scope="module")
def crossing():
    """r1 east along row 3 (decision step k at [k, 3]), r2 north along column 3, waiting once."""
    log = run_mission(load_scenario(SCENARIOS / "crossing.yaml"))
    doc = json.loads(json.dumps(run_json(log, check_log(log))))
    assert doc["result"]["spec_satisfied"]
    return doc


def failing(doc, **result):
    doc = copy.deepcopy(doc)
    doc["result"] = {**doc["result"], "spec_satisfied": False, **result}
    return doc


def scenario(doc, **changes):
    data = copy.deepcopy(doc["scenario_data"])
    for key, value in changes.items():
        if key == "obstacles":
            data["workspace"]["obstacles"] = value
        else:
            data[key] = value
    return scenario_from_dict(data)


def test_a_run_that_passed_has_nothing_to_explain(crossing):
    assert failure_sentences(crossing, scenario(crossing)) == []


def test_entering_an_obstacle_names_robot_cell_and_step(crossing):
    sc = scenario(crossing, obstacles=[[5, 3]])
    assert failure_sentences(failing(crossing), sc) == [
        "r1 entered cell [5, 3], blocked by an obstacle, at decision step 5 (simulation step 50),"
        " breaking G !(obstacle & !risky)"
    ]


def test_a_broken_spec_conjunct_is_named_with_its_first_failing_step(crossing):
    sc = scenario(crossing, spec="G !x4y3 & F x0y0")
    sentences = failure_sentences(failing(crossing), sc)
    assert sentences[0] == (
        "r1 breaks the conjunct G !x4y3 of the scenario's spec at decision step 4 "
        "(simulation step 40, cell [4, 3])"
    )
    assert "r1 breaks the conjunct F x0y0 of the scenario's spec: x0y0 never holds" in sentences[1]
    assert any(s.startswith("r2 breaks the conjunct F x0y0") for s in sentences)


def test_missing_goals_name_the_robot(crossing):
    doc = failing(crossing, all_goals_reached=False, missing_goals=[[3, 6]])
    assert failure_sentences(doc, scenario(crossing)) == [
        "r2 did not end at its final goal [3, 6]"
    ]


def test_shared_cell_and_too_close(crossing):
    doc = failing(crossing, collisions=2)
    cells = doc["robots"]["r2"]["cells"]
    row = next(i for i, c in enumerate(cells) if c[0] == 30)
    cells[row] = [30, 3, 3]  # r1 is in [3, 3] at decision step 3
    doc["robots"]["r2"]["trajectory"][35] = list(doc["robots"]["r1"]["trajectory"][35])
    sentences = failure_sentences(doc, scenario(crossing))
    assert "r1 and r2 were both in cell [3, 3] at decision step 3 (simulation step 30)" in sentences
    assert any(
        s.startswith("r1 and r2 came within 0.00 m of each other") and "simulation step 35" in s
        for s in sentences
    )


def test_touching_an_obstacle(crossing):
    sc = scenario(crossing, obstacles=[{"polygon": [[6.0, 6.0], [7.0, 6.0], [7.0, 7.0]]}])
    doc = failing(crossing, obstacle_contacts=1)
    doc["robots"]["r1"]["trajectory"][12] = [1.2, 6.8, 6.5]
    (sentence,) = failure_sentences(doc, sc)
    assert sentence == "r1 touched an obstacle at (6.80, 6.50) m at simulation step 12"


def test_hri_run_prints_what_failed(tmp_path):
    short = tmp_path / "short.yaml"
    text = (SCENARIOS / "crossing.yaml").read_text().replace("max_steps: 400", "max_steps: 20")
    short.write_text(text)
    args = ["run", str(short), "-o", str(tmp_path / "o"), "-q", "--no-figures"]
    res = CliRunner().invoke(app, args)
    # a run stopped by max_steps leaves its final goals (F G) undecided: exit 3, said so
    assert res.exit_code == 3
    assert "stopped by max_steps" in res.output
    assert "F G" in res.output
    assert "{" not in res.output  # sentences, not a Python dict


# -- events as sentences: one wording for the captions, the console feed and the report -------


def test_the_three_renderings_of_events_say_the_same(tmp_path):
    from hri_formal.console.view import event_text
    from hri_formal.mission.explain import event_sentence
    from hri_formal.viz.mission import _caption, as_record
    from hri_formal.viz.report import write_report

    log = run_mission(load_scenario(SCENARIOS / "gap_fault.yaml"))
    doc = json.loads(json.dumps(run_json(log, check_log(log))))
    rec = as_record(doc)
    kinds = {e["type"] for e in doc["events"]}
    assert {"human_plan_start", "human_plan_release", "fault", "reassignment"} <= kinds
    for e in doc["events"]:
        assert event_text(e) == _caption(rec, e) == event_sentence(e)
    (tmp_path / "run.json").write_text(json.dumps(doc))
    write_report(tmp_path)
    page = (tmp_path / "report.html").read_text()
    release = next(e for e in doc["events"] if e["type"] == "human_plan_release")
    assert event_sentence(release).replace("'", "&#39;") in page


@pytest.mark.parametrize(
    ("event", "text"),
    [
        ({"type": "human_plan_release", "robot": "r1", "distance": 0.04},
         "r1 drops the operator's path near an obstacle (0.04 m)"),
        ({"type": "human_plan_release", "robot": "r1", "reason": "blocked", "others": ["r2", "r3"]},
         "r1 gives the operator's path up, blocked by r2 and r3"),
        ({"type": "give_way", "robot": "r2", "to": "r1", "cell": [3, 5], "reason": "wait_bound"},
         "r2 gives way to r1, moving aside to [3, 5]"),
        ({"type": "replan", "robot": "r1", "reason": "new goals", "moves": 7},
         "r1 replans (new goals): 7 moves"),
        ({"type": "wait", "robot": "r3"}, "r3 waits for another robot (conflict)"),
        ({"type": "reassignment", "robot": None, "reason": "fault of r2"},
         "goals re-assigned (fault of r2)"),
        ({"type": "something_new", "robot": "r1"}, "r1: something new"),
    ],
)
def test_event_sentences(event, text):
    from hri_formal.mission.explain import event_sentence

    assert event_sentence(event) == text
