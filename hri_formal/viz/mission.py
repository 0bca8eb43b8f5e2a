"""Figures of a mission run after thesis Figs. 4.6-4.8, drawn from ``run.json`` alone.

- :func:`paths_figure` (``paths.png``, Fig. 4.7): the travelled paths, human-planned stretches
  drawn apart from robot-planned ones, each goal in the colour of the robot that reached
  it, faults and final positions (with the sensor range) marked, the legend beside the map.
- :func:`snapshots_figure` (``snapshots.png``, Fig. 4.6): four key moments, the planned
  paths (a-d) above the positions and travelled paths at those moments (e-h), each panel
  captioned with what happens then.
- :func:`trust_figure` (``trust.png``, Fig. 4.8): trust in every robot, the human-plan
  stretches shaded per robot, faults and re-assignments marked and named in the legend,
  and a strip showing which robot the operator is paired with over time.
- :func:`animation_frames` / :func:`animate` (``run.gif``): a step counter, the trust and
  mode of every robot, and whole sensor circles.

Every map shows the true obstacles in two styles: those the team has detected (solid, dark;
an obstacle given as a polygon also shades the cells it covers, the robots'
over-approximation, with the ``risky`` ones pink) and those no robot has sensed yet (a
light hatched, dashed outline of the true shape). In the final paths figure "not yet"
means never during the run; in a snapshot or an animation frame, not by that step. With
``obstacles_known`` every obstacle is known from the start and drawn solid.

The functions take a :class:`~hri_formal.viz.record.RunRecord` or a ``run.json`` document;
nothing here runs the mission or its sensing again. A leaf module, like
:mod:`hri_formal.viz.grid`.
"""

from __future__ import annotations

import json
import textwrap
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch, Rectangle  # noqa: E402
from matplotlib.patches import Polygon as MplPolygon  # noqa: E402

from hri_formal.core.files import write_atomic  # noqa: E402
from hri_formal.mission.explain import event_sentence  # noqa: E402
from hri_formal.mission.sensing import Obstacle  # noqa: E402
from hri_formal.viz.grid import ROBOT_COLORS, draw_workspace, save_figure  # noqa: E402
from hri_formal.viz.record import RunRecord  # noqa: E402

__all__ = [
    "ObstacleView",
    "detection_steps",
    "obstacle_view",
    "paths_figure",
    "snapshots_figure",
    "trust_figure",
    "key_moments",
    "KeyMoment",
    "animation_frames",
    "AnimationFrames",
    "animate",
    "save_figures",
    "as_record",
]

LABEL_KNOWN = "obstacle (known)"
LABEL_DETECTED = "obstacle, detected"
LABEL_NEVER = "obstacle, never detected"
LABEL_NOT_YET = "obstacle, not yet detected"

# Styles of the two kinds of obstacle (the matplotlib keywords of their patches).
_SOLID: dict[str, Any] = {"facecolor": "0.3", "edgecolor": "0.15", "lw": 0.6, "alpha": 0.9}
_HIDDEN: dict[str, Any] = {
    "facecolor": "none",
    "edgecolor": "0.6",
    "lw": 0.9,
    "linestyle": "--",
    "hatch": "////",
}
# How each kind of plan is drawn: robot plans solid, the operator's dotted and thick, the
# supervisor's dash-dotted; the way back after a released human plan dashed.
_PLAN_STYLE = {"robot": "-", "supervisor": "-.", "human": ":", "returning": "--", "done": "-"}
_PLAN_LABEL = {
    "robot": "robot-planned",
    "supervisor": "supervisor-planned",
    "human": "human-planned (operator)",
    "returning": "returning after a release",
}

RecordLike = RunRecord | Mapping[str, Any]


def as_record(run: RecordLike) -> RunRecord:
    """Return ``run`` as a :class:`RunRecord` (a ``run.json`` document is converted)."""
    return run if isinstance(run, RunRecord) else RunRecord.from_doc(run)


