"""Mission figures: obstacles the team has detected are drawn apart from those it has not."""


import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest

from hri_formal.mission import run_mission
from hri_formal.mission.report import check_log, run_json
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
    trust_figure,
)
from hri_formal.viz.record import RunRecord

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


def record_of(log):
    """The run as its figures see it: the run.json document, through JSON and back."""
    import json

    return RunRecord.from_doc(json.loads(json.dumps(run_json(log, check_log(log)))))


@pytest.fixture(scope="module")
def run_log():
    return run_mission(scenario_from_dict(OVERLAP))


@pytest.fixture(scope="module")
def log(run_log):
    return record_of(run_log)


@pytest.fixture(scope="module")
def known_log():
    return record_of(
        run_mission(
            scenario_from_dict({**OVERLAP, "name": "overlap_known", "obstacles_known": True})
        )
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
            for t, x, y in log.robot(r.id)["trajectory"]
            if round(t / sc.dt) in sensing and o.distance((x, y)) <= r.sensor_range
        ]
        assert first.get(o.index) == (min(near) if near else None), o.index


def test_recorded_obstacles_are_the_true_ones(log, run_log):
    truth = obstacles_of(run_log.scenario.workspace)
    assert [o.index for o in log.obstacles] == [o.index for o in truth]
    for mine, true in zip(log.obstacles, truth, strict=True):
        assert mine.cells == true.cells and mine.cell == true.cell
        assert mine.geometry.symmetric_difference(true.geometry).area < 1e-9


def test_an_event_without_index_marks_every_obstacle_on_its_cell(log):
    bare = [{k: v for k, v in e.items() if k != "obstacle"} for e in log.events]
    first = detection_steps(RunRecord.from_doc({**log.doc, "events": bare}))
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
        labels = legend_labels(ax.get_legend())
        assert labels[0] == "r1" and labels[-1] == LABEL_KNOWN and LABEL_DETECTED not in labels
        assert styled(ax)["obstacles-detected"] == 5 and "obstacles-undetected" not in styled(ax)
    finally:
        plt.close(fig)


def test_paths_figure_draws_never_detected_obstacles_apart(log):
    fig = paths_figure(log)
    try:
        (ax,) = fig.axes
        labels = legend_labels(ax.get_legend())
        assert labels[0] == "r1" and labels[-2:] == [LABEL_DETECTED, LABEL_NEVER]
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
    steps = (0, late - 1, late, log.steps)
    fig = snapshots_figure(log, list(steps))
    try:
        assert len(fig.axes) == 8  # (a-d) planned above (e-h) travelled
        counts = [styled(ax) for ax in fig.axes]
        assert [c["obstacles-detected"] for c in counts] == [2, 2, 3, 4] * 2
        assert [c["obstacles-undetected"] for c in counts] == [3, 3, 2, 1] * 2
        titles = [ax.get_title().splitlines()[0] for ax in fig.axes]
        planned = [f"({x}) step {s}, planned paths" for x, s in zip("abcd", steps, strict=True)]
        travelled = [f"({x}) step {s}, travelled paths" for x, s in zip("efgh", steps, strict=True)]
        assert titles[:4] == planned and titles[4:] == travelled
        (legend,) = fig.legends
        assert legend_labels(legend)[-2:] == [LABEL_DETECTED, LABEL_NOT_YET]
    finally:
        plt.close(fig)


def test_animation_frames_fill_an_obstacle_once_detected(log):
    late = detection_steps(log)[POLY_LATE]
    anim = animation_frames(log, frames=log.steps + 1)  # one frame per step
    assert anim.steps == list(range(log.steps + 1)) and len(anim.images) == len(anim.steps)
    centre = log.obstacles[POLY_LATE].geometry.centroid
    col, row = np.round(anim.to_pixel(np.array([[centre.x, centre.y]]))[0]).astype(int)

    def shade(step):
        patch = np.asarray(anim.images[step].convert("L"))[row - 2 : row + 3, col - 2 : col + 3]
        return float(np.median(patch))

    assert all(shade(s) > 150 for s in (0, late - 1))  # white with a light hatch
    assert all(shade(s) < 120 for s in (late, log.steps))  # dark fill


# -- the thesis figures, on a run with a human plan, a fault and a re-assignment -----------


@pytest.fixture(scope="module")
def gap():
    from _support import SCENARIOS

    from hri_formal.scenario import load_scenario

    return record_of(run_mission(load_scenario(SCENARIOS / "gap_fault.yaml")))


def lines_by_style(ax):
    out = {}
    for line in ax.get_lines():
        if len(line.get_xdata()) > 1:
            out.setdefault(line.get_linestyle(), []).append(line)
    return out


def test_gap_run_has_what_the_figures_show(gap):
    kinds = [e["type"] for e in gap.events]
    assert "human_plan_start" in kinds and "fault" in kinds and "reassignment" in kinds
    (iv,) = gap.human_plans
    assert iv.robot == "r1" and iv.kind == "release" and iv.start < iv.end


