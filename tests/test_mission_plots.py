"""Mission figures: obstacles the team has detected are drawn apart from those it has not."""

import dataclasses

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest

from hri_formal.mission import run_mission
from hri_formal.mission.sensing import obstacles_of
from hri_formal.scenario import scenario_from_dict
from hri_formal.viz.mission import (
    LABEL_DETECTED,
    LABEL_KNOWN,
    LABEL_NEVER,
    LABEL_NOT_YET,
    animation_frames,
    detection_steps,
    obstacle_view,
    paths_figure,
    snapshots_figure,
)

# One robot drives along row 0 from [7, 0] to [0, 0] with a 1.2 m sensor. Obstacles, in
# obstacles_of order: 0 [0, 4] (never within range), 1 [2, 1] (sensed on the way), 2 [7, 1]
# (sensed at the start), 3 and 4 two polygons with a 0.4 m gap in cell [5, 1], which both
# cover. 4 is sensed at the start and its event names cell [5, 1]; 3 only later: a rule
# "any cell of the obstacle named by an event" would wrongly mark 3 at the start.
OVERLAP = {
    "name": "overlap",
    "workspace": {
        "cols": 8,
        "rows": 5,
        "obstacles": [
            [7, 1],
            [2, 1],
            [0, 4],
            {"polygon": [[4.0, 1.1], [5.3, 1.1], [5.3, 1.9], [4.0, 1.9]]},
            {"polygon": [[5.7, 1.1], [7.0, 1.1], [7.0, 1.9], [5.7, 1.9]]},
        ],
    },
    "robots": [
        {
            "id": "r1",
            "start": [7, 0],
            "sensor_range": 1.2,
            "comm_range": 3.0,
            "final_goals": [[0, 0]],
        }
    ],
}
NEVER, ON_THE_WAY, AT_START, POLY_LATE, POLY_EARLY = range(5)


@pytest.fixture(scope="module")
def log():
    return run_mission(scenario_from_dict(OVERLAP))


@pytest.fixture(scope="module")
def known_log():
    return run_mission(
        scenario_from_dict({**OVERLAP, "name": "overlap_known", "obstacles_known": True})
    )


def indices(obstacles):
    return {o.index for o in obstacles}


def styled(ax):
    """Number of shapes in each obstacle style drawn on ``ax``."""
    return {c.get_gid(): len(c.get_paths()) for c in ax.collections if c.get_gid()}


def legend_labels(legend):
    return [t.get_text() for t in legend.get_texts()]


def test_detection_steps_follow_the_events(log):
    truth = obstacles_of(log.scenario.workspace)
    events = [e for e in log.events if e["type"] == "obstacle_detected"]
    expected = {}
    for e in events:
        assert tuple(e["cell"]) in truth[e["obstacle"]].cells  # the named cell is the obstacle's
        expected.setdefault(e["obstacle"], e["step"])
    first = detection_steps(log)
    assert first == expected
    # the scenario does what its comment says, so each case below is exercised
    assert first[AT_START] == first[POLY_EARLY] == 0 and NEVER not in first
    assert 0 < first[POLY_LATE] < first[ON_THE_WAY] < log.steps
    assert events[[e["obstacle"] for e in events].index(POLY_EARLY)]["cell"] == [5, 1]
    for i, s in first.items():
        assert i not in indices(obstacle_view(log, s - 1).detected)
        assert i in indices(obstacle_view(log, s).detected)
        assert i in indices(obstacle_view(log, s - 1).undetected) or s == 0
    at_start = obstacle_view(log, 0)
    assert indices(at_start.detected) == {AT_START, POLY_EARLY}  # not POLY_LATE, sharing [5, 1]
    assert indices(at_start.undetected) == {NEVER, ON_THE_WAY, POLY_LATE}
    end = obstacle_view(log)
    assert indices(end.undetected) == {NEVER} and not end.known
    assert end.labels(undetected=LABEL_NEVER) == [LABEL_DETECTED, LABEL_NEVER]