@dataclass(frozen=True)
class ObstacleView:
    """The true obstacles of a run split by what the team knows at one step.

    Attributes
    ----------
    detected : tuple of Obstacle
        Obstacles some robot has sensed by then (all of them with ``obstacles_known``).
    undetected : tuple of Obstacle
        Obstacles no robot has sensed by then.
    known : bool
        Whether the scenario's obstacles were known from the start (``obstacles_known``).
    """

    detected: tuple[Obstacle, ...]
    undetected: tuple[Obstacle, ...]
    known: bool

    def labels(self, undetected: str = LABEL_NOT_YET) -> list[str]:
        """Return the legend labels of the obstacle styles this view draws."""
        if self.known:
            return [LABEL_KNOWN] if self.detected else []
        return [LABEL_DETECTED] * bool(self.detected) + [undetected] * bool(self.undetected)


def detection_steps(run: RecordLike) -> dict[int, int]:
    """Return the simulation step at which the team first detected each obstacle.

    From the recorded ``obstacle_detected`` events (see
    :attr:`~hri_formal.viz.record.RunRecord.detected_at`): obstacle index to step;
    obstacles never detected are absent.
    """
    return dict(as_record(run).detected_at)


def obstacle_view(run: RecordLike, step: int | None = None) -> ObstacleView:
    """Split the true obstacles into detected and undetected ones at ``step``.

    Parameters
    ----------
    run : RunRecord or run.json document
    step : int, optional
        Simulation step; an obstacle detected at step ``s`` is undetected before ``s`` and
        detected from ``s`` on. By default the end of the run (detected at any step).
    """
    rec = as_record(run)
    seen = {i for i, s in rec.detected_at.items() if step is None or s <= step}
    return ObstacleView(
        tuple(o for o in rec.obstacles if o.index in seen),
        tuple(o for o in rec.obstacles if o.index not in seen),
        rec.known,
    )


def _shape(o: Obstacle, s: float) -> Any:
    if o.cell is not None:
        return Rectangle((o.cell[0] * s, o.cell[1] * s), s, s)
    return MplPolygon(list(o.geometry.exterior.coords), closed=True)


def _draw_obstacles(ax: Any, rec: RunRecord, view: ObstacleView) -> list[Any]:
    """Draw ``view``'s obstacles in their two styles; return the collections drawn."""
    ws = rec.scenario.workspace
    s = ws.cell_size
    drawn = []
    covered = {c for o in view.detected if o.cell is None for c in o.cells}
    risky = ws.risky
    for cells, face, gid in (
        (sorted(covered - risky), "#d9d9d9", "cells-covered"),
        (sorted(covered & risky), "#f6c9c9", "cells-risky"),
    ):
        if cells:
            boxes = [Rectangle((c[0] * s, c[1] * s), s, s) for c in cells]
            drawn.append(
                PatchCollection(boxes, facecolor=face, edgecolor="0.4", lw=0.4, zorder=2, gid=gid)
            )
    if view.detected:
        shapes = [_shape(o, s) for o in view.detected]
        drawn.append(PatchCollection(shapes, **_SOLID, zorder=3, gid="obstacles-detected"))
    if view.undetected:
        shapes = [_shape(o, s) for o in view.undetected]
        drawn.append(PatchCollection(shapes, **_HIDDEN, zorder=3.5, gid="obstacles-undetected"))
    for coll in drawn:
        ax.add_collection(coll, autolim=False)
    return drawn


def _legend_handles(labels: Sequence[str]) -> list[Patch]:
    style = {LABEL_KNOWN: _SOLID, LABEL_DETECTED: _SOLID, LABEL_NEVER: _HIDDEN}
    return [Patch(**style.get(lab, _HIDDEN), label=lab) for lab in labels]


def _colors(rec: RunRecord) -> dict[str, str]:
    return {rid: ROBOT_COLORS[i % len(ROBOT_COLORS)] for i, rid in enumerate(rec.robot_ids)}


