"""Calibration of the manual mode's costs: the Pareto front, the rule, the command."""

import json

import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st
from typer.testing import CliRunner

from hri_formal.auv.calibrate import CalibrationPoint, CalibrationRule, choose, pareto_front
from hri_formal.auv.scenario import SCENARIO_DIR
from hri_formal.cli.auv import app
from hri_formal.errors import ScenarioError


def _dominates(a, b):
    return a[0] <= b[0] and a[1] <= b[1] and (a[0] < b[0] or a[1] < b[1])


objectives = st.lists(
    st.tuples(st.sampled_from([0.0, 0.1, 0.25, 0.5, 1.0]), st.floats(0.0, 10.0)),
    min_size=1,
    max_size=12,
)


@given(objectives)
def test_front_is_exactly_the_non_dominated_points(pts):
    front = pareto_front([p[0] for p in pts], [p[1] for p in pts])
    assert front  # a finite set always has a non-dominated point
    for i in front:
        assert not any(_dominates(pts[j], pts[i]) for j in range(len(pts)) if j != i)
    for i in set(range(len(pts))) - set(front):
        assert any(_dominates(pts[j], pts[i]) for j in front)
    assert [pts[i][0] for i in front] == sorted(pts[i][0] for i in front)


def _point(share, dev, reached=8):
    return CalibrationPoint(1.0, 0.1, share, dev, 0.2, reached, 8, 2, 1.0, 3, False)


def test_rule_picks_the_least_operator_share_within_the_bound():
    pts = [_point(0.1, 4.0), _point(0.2, 2.4), _point(0.4, 2.1), _point(1.0, 2.0)]
    front = pareto_front([p.operator_share for p in pts], [p.deviation_m for p in pts])
    assert front == [0, 1, 2, 3]
    assert choose(pts, front, 2.0, CalibrationRule(0.25)) == (1, True)  # bound 2.5 m
    assert choose(pts, front, 2.0, CalibrationRule(0.1)) == (2, True)  # bound 2.2 m
    assert choose(pts, front, 2.0, CalibrationRule(2.0)) == (0, True)  # bound 6 m
    # nothing within the bound: the front's smallest deviation, and it says so
    assert choose(pts, front, 1.0, CalibrationRule(0.25)) == (3, False)
    assert choose(pts, [], 2.0, CalibrationRule()) == (None, False)
    with pytest.raises(ScenarioError, match="tolerance"):
        CalibrationRule(-0.1)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """A two-waypoint route through a narrow band, a short Riccati horizon, a 2 x 2 grid."""
    d = yaml.safe_load((SCENARIO_DIR / "auv_crosscurrent.yaml").read_text())
    d["waypoints"] = [[-300.0, 90.0, 5.0], [-250.0, 170.0, 5.0]]
    d["current"] = {"center_x_m": -285.0, "width_m": 40.0, "velocity_mps": [0.0, 0.3, 0.0]}
    d["max_time_s"] = 150.0
    d["control"]["max_riccati_steps"] = 3
    root = tmp_path_factory.mktemp("calibrate")
    (root / "tiny.yaml").write_text(yaml.safe_dump(d))
    out = root / "out"
    args = ["calibrate", str(root / "tiny.yaml"), "-o", str(out), "--workers", "1", "-q"]
    args += ["-g", "0", "-g", "1000", "-w", "0", "-w", "30", "--tolerance", "0.5"]
    res = CliRunner().invoke(app, args)
    return res, out


def test_calibrate_writes_the_front_and_follows_its_rule(tiny):
    res, out = tiny
    assert res.exit_code == 0, res.output
    assert {p.name for p in out.iterdir()} == {
        "calibration.json",
        "calibration.csv",
        "calibration.png",
    }
    assert (out / "calibration.png").stat().st_size > 20000
    doc = json.loads((out / "calibration.json").read_text())
    pts = doc["points"]
    assert len(pts) == 4
    assert [(p["gamma_weight"], p["engagement_weight"]) for p in pts] == [
        (0.0, 0.0),
        (0.0, 30.0),
        (1000.0, 0.0),
        (1000.0, 30.0),
    ]
    assert all(0.0 <= p["operator_share"] <= 1.0 for p in pts)
    # the weights matter: free operator time is used more than costly operator time
    assert pts[0]["operator_share"] > pts[3]["operator_share"]
    # the front: the finished runs that no other finished run dominates
    done = [i for i, p in enumerate(pts) if p["finished"]]
    obj = {i: (pts[i]["operator_share"], pts[i]["deviation_m"]) for i in done}
    assert doc["front"] and set(doc["front"]) <= set(done)
    for i in done:
        beaten = any(_dominates(obj[j], obj[i]) for j in done if j != i)
        assert beaten == (i not in doc["front"])
    # the choice, recomputed from the rule over every finished run
    bound = 1.5 * doc["references"]["manual"]["deviation_m"]
    ok = [i for i in done if obj[i][1] <= bound]
    assert doc["chosen_meets_target"] == bool(ok)
    best = min(ok, key=lambda i: obj[i]) if ok else min(doc["front"], key=lambda i: obj[i][1])
    assert doc["chosen"] == pts[best]
    assert "1.5 x the manual mode's" in doc["rule"] and doc["rule"] in res.output
    assert doc["thesis"]["sweep_operator_share_mean"] == 0.57
    assert doc["references"]["manual"]["operator_share"] == 1.0
    assert doc["references"]["auto"]["operator_share"] == 0.0
    rows = (out / "calibration.csv").read_text().strip().splitlines()
    assert len(rows) == 5 and rows[0].endswith("on_front,chosen")


@pytest.mark.parametrize(
    "args,match",
    [
        (["-g", "-1"], "at least 0"),
        (["-w", "nan"], "not a finite number"),
        (["-g", "3", "-g", "3"], "repeated value"),
    ],
)
def test_calibrate_bad_weights(tmp_path, args, match):
    out = tmp_path / "out"
    res = CliRunner().invoke(
        app,
        ["calibrate", str(SCENARIO_DIR / "auv_crosscurrent.yaml"), "-o", str(out), *args],
        env={"COLUMNS": "200"},
    )
    assert res.exit_code == 2
    assert match in res.output
    assert not out.exists()
