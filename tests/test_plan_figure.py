"""plan.png from plan.json alone: a legend for every mark, legible labels, loops as loops."""

import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest

from hri_formal.ltl import Lasso, holds, parse
from hri_formal.planning.report import cell_changes, team_plan_json
from hri_formal.planning.team import plan_scenario, robot_system
from hri_formal.scenario import scenario_from_dict
from hri_formal.viz.grid import plan_figure

# Two robots patrolling the same loop round an obstacle (so their paths share every cell),
# a region, a risky cell (a polygon covering part of [3, 0]) and a final goal.
PATROL = {
    "name": "patrol",
    "workspace": {
        "cols": 5,
        "rows": 4,
        "obstacles": [[2, 1], {"polygon": [[3.0, 0.0], [3.4, 0.0], [3.4, 0.4]]}],
        "regions": {"dock": [[0, 3], [1, 3]]},
    },
    "robots": [{"id": "r1", "start": [1, 1]}, {"id": "r2", "start": [1, 2]}],
    "spec": "G F x1y1 & G F x3y2",
}


@pytest.fixture(scope="module")
def doc():
    sc = scenario_from_dict(PATROL)
    doc = json.loads(json.dumps(team_plan_json(plan_scenario(sc, engine="ltl"))))
    for rid, entry in doc["robots"].items():  # the independent evaluator on each plan
        ts = robot_system(sc, rid)
        lasso = Lasso(tuple(ts.labels(tuple(c)) for c in entry["path"]), entry["loop_start"])
        assert holds(parse(entry["spec"]), lasso)
    return doc


@pytest.fixture(scope="module")
def fig(doc):
    f = plan_figure(doc)
    yield f
    plt.close(f)


def test_every_mark_has_a_legend_entry(fig, doc):
    (ax,) = fig.axes
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    for rid, entry in doc["robots"].items():
        assert f"{rid}: prefix {entry['prefix_moves']} + loop {entry['loop_moves']} moves" in labels
    for mark in ("start", "goal", "final goal", "path to the loop", "loop, repeated for ever",
                 "loop entry", "obstacle cell", "risky cell (partly free)",
                 "obstacle (true shape)", "region (named)"):
        assert mark in labels, mark
    fig.canvas.draw()
    assert ax.get_legend().get_window_extent().x0 >= ax.get_window_extent().x1  # beside the map


def test_loops_are_closed_and_shared_paths_drawn_apart(fig, doc):
    (ax,) = fig.axes
    loops = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
    assert len(loops) == 2
    for line in loops:
        xy = line.get_xydata()
        assert np.allclose(xy[0], xy[-1]) and len(xy) > 3  # back where the loop started
    # the same cells, drawn with an offset from each other
    a, b = (np.round(ln.get_xydata(), 6) for ln in loops)
    assert not np.allclose(a[: min(len(a), len(b))], b[: min(len(a), len(b))])
    arrows = [p for p in ax.patches if type(p).__name__ == "FancyArrowPatch"]
    changes = sum(cell_changes(e["path"], e["loop_start"]) for e in doc["robots"].values())
    assert len(arrows) >= changes


def test_cell_labels_are_legible_and_never_on_obstacles_or_markers(fig, doc):
    (ax,) = fig.axes
    texts = {t.get_text(): t for t in ax.texts}
    cells = [t for t in texts if t.startswith("x") and "y" in t]
    assert cells  # a 5 x 4 grid has room for them
    assert "x2y1" not in texts and "x3y0" not in texts  # obstacle and risky cells: hatched
    assert "x1y1" not in texts and "x1y2" not in texts  # the robots' starts
    assert texts["dock"].get_position()[1] > 3.0  # the region's name inside its row


def test_no_cell_labels_where_they_cannot_be_read():
    big = {
        "name": "big",
        "workspace": {"cols": 60, "rows": 60, "obstacles": [[2, 1]]},
        "robots": [{"id": "r1", "start": [0, 0]}],
        "goals": [[5, 5]],
    }
    sc = scenario_from_dict(big)
    doc = json.loads(json.dumps(team_plan_json(plan_scenario(sc, engine="shortest"))))
    fig = plan_figure(doc)
    try:
        assert not [t for t in fig.axes[0].texts if t.get_text().startswith("x")]
    finally:
        plt.close(fig)


def test_a_robot_without_plan_is_marked(tmp_path):
    walled = {
        "name": "walled",
        "workspace": {"cols": 4, "rows": 4, "obstacles": [[2, 3], [3, 2], [2, 2]]},
        "robots": [{"id": "r1", "start": [0, 0]}],
        "goals": [[3, 3]],
    }
    doc = json.loads(json.dumps(team_plan_json(plan_scenario(scenario_from_dict(walled)))))
    fig = plan_figure(doc)
    try:
        labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
        assert "r1: no plan" in labels and "!" in [t.get_text() for t in fig.axes[0].texts]
    finally:
        plt.close(fig)