def _goal_cells(rec: RunRecord) -> list[tuple[Any, list[Any]]]:
    """Every goal of the scenario (team and robots' own) with its cells, once each."""
    sc = rec.scenario
    seen: dict[str, tuple[Any, list[Any]]] = {}
    goals = [*sc.goals, *sc.final_goals]
    for r in sc.robots:
        goals += [*r.goals, *r.final_goals]
    for g in goals:
        seen.setdefault(json.dumps(g.to_json()), (g.to_json(), sorted(g.cells)))
    return list(seen.values())


def _draw_goals(ax: Any, rec: RunRecord, step: int | None = None) -> list[Any]:
    """Draw the goals: each in the colour of the robot that reached it (by ``step``)."""
    ws = rec.scenario.workspace
    colors = _colors(rec)
    reached: dict[str, str] = {}
    for e in rec.events:
        if e["type"] == "goal_reached" and (step is None or e["step"] <= step):
            reached.setdefault(json.dumps(e["goal"]), e["robot"])
    drawn = []
    for goal, cells in _goal_cells(rec):
        who = reached.get(json.dumps(goal))
        face = colors[who] if who else "white"
        for c in cells:
            drawn += ax.plot(*ws.center(c), "D", color=face, mec="k", mew=1.2, ms=9, zorder=6)
    return drawn


def _sensed_bounds(rec: RunRecord) -> tuple[float, float, float, float]:
    """Return (x0, x1, y0, y1): the map and every sensor circle of the run, in metres."""
    ws = rec.scenario.workspace
    x0, y0, x1, y1 = 0.0, 0.0, ws.cols * ws.cell_size, ws.rows * ws.cell_size
    for r in rec.scenario.robots:
        rows = np.array(rec.robot(r.id)["trajectory"], dtype=float)
        if len(rows):
            x0 = min(x0, float(rows[:, 1].min()) - r.sensor_range)
            x1 = max(x1, float(rows[:, 1].max()) + r.sensor_range)
            y0 = min(y0, float(rows[:, 2].min()) - r.sensor_range)
            y1 = max(y1, float(rows[:, 2].max()) + r.sensor_range)
    return x0, x1, y0, y1


def _map_axes(
    rec: RunRecord,
    ax: Any,
    view: ObstacleView | None,
    bounds: tuple[float, float, float, float] | None = None,
) -> None:
    """Draw the map on ``ax``: grid, regions and the obstacles of ``view``.

    With ``bounds`` (x0, x1, y0, y1 in metres) the axes show that much, the map framed.
    """
    ws = rec.scenario.workspace
    draw_workspace(ax, ws.with_obstacles(), show_labels=False)
    if view is not None:
        _draw_obstacles(ax, rec, view)
    if bounds is not None:
        ax.set_xlim(bounds[0], bounds[1])
        ax.set_ylim(bounds[2], bounds[3])
        ax.add_patch(
            Rectangle(
                (0, 0), ws.cols * ws.cell_size, ws.rows * ws.cell_size, fill=False, lw=1, zorder=1
            )
        )
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def _mode_segments(rec: RunRecord, rid: str, until: int | None = None) -> list[tuple[str, Any]]:
    """Split a robot's trajectory into stretches of one mode: ``[(mode, rows), ...]``."""
    rows = np.array(rec.trajectory(rid, until), dtype=float)
    if not len(rows):
        return []
    steps = np.rint(rows[:, 0] / rec.dt).astype(int)
    changes = [(int(s), str(m)) for s, m in rec.robot(rid)["modes"]] or [(0, "robot")]
    out = []
    for i, (start, mode) in enumerate(changes):
        end = changes[i + 1][0] if i + 1 < len(changes) else steps[-1] + 1
        sel = (steps >= start) & (steps <= end)  # shares the end point with the next one
        if sel.sum() > 1:
            out.append(("robot" if mode == "done" else mode, rows[sel]))
    return out


def _fault_points(rec: RunRecord, until: int | None = None) -> list[tuple[str, float, float, int]]:
    out = []
    for e in rec.events:
        if e["type"] == "fault" and (until is None or e["step"] <= until):
            x, y = rec.position(e["robot"], e["step"])
            out.append((e["robot"], x, y, e["step"]))
    return out


