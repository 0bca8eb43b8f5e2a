import copy

import pytest
import yaml
from _support import SCENARIOS

from hri_formal.errors import ScenarioError
from hri_formal.ltl import parse
from hri_formal.scenario import load_scenario, scenario_from_dict

BASE = {
    "name": "t",
    "workspace": {
        "cols": 6,
        "rows": 5,
        "obstacles": [[3, 4], {"polygon": [[2.2, 1.1], [2.8, 1.1], [2.8, 1.9]]}],
        "regions": {"dock": [[0, 4], [1, 4]]},
    },
    "robots": [{"id": "r1", "start": [0, 0], "goals": [[5, 4]]}, {"id": "r2", "start": [5, 0]}],
    "goals": [[1, 2], "dock"],
    "spec": "G !x4y4",
}


def with_change(path, value):
    data = copy.deepcopy(BASE)
    node = data
    for key in path[:-1]:
        node = node[key]
    if value is DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return data


DELETE = object()


def test_valid_scenario():
    sc = scenario_from_dict(BASE, "t.yaml")
    assert sc.workspace.obstacles == {(3, 4), (2, 1)}
    assert (2, 1) in sc.workspace.risky
    assert [g.prop for g in sc.goals] == ["x1y2", "dock"]
    assert sc.robots[0].goals[0].cell == (5, 4)
    assert sc.spec == parse("G !x4y4")
    assert sc.workspace.cell_size == 1.0


@pytest.mark.parametrize(
    "path, value, key, fragment",
    [
        (("colour",), "red", "colour", "unknown key"),
        (("workspace", "colums"), 3, "workspace.colums", "unknown key"),
        (("robots", 0, "speed"), 3, "robots[0].speed", "unknown key"),
        (("workspace", "cols"), "six", "workspace.cols", "integer"),
        (("workspace", "cols"), 0, "workspace.cols", "greater than or equal to 1"),
        (("workspace", "cell_size"), -1.0, "workspace.cell_size", "greater than 0"),
        (("workspace", "connectivity"), 6, "workspace.connectivity", "must be 4 or 8"),
        (("robots", 0, "start"), [6, 0], "robots[0].start", "off the 6 x 5 grid"),
        (("robots", 0, "start"), [0, -1], "robots[0].start", "off the 6 x 5 grid"),
        (("robots", 0, "start"), [3, 4], "robots[0].start", "inside an obstacle"),
        (("robots", 0, "start"), [2, 1], "robots[0].start", "inside an obstacle"),
        (("robots", 1, "start"), [0, 0], "robots[1].start", "also robot 'r1'"),
        (("robots", 1, "id"), "r1", "robots[1].id", "duplicate robot id"),
        (("robots", 0, "start"), [1], "robots[0].start", "at least 2"),
        (("robots", 0, "goals"), [[3, 4]], "robots[0].goals[0]", "inside an obstacle"),
        (("goals",), [[9, 9]], "goals[0]", "off the"),
        (("goals",), ["harbour"], "goals[0]", "unknown region 'harbour'"),
        (("spec",), "F (x1y1 &", "spec", "LTL syntax error at line 1, column 10"),
        (("spec",), "F x9y9", "spec", "unknown proposition(s) x9y9"),
        (("robots",), [], "robots", "at least 1"),
        (("workspace",), DELETE, "workspace", "required key is missing"),
        (
            ("workspace", "obstacles"),
            [{"polygon": [[0, 0], [1, 1], [0, 0]]}],
            "workspace.obstacles[0].polygon",
            "not a valid",
        ),
        (
            ("workspace", "obstacles"),
            [{"polygon": [[10, 10], [11, 10], [11, 11]]}],
            "workspace.obstacles[0]",
            "outside the workspace",
        ),
        (("workspace", "regions"), {"obstacle": [[0, 0]]}, "workspace.regions.obstacle", "clashes"),
        (("assignment",), {"r3": [[1, 2]]}, "assignment.r3", "no robot 'r3'"),
        (("assignment",), {"r1": [[4, 4]]}, "assignment.r1[0]", "not a team goal"),
    ],
)
def test_bad_values_name_file_key_and_value(path, value, key, fragment):
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(with_change(path, value), "bad.yaml")
    err = info.value
    assert err.source == "bad.yaml"
    assert err.key == key, str(err)
    assert fragment in str(err)
    assert str(err).startswith(f"bad.yaml: {key}: ")


def test_files(tmp_path):
    missing = tmp_path / "nope.yaml"
    with pytest.raises(ScenarioError, match="cannot read the file"):
        load_scenario(missing)
    broken = tmp_path / "broken.yaml"
    broken.write_text("name: x\nworkspace: [1, 2\n")
    with pytest.raises(ScenarioError, match=r"broken.yaml: invalid YAML: line \d+, column \d+"):
        load_scenario(broken)
    listy = tmp_path / "list.yaml"
    listy.write_text("- 1\n- 2\n")
    with pytest.raises(ScenarioError, match="a scenario is a mapping"):
        load_scenario(listy)
    good = tmp_path / "good.yaml"
    good.write_text(yaml.safe_dump(BASE))
    assert load_scenario(good).source == str(good)


@pytest.mark.parametrize("path", sorted(SCENARIOS.glob("*.yaml")), ids=lambda p: p.name)
def test_shipped_scenarios_load(path):
    if path.name.startswith("auv_"):
        pytest.skip("AUV scenarios have their own loader")
    sc = load_scenario(path)
    assert sc.robots