def test_paths_figure_marks_human_stretch_fault_goals_and_final_position(gap):
    fig = paths_figure(gap)
    try:
        (ax,) = fig.axes
        assert ax.get_xlabel() == "x (m)" and ax.get_ylabel() == "y (m)"
        styles = lines_by_style(ax)
        (human,) = styles[":"]  # the operator's stretch, dotted
        modes = gap.robot("r1")["modes"]
        k = [m for _, m in modes].index("human")
        start, end = modes[k][0], modes[k + 1][0]  # to the next mode, which shares its point
        rows = np.array(gap.trajectory("r1"))
        inside = rows[start : end + 1, 1:3]
        assert np.allclose(np.column_stack(human.get_data()), inside)
        assert "-" in styles  # robot-planned stretches solid
        faults = [ln for ln in ax.get_lines() if ln.get_marker() == "X"]
        fault = next(e for e in gap.events if e["type"] == "fault")
        assert len(faults) == 1
        assert np.allclose(faults[0].get_xydata()[0], gap.position("r1", fault["step"]))
        goal = [ln for ln in ax.get_lines() if ln.get_marker() == "D"]
        assert len(goal) == 1 and goal[0].get_color() == "tab:blue"  # r1 reached it
        final = [ln for ln in ax.get_lines() if ln.get_marker() == "s"]
        assert np.allclose(final[0].get_xydata()[0], gap.position("r1", gap.steps))
        legend = ax.get_legend()
        labels = legend_labels(legend)
        assert "human-planned (operator)" in labels and "fault" in labels
        # the legend is outside the map
        fig.canvas.draw()
        assert legend.get_window_extent().x0 >= ax.get_window_extent().x1
    finally:
        plt.close(fig)


def test_goal_not_reached_is_white(gap):
    early = RunRecord.from_doc(
        {**gap.doc, "events": [e for e in gap.events if e["type"] != "goal_reached"]}
    )
    fig = paths_figure(early)
    try:
        (goal,) = [ln for ln in fig.axes[0].get_lines() if ln.get_marker() == "D"]
        assert goal.get_color() == "white"
    finally:
        plt.close(fig)


def test_trust_figure_shades_human_plans_marks_faults_and_pairing(gap):
    fig = trust_figure(gap)
    try:
        ax, strip = fig.axes
        (iv,) = gap.human_plans
        spans = [p for p in ax.patches]
        assert len(spans) == 1
        x0, _, w, _ = spans[0].get_bbox().bounds
        assert (x0, x0 + w) == pytest.approx((iv.start, iv.end))
        (bars,) = strip.collections
        (bar,) = bars.get_paths()
        assert bar.get_extents().x0 == pytest.approx(iv.start)
        assert bar.get_extents().x1 == pytest.approx(iv.end)
        fault = next(e for e in gap.events if e["type"] == "fault")
        (mark,) = [ln for ln in ax.get_lines() if ln.get_marker() == "X"]
        expected = (fault["step"], gap.trust_at("r1", fault["step"]))
        assert mark.get_xydata()[0] == pytest.approx(expected)
        steps = [e["step"] for e in gap.events if e["type"] == "reassignment"]
        vlines = [ln for ln in ax.get_lines() if ln.get_linestyle() == ":"]
        assert sorted(ln.get_xdata()[0] for ln in vlines) == sorted(steps)
        labels = legend_labels(ax.get_legend())
        assert {"fault", "goals re-assigned", "human plan (robot's colour)"} <= set(labels)
        # the marks are explained in the legend, not in the title
        assert ax.get_title() == "gap_fault: trust in each robot"
    finally:
        plt.close(fig)


def test_snapshots_caption_the_key_moments(gap):
    fig = snapshots_figure(gap)
    try:
        tops = [ax.get_title() for ax in fig.axes[:4]]
        assert any("follows the operator's path" in t for t in tops)
        assert any("fault" in t for t in tops)
        start = next(e for e in gap.events if e["type"] == "human_plan_start")
        panel = next(ax for ax in fig.axes[:4] if "operator's path" in ax.get_title())
        (dotted,) = lines_by_style(panel)[":"]  # the human plan, from the robot's position
        assert np.allclose(dotted.get_xydata()[0], gap.position("r1", start["step"]))
        assert np.allclose(dotted.get_xydata()[-1], [c + 0.5 for c in start["cells"][-1]])
    finally:
        plt.close(fig)


def test_animation_shows_whole_sensor_circles(gap):
    anim = animation_frames(gap, frames=5)
    width, height = anim.images[0].size
    for r in gap.scenario.robots:
        for row in gap.trajectory(r.id)[:: max(1, gap.steps // 20)]:
            centre = anim.to_pixel(np.array([[row[1], row[2]]]))[0]
            edge = anim.to_pixel(np.array([[row[1] + r.sensor_range, row[2] + r.sensor_range]]))[0]
            ring = abs(edge[0] - centre[0])
            assert ring <= centre[0] <= width - ring and ring <= centre[1] <= height - ring


def test_figures_need_only_run_json(gap, tmp_path, monkeypatch):
    """Redrawn from run.json with the sensing code and the simulation out of reach."""
    import json

    import hri_formal.mission.sensing as sensing
    from hri_formal.viz.redraw import redraw

    (tmp_path / "run.json").write_text(json.dumps(gap.doc))

    def forbidden(*args, **kwargs):
        raise AssertionError("figures must not call the sensing code")

    monkeypatch.setattr(sensing, "obstacles_of", forbidden)
    monkeypatch.setattr(sensing, "touching", forbidden)
    written = redraw(tmp_path, "svg", animation=False)
    assert sorted(p.name for p in written) == ["paths.svg", "snapshots.svg", "trust.svg"]
    assert all(p.read_text().lstrip().startswith("<?xml") for p in written)


def test_key_moments_without_operator_show_waits_and_keep_the_end():
    from _support import SCENARIOS

    from hri_formal.scenario import load_scenario
    from hri_formal.viz.mission import key_moments

    rec = record_of(run_mission(load_scenario(SCENARIOS / "crossing.yaml")))
    wait = next(e for e in rec.events if e["type"] == "wait")
    moments = key_moments(rec)
    assert len(moments) == 4 and [m.step for m in moments] == sorted(m.step for m in moments)
    assert any(m.step == wait["step"] and m.caption.startswith(f"{wait['robot']} waits for")
               for m in moments)
    assert moments[-1].step == rec.steps and moments[-1].caption == "the end of the run"