def _style_handles(kinds: Sequence[str]) -> list[Line2D]:
    return [
        Line2D([], [], color="0.3", lw=2.2, ls=_PLAN_STYLE[k], label=_PLAN_LABEL[k]) for k in kinds
    ]


def _marker_handles(faults: bool, sensor: bool = True) -> list[Line2D]:
    k = "0.3"
    out = [
        Line2D([], [], marker="o", color=k, mec="k", ms=9, ls="none", label="start"),
        Line2D([], [], marker="s", color=k, mec="k", ms=8, ls="none", label="final position"),
        Line2D(
            [],
            [],
            marker="D",
            color=k,
            mec="k",
            ms=8,
            ls="none",
            label="goal (colour: who reached it)",
        ),
        Line2D(
            [], [], marker="D", color="white", mec="k", ms=8, ls="none", label="goal, not reached"
        ),
    ]
    if sensor:
        out.append(Line2D([], [], color=k, lw=1, ls="--", label="sensor range"))
    if faults:
        out.append(
            Line2D([], [], marker="X", color="red", mec="k", ms=10, ls="none", label="fault")
        )
    return out


def _map_size(rec: RunRecord, legend: bool) -> tuple[float, float]:
    ws = rec.scenario.workspace
    size = min(9.0, 3.5 + 0.3 * max(ws.cols, ws.rows))
    return size + (3.0 if legend else 0.0), size * ws.rows / ws.cols + 0.4


def paths_figure(run: RecordLike) -> Figure:
    """Return the figure of the robots' travelled paths (thesis Fig. 4.7).

    Human-planned stretches are dotted, the way back after a release dashed; each goal is
    filled with the colour of the robot that reached it (white if none did); faults are
    red crosses where the robot was; final positions are squares inside their sensor
    range. Obstacles no robot detected during the run are drawn apart from the detected
    ones. The legend is beside the map.
    """
    rec = as_record(run)
    view = obstacle_view(rec)
    fig, ax = plt.subplots(figsize=_map_size(rec, legend=True))
    _map_axes(rec, ax, view)
    colors = _colors(rec)
    kinds: list[str] = []
    robot_handles = []
    for r in rec.scenario.robots:
        c = colors[r.id]
        for mode, rows in _mode_segments(rec, r.id):
            lw = 2.8 if mode == "human" else 2.0
            ax.plot(rows[:, 1], rows[:, 2], color=c, lw=lw, ls=_PLAN_STYLE[mode], zorder=5)
            if mode not in kinds:
                kinds.append(mode)
        x0, y0 = rec.position(r.id, 0)
        x1, y1 = rec.position(r.id, rec.steps)
        ax.plot(x0, y0, "o", color=c, ms=11, mec="k", zorder=7)
        ax.text(x0, y0, r.id, color="white", ha="center", va="center", fontsize=6, zorder=8)
        ax.plot(x1, y1, "s", color=c, ms=9, mec="k", zorder=7)
        ax.add_patch(plt.Circle((x1, y1), r.sensor_range, fill=False, ls="--", color=c, zorder=4))
        robot_handles.append(Line2D([], [], color=c, lw=2, label=r.id))
    faults = _fault_points(rec)
    for _rid, x, y, _step in faults:
        ax.plot(x, y, "X", color="red", mec="k", ms=11, zorder=8)
    _draw_goals(ax, rec)
    handles: list[Any] = robot_handles + _style_handles([k for k in _PLAN_STYLE if k in kinds])
    handles += _marker_handles(bool(faults))
    handles += _legend_handles(view.labels(undetected=LABEL_NEVER))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8)
    ax.set_title(f"{rec.name}: paths travelled")
    fig.tight_layout()
    return fig