def test_detected_means_a_robot_came_within_sensor_range(log):
    """An independent check: the first sensing step at which a robot was within range."""
    sc = log.scenario
    per = sc.protocol.steps_per_move
    sensing = set(range(0, log.steps, per)) | {
        e["step"] for e in log.events if e["type"] == "human_plan_release"
    }
    first = detection_steps(log)
    for o in obstacles_of(sc.workspace):
        near = [
            round(t / sc.dt)
            for r in sc.robots
            for t, x, y in log.robots[r.id].trajectory
            if round(t / sc.dt) in sensing and o.distance((x, y)) <= r.sensor_range
        ]
        assert first.get(o.index) == (min(near) if near else None), o.index


def test_an_event_without_index_marks_every_obstacle_on_its_cell(log):
    bare = [{k: v for k, v in e.items() if k != "obstacle"} for e in log.events]
    first = detection_steps(dataclasses.replace(log, events=bare))
    assert first[POLY_LATE] == first[POLY_EARLY] == 0  # cell [5, 1] is in both
    assert first[ON_THE_WAY] == detection_steps(log)[ON_THE_WAY]


def test_known_obstacles_are_all_known_and_solid(known_log):
    assert not [e for e in known_log.events if e["type"] == "obstacle_detected"]
    view = obstacle_view(known_log, 0)
    assert view.known and not view.undetected and len(view.detected) == 5
    assert view.labels() == [LABEL_KNOWN]
    fig = paths_figure(known_log)
    try:
        (ax,) = fig.axes
        assert legend_labels(ax.get_legend()) == ["r1", LABEL_KNOWN]
        assert styled(ax)["obstacles-detected"] == 5 and "obstacles-undetected" not in styled(ax)
    finally:
        plt.close(fig)


def test_paths_figure_draws_never_detected_obstacles_apart(log):
    fig = paths_figure(log)
    try:
        (ax,) = fig.axes
        assert legend_labels(ax.get_legend()) == ["r1", LABEL_DETECTED, LABEL_NEVER]
        drawn = styled(ax)
        assert drawn["obstacles-detected"] == 4 and drawn["obstacles-undetected"] == 1
        # the cells the detected polygons cover: [4, 1], [5, 1], [6, 1], all risky (a gap)
        assert drawn["cells-risky"] == 3 and "cells-covered" not in drawn
        hidden = next(c for c in ax.collections if c.get_gid() == "obstacles-undetected")
        assert hidden.get_hatch() and hidden.get_linestyle()[0][1] is not None  # dashed
        assert np.allclose(hidden.get_paths()[0].get_extents().bounds, (0, 4, 1, 1))
    finally:
        plt.close(fig)


def test_snapshot_panels_follow_their_step(log):
    late = detection_steps(log)[POLY_LATE]
    fig = snapshots_figure(log, [0, late - 1, late, log.steps])
    try:
        counts = [styled(ax) for ax in fig.axes]
        assert [c["obstacles-detected"] for c in counts] == [2, 2, 3, 4]
        assert [c["obstacles-undetected"] for c in counts] == [3, 3, 2, 1]
        assert [ax.get_title() for ax in fig.axes] == [
            f"step {s}" for s in (0, late - 1, late, log.steps)
        ]
        (legend,) = fig.legends
        assert legend_labels(legend) == [LABEL_DETECTED, LABEL_NOT_YET]
    finally:
        plt.close(fig)


def test_animation_frames_fill_an_obstacle_once_detected(log):
    late = detection_steps(log)[POLY_LATE]
    anim = animation_frames(log, frames=log.steps + 1)  # one frame per step
    assert anim.steps == list(range(log.steps + 1)) and len(anim.images) == len(anim.steps)
    truth = obstacles_of(log.scenario.workspace)
    centre = truth[POLY_LATE].geometry.centroid
    col, row = np.round(anim.to_pixel(np.array([[centre.x, centre.y]]))[0]).astype(int)

    def shade(step):
        patch = np.asarray(anim.images[step].convert("L"))[row - 2 : row + 3, col - 2 : col + 3]
        return float(np.median(patch))

    assert all(shade(s) > 150 for s in (0, late - 1))  # white with a light hatch
    assert all(shade(s) < 120 for s in (late, log.steps))  # dark fill