def trust_figure(run: RecordLike) -> Figure:
    """Return the trust figure (thesis Fig. 4.8) with the operator's pairing below it.

    Upper axes: trust in each robot over the simulation steps; each robot's human-plan
    stretches shaded in its colour; faults as red crosses on the robot's trust curve;
    re-assignments of goals as dotted vertical lines. Lower strip: which robot the
    operator is paired with (a bar in its colour while it follows a human plan).
    """
    rec = as_record(run)
    colors = _colors(rec)
    ids = rec.robot_ids
    fig, (ax, strip) = plt.subplots(
        2, 1, figsize=(9, 5.2), sharex=True, gridspec_kw={"height_ratios": [4, 1]}
    )
    for rid in ids:
        series = rec.robot(rid)["trust"]
        ax.plot([s for s, _ in series], [t for _, t in series], color=colors[rid], label=rid)
    shaded = False
    for iv in rec.human_plans:
        ax.axvspan(iv.start, iv.end, color=colors[iv.robot], alpha=0.15, lw=0)
        strip.broken_barh(
            [(iv.start, max(iv.end - iv.start, 1))],
            (ids.index(iv.robot) - 0.4, 0.8),
            color=colors[iv.robot],
        )
        shaded = True
    faults = [e for e in rec.events if e["type"] == "fault"]
    for e in faults:
        ax.plot(e["step"], rec.trust_at(e["robot"], e["step"]), "X", color="red", mec="k", ms=10)
    reassign = [e for e in rec.events if e["type"] == "reassignment"]
    for e in reassign:
        ax.axvline(e["step"], color="0.35", ls=":", lw=1.2)
    handles: list[Any] = [Line2D([], [], color=colors[r], label=f"trust in {r}") for r in ids]
    if shaded:
        handles.append(Patch(color="0.5", alpha=0.3, label="human plan (robot's colour)"))
    if faults:
        handles.append(
            Line2D([], [], marker="X", color="red", mec="k", ms=9, ls="none", label="fault")
        )
    if reassign:
        handles.append(Line2D([], [], color="0.35", ls=":", lw=1.2, label="goals re-assigned"))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    ax.set_ylabel("trust")
    ax.set_ylim(0, 1.05)
    ax.set_xlim(0, max(1, rec.steps))
    ax.set_title(f"{rec.name}: trust in each robot")
    strip.set_yticks(range(len(ids)), ids)
    strip.set_ylim(-0.6, len(ids) - 0.4)
    strip.invert_yaxis()
    strip.set_ylabel("operator\npaired with", fontsize=8)
    strip.set_xlabel("simulation step")
    if not shaded:
        strip.text(
            0.5,
            0.5,
            "the operator planned for no robot",
            transform=strip.transAxes,
            ha="center",
            va="center",
            fontsize=8,
            color="0.4",
        )
    fig.tight_layout()
    return fig


@dataclass(frozen=True)
class KeyMoment:
    """A moment of a run worth a snapshot.

    Attributes
    ----------
    step : int
        Simulation step.
    caption : str
        What happens then, e.g. ``"r2 follows the operator's path through the gap"``.
    """

    step: int
    caption: str


def _caption(rec: RunRecord, e: Mapping[str, Any]) -> str:
    return event_sentence(e)


_PRIORITY = ("human_plan_start", "fault", "reassignment", "supervisor")
_MINOR = ("goal_reached", "wait", "no_plan", "replan", "obstacle_detected")


def key_moments(run: RecordLike, count: int = 4) -> list[KeyMoment]:
    """Return ``count`` key moments: human plans, faults, re-assignments, supervisor calls.

    Events are taken by kind in that order of importance, then (keeping the last panel for
    the end of the run) goals reached, waits, failed plans, replans after the start and
    detections; one panel per step, captioned with up to two of the main events at it, in
    time order.
    """
    rec = as_record(run)
    chosen: dict[int, str] = {}
    for kind in _PRIORITY + _MINOR:
        minor = kind in _MINOR
        for e in rec.events:
            if minor and len(chosen) >= count - 1:
                break  # leave the last panel for the end of the run
            if e["type"] != kind or (kind == "replan" and e.get("step", 0) == 0):
                continue
            if e["step"] in chosen:
                if chosen[e["step"]].count("; ") < 1 and not minor:
                    chosen[e["step"]] += "; " + _caption(rec, e)
            elif len(chosen) < count:
                chosen[e["step"]] = _caption(rec, e)
    if rec.steps not in chosen and len(chosen) < count:
        chosen[rec.steps] = "the end of the run"
    k = 1
    while len(chosen) < count and k < count:
        step = rec.steps * k // count
        chosen.setdefault(step, "on the way")
        k += 1
    return [KeyMoment(s, chosen[s]) for s in sorted(chosen)][:count]


def _draw_plans(ax: Any, rec: RunRecord, step: int) -> None:
    ws = rec.scenario.workspace
    colors = _colors(rec)
    for r in rec.scenario.robots:
        cells, who = rec.plan_at(r.id, step)
        x, y = rec.position(r.id, step)
        if cells:
            pts = [(x, y)] + [ws.center(c) for c in cells[1:]]
            xs, ys = zip(*pts, strict=True)
            lw = 2.8 if who == "human" else 2.0
            ax.plot(xs, ys, color=colors[r.id], lw=lw, ls=_PLAN_STYLE[who], zorder=5)
        ax.plot(x, y, "o", color=colors[r.id], ms=9, mec="k", zorder=7)


def _draw_travelled(ax: Any, rec: RunRecord, step: int) -> None:
    colors = _colors(rec)
    for r in rec.scenario.robots:
        for mode, rows in _mode_segments(rec, r.id, step):
            lw = 2.6 if mode == "human" else 1.6
            ax.plot(
                rows[:, 1], rows[:, 2], color=colors[r.id], lw=lw, ls=_PLAN_STYLE[mode], zorder=5
            )
        x, y = rec.position(r.id, step)
        ax.plot(x, y, "o", color=colors[r.id], ms=9, mec="k", zorder=7)
        ax.add_patch(
            plt.Circle(
                (x, y), r.sensor_range, fill=False, ls="--", color=colors[r.id], lw=0.7, zorder=4
            )
        )
    for _rid, x, y, _s in _fault_points(rec, step):
        ax.plot(x, y, "X", color="red", mec="k", ms=10, zorder=8)


def snapshots_figure(run: RecordLike, steps: Sequence[int] | None = None) -> Figure:
    """Return the key moments of a run as the thesis's Fig. 4.6 pairs.

    Parameters
    ----------
    run : RunRecord or run.json document
    steps : sequence of int, optional
        Simulation steps of the columns; by default :func:`key_moments`.

    Top row (a-d): what each robot plans at that step (solid robot-planned, dotted the
    operator's, dash-dotted the supervisor's), from its position. Bottom row (e-h): the
    paths travelled up to that step, positions, sensor ranges and faults. Each panel shows
    the obstacles detected by its step apart from those not detected yet and is captioned
    with what happens at that step.
    """
    rec = as_record(run)
    if steps is None:
        moments = key_moments(rec)
    else:
        captions = {m.step: m.caption for m in key_moments(rec, count=len(rec.events) + 4)}
        moments = [KeyMoment(s, captions.get(s, "")) for s in steps]
    n = len(moments)
    ws = rec.scenario.workspace
    panel = min(4.2, 2.2 + 0.2 * max(ws.cols, ws.rows))
    fig, axes = plt.subplots(
        2, n, figsize=(panel * n, 2 * panel * ws.rows / ws.cols + 1.8), squeeze=False
    )
    labels: list[str] = []
    letters = "abcdefghijklmnopqrstuvwxyz"
    for i, m in enumerate(moments):
        view = obstacle_view(rec, m.step)
        top, bottom = axes[0][i], axes[1][i]
        for ax in (top, bottom):
            _map_axes(rec, ax, view)
            _draw_goals(ax, rec, m.step)
        top.set_xlabel("")  # the panel below names the axis
        _draw_plans(top, rec, m.step)
        _draw_travelled(bottom, rec, m.step)
        caption = textwrap.fill(m.caption, 44) if m.caption else ""
        top.set_title(f"({letters[i]}) step {m.step}, planned paths\n{caption}", fontsize=8.5)
        bottom.set_title(f"({letters[i + n]}) step {m.step}, travelled paths", fontsize=8.5)
        labels += [lab for lab in view.labels() if lab not in labels]
    fig.suptitle(f"{rec.name}: key moments")
    handles: list[Any] = [
        Line2D([], [], color=c, lw=2, label=rid) for rid, c in _colors(rec).items()
    ]
    handles += _style_handles(["robot", "human", "supervisor"])
    handles += _marker_handles(faults=bool(_fault_points(rec)))[2:]
    handles += _legend_handles(labels)
    fig.legend(handles=handles, loc="lower center", ncol=min(6, len(handles)), fontsize=8)
    rows = -(-len(handles) // min(6, len(handles)))
    fig.tight_layout(rect=(0.0, 0.035 * rows + 0.02, 1.0, 0.97), h_pad=2.0)
    return fig


@dataclass(frozen=True)
class AnimationFrames:
    """The frames of a run's animation, before they are written as a GIF.

    Attributes
    ----------
    steps : list of int
        Simulation step of every frame.
    images : list of PIL.Image.Image
        The RGB frames.
    to_pixel : callable
        Maps an array of points in metres, shape ``(n, 2)``, to pixel positions
        ``(column, row)`` in the frames, shape ``(n, 2)``.
    """

    steps: list[int]
    images: list[Any]
    to_pixel: Callable[[np.ndarray], np.ndarray]


def _font(size: int) -> Any:
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1: one bitmap size
        return ImageFont.load_default()


def animation_frames(run: RecordLike, frames: int = 80) -> AnimationFrames:
    """Return the frames of the animation of the whole run.

    The map (with a margin, so every sensor circle is drawn whole) is drawn once by
    matplotlib; the obstacles are drawn again (blitted) only when the team's detected set
    changes, and the robots (trail, position, sensor range) and the text (step counter,
    each robot's trust and mode) are drawn on copies of that picture with Pillow, which
    keeps long runs quick.
    """
    from matplotlib.colors import to_rgb
    from PIL import Image, ImageDraw

    rec = as_record(run)
    ws = rec.scenario.workspace
    total = max(1, rec.steps)
    steps = sorted({round(i * total / (frames - 1)) for i in range(frames)})
    views = [obstacle_view(rec, step) for step in steps]
    labels: list[str] = []
    for view in views:
        labels += [lab for lab in view.labels() if lab not in labels]
    bounds = _sensed_bounds(rec)
    width_m, height_m = bounds[1] - bounds[0], bounds[3] - bounds[2]
    size = min(6.0, 3.0 + 0.25 * max(ws.cols, ws.rows)) * width_m / max(width_m, height_m)
    extra = 0.35 if labels else 0.0
    panel = 1.6  # inches on the right for the step counter, trust and mode
    height = size * height_m / width_m
    fig, ax = plt.subplots(figsize=(size + panel, height + extra), dpi=80)
    try:
        _map_axes(rec, ax, None, bounds=bounds)
        ax.set_xlabel("")
        ax.set_ylabel("")
        fig.subplots_adjust(
            left=0.02,
            right=size / (size + panel),
            top=0.94,
            bottom=0.03 + (0.1 if labels else 0.0),
        )
        goals = _draw_goals(ax, rec)  # drawn again over the obstacles of each frame
        for line in goals:
            line.set_animated(True)
        ax.set_title(f"{rec.name}")
        if labels:
            fig.legend(
                handles=_legend_handles(labels), loc="lower left", ncol=len(labels), fontsize=7
            )
        fig.canvas.draw()
        canvas: Any = fig.canvas
        base = canvas.copy_from_bbox(fig.bbox)
        backgrounds: list[Any] = []
        last: tuple[int, ...] | None = None
        for view in views:
            key = tuple(o.index for o in view.detected)
            if key != last:
                canvas.restore_region(base)
                drawn = _draw_obstacles(ax, rec, view)
                for artist in drawn:
                    artist.set_animated(True)
                for artist in drawn + goals:
                    ax.draw_artist(artist)
                for artist in drawn:
                    artist.remove()
                image = Image.fromarray(np.asarray(canvas.buffer_rgba())).convert("RGB")
                last = key
            backgrounds.append(image)
        pixel_height = backgrounds[0].height
        to_data = ax.transData.transform

        def to_pixel(points: np.ndarray) -> np.ndarray:
            px = np.array(to_data(np.asarray(points, dtype=float).reshape(-1, 2)))
            px[:, 1] = pixel_height - px[:, 1]
            return px

        scale = abs(to_data((1.0, 0.0))[0] - to_data((0.0, 0.0))[0])
        text_x = int(fig.bbox.width * size / (size + panel)) + 6
    finally:
        plt.close(fig)
    colors = {rid: tuple(int(255 * v) for v in to_rgb(c)) for rid, c in _colors(rec).items()}
    tracks = {}
    for r in rec.scenario.robots:
        traj = np.array(rec.robot(r.id)["trajectory"], dtype=float)
        tracks[r.id] = (traj[:, 0], to_pixel(traj[:, 1:3]), r.sensor_range * scale)
    big, small = _font(16), _font(12)
    images = []
    for step, background in zip(steps, backgrounds, strict=True):
        frame = background.copy()
        pen = ImageDraw.Draw(frame)
        for rid, (times, px, ring) in tracks.items():
            n = int(np.searchsorted(times, step * rec.dt + 1e-9, side="right"))
            pts = [tuple(p) for p in px[: max(n, 1)]]
            if len(pts) > 1:
                pen.line(pts, fill=colors[rid], width=2)
            x, y = pts[-1]
            pen.ellipse([x - ring, y - ring, x + ring, y + ring], outline=colors[rid], width=1)
            pen.ellipse([x - 6, y - 6, x + 6, y + 6], fill=colors[rid], outline=(0, 0, 0))
        pen.text((text_x, 10), f"step {step}", fill=(0, 0, 0), font=big)
        pen.text((text_x, 30), f"of {rec.steps}", fill=(90, 90, 90), font=small)
        for i, rid in enumerate(rec.robot_ids):
            y0 = 58 + 36 * i
            pen.rectangle([text_x, y0 + 2, text_x + 10, y0 + 12], fill=colors[rid])
            pen.text((text_x + 16, y0), rid, fill=(0, 0, 0), font=small)
            trust = rec.trust_at(rid, step)
            pen.text(
                (text_x + 16, y0 + 15),
                f"trust {trust:.2f}  {rec.mode_at(rid, step)}",
                fill=(40, 40, 40),
                font=small,
            )
        images.append(frame)
    return AnimationFrames(steps, images, to_pixel)


def animate(run: RecordLike, path: Path, frames: int = 80) -> None:
    """Write an animated GIF of the whole run (the frames of :func:`animation_frames`)."""
    images = animation_frames(run, frames).images
    write_atomic(
        path,
        lambda fh: images[0].save(
            fh, format="GIF", save_all=True, append_images=images[1:], duration=100, loop=0
        ),
    )


def save_figures(
    run: RecordLike, out: Path, fmt: str = "png", animation: bool = True
) -> list[Path]:
    """Save paths, trust and snapshots (as ``fmt``) and, optionally, run.gif in ``out``."""
    rec = as_record(run)
    written = [
        save_figure(paths_figure(rec), out / f"paths.{fmt}", dpi=100),
        save_figure(trust_figure(rec), out / f"trust.{fmt}", dpi=100),
        save_figure(snapshots_figure(rec), out / f"snapshots.{fmt}", dpi=100),
    ]
    if animation:
        animate(rec, out / "run.gif")
        written.append(out / "run.gif")
    return written
