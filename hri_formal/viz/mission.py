"""Figures of a mission run: final paths (Fig. 4.7), trust (Fig. 4.8), snapshots (Fig. 4.6), GIF.

Every map shows the true obstacles in two styles: those the team has detected (solid, dark;
an obstacle given as a polygon also shades the cells it covers, the robots' over-approximation,
with the ``risky`` ones pink) and those no robot has sensed yet (a light hatched, dashed
outline of the true shape). In the final paths figure "not yet" means never during the run;
in a snapshot or an animation frame, not by that step. With ``obstacles_known`` every
obstacle is known from the start and drawn solid.

A leaf module, like :mod:`hri_formal.viz.grid`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Patch, Rectangle  # noqa: E402
from matplotlib.patches import Polygon as MplPolygon  # noqa: E402

from hri_formal.core.files import write_atomic  # noqa: E402
from hri_formal.mission.log import MissionLog  # noqa: E402
from hri_formal.mission.sensing import Obstacle, obstacles_of  # noqa: E402
from hri_formal.viz.grid import ROBOT_COLORS, draw_workspace  # noqa: E402

__all__ = [
    "ObstacleView",
    "detection_steps",
    "obstacle_view",
    "paths_figure",
    "snapshots_figure",
    "animation_frames",
    "AnimationFrames",
    "plot_paths",
    "plot_trust",
    "plot_snapshots",
    "animate",
    "save_figures",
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


def detection_steps(log: MissionLog, obstacles: Sequence[Obstacle] | None = None) -> dict[int, int]:
    """Return the simulation step at which the team first detected each obstacle.

    The sim records each new detection as an ``obstacle_detected`` event whose
    ``obstacle`` is the obstacle's index in :func:`~hri_formal.mission.sensing.obstacles_of`
    order and whose ``cell`` is one cell of it (its cell, or the least cell a polygon
    covers). The index decides: a cell may be covered by two polygons (the gap cell
    ``[4, 6]`` of ``isr.yaml``), so the cell alone could name the wrong one. An event
    without an index marks every obstacle covering its cell. The whole obstacle counts as
    detected, as in the sim, where sensing an obstacle gives its whole geometry. Sharing
    maps is not a detection: the team has detected an obstacle once any robot has.

    Parameters
    ----------
    log : MissionLog
    obstacles : sequence of Obstacle, optional
        ``obstacles_of(log.scenario.workspace)``, when the caller has it.

    Returns
    -------
    dict of int to int
        Obstacle index to step; obstacles never detected are absent. With
        ``obstacles_known`` every obstacle maps to 0.
    """
    truth = obstacles_of(log.scenario.workspace) if obstacles is None else obstacles
    if log.scenario.obstacles_known:
        return {o.index: 0 for o in truth}
    first: dict[int, int] = {}
    for e in log.events:
        if e["type"] != "obstacle_detected":
            continue
        if e.get("obstacle") is not None:
            hit = [int(e["obstacle"])]
        else:
            cell = tuple(e["cell"])
            hit = [o.index for o in truth if cell in o.cells]
        for i in hit:
            first[i] = min(first.get(i, e["step"]), e["step"])
    return first


def obstacle_view(
    log: MissionLog,
    step: int | None = None,
    obstacles: Sequence[Obstacle] | None = None,
    detected_at: dict[int, int] | None = None,
) -> ObstacleView:
    """Split the true obstacles into detected and undetected ones at ``step``.

    Parameters
    ----------
    log : MissionLog
    step : int, optional
        Simulation step; an obstacle detected at step ``s`` is undetected before ``s`` and
        detected from ``s`` on. By default the end of the run (detected at any step).
    obstacles : sequence of Obstacle, optional
        ``obstacles_of(log.scenario.workspace)``, when the caller has it.
    detected_at : dict of int to int, optional
        :func:`detection_steps` of the log, when the caller has it.
    """
    truth = obstacles_of(log.scenario.workspace) if obstacles is None else obstacles
    first = detection_steps(log, truth) if detected_at is None else detected_at
    seen = {i for i, s in first.items() if step is None or s <= step}
    return ObstacleView(
        tuple(o for o in truth if o.index in seen),
        tuple(o for o in truth if o.index not in seen),
        log.scenario.obstacles_known,
    )


def _shape(o: Obstacle, s: float) -> Any:
    if o.cell is not None:
        return Rectangle((o.cell[0] * s, o.cell[1] * s), s, s)
    return MplPolygon(list(o.geometry.exterior.coords), closed=True)


def _draw_obstacles(ax: Any, log: MissionLog, view: ObstacleView) -> list[Any]:
    """Draw ``view``'s obstacles in their two styles; return the collections drawn."""
    ws = log.scenario.workspace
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


def _colors(log: MissionLog) -> dict[str, str]:
    return {r.id: ROBOT_COLORS[i % len(ROBOT_COLORS)] for i, r in enumerate(log.scenario.robots)}


def _draw_goals(ax: Any, log: MissionLog) -> list[Any]:
    ws = log.scenario.workspace
    drawn = []
    for g in list(log.scenario.goals) + list(log.scenario.final_goals):
        for c in g.cells:
            x, y = ws.center(c)
            drawn += ax.plot(x, y, "D", color="gold", mec="k", ms=9, zorder=6)
    return drawn


def _save(fig: Any, path: Path) -> None:
    try:
        fmt = path.suffix.lstrip(".") or "png"
        write_atomic(path, lambda fh: fig.savefig(fh, dpi=100, format=fmt))
    finally:
        plt.close(fig)


def _axes(log: MissionLog, view: ObstacleView | None, ax: Any = None) -> tuple[Any, Any]:
    """Draw the map: grid, regions, the obstacles of ``view`` (none if None) and the goals."""
    ws = log.scenario.workspace
    if ax is None:
        size = min(10.0, 3.5 + 0.35 * max(ws.cols, ws.rows))
        fig, ax = plt.subplots(figsize=(size, size * ws.rows / ws.cols))
    else:
        fig = ax.figure
    draw_workspace(ax, ws.with_obstacles(), show_labels=False)
    if view is not None:
        _draw_obstacles(ax, log, view)
    _draw_goals(ax, log)
    return fig, ax


def paths_figure(log: MissionLog) -> Figure:
    """Return the figure of the robots' final paths (thesis Fig. 4.7) and sensor ranges.

    Obstacles no robot detected during the run are drawn apart from the detected ones.
    """
    view = obstacle_view(log)
    fig, ax = _axes(log, view)
    colors = _colors(log)
    for r in log.scenario.robots:
        traj = log.robots[r.id].trajectory
        xs = [row[1] for row in traj]
        ys = [row[2] for row in traj]
        ax.plot(xs, ys, "-", color=colors[r.id], lw=2, label=r.id, zorder=5)
        ax.plot(xs[0], ys[0], "o", color=colors[r.id], ms=11, mec="k", zorder=7)
        ax.add_patch(
            plt.Circle(
                (xs[-1], ys[-1]), r.sensor_range, fill=False, ls="--", color=colors[r.id], zorder=4
            )
        )
    handles, _ = ax.get_legend_handles_labels()
    handles += _legend_handles(view.labels(undetected=LABEL_NEVER))
    ax.legend(handles=handles, loc="upper right", fontsize=8)
    ax.set_title(f"{log.scenario.name}: final paths")
    return fig


def plot_paths(log: MissionLog, path: Path) -> None:
    """Save :func:`paths_figure` (thesis Fig. 4.7) as ``path``."""
    _save(paths_figure(log), path)


def plot_trust(log: MissionLog, path: Path) -> None:
    """Trust in every robot over time, faults (x) and re-assignments (dotted lines)."""
    fig, ax = plt.subplots(figsize=(8, 4))
    colors = _colors(log)
    for r in log.scenario.robots:
        series = log.robots[r.id].trust
        ax.plot([s for s, _ in series], [t for _, t in series], color=colors[r.id], label=r.id)
    for e in log.events:
        if e["type"] == "fault":
            values = dict((s, t) for s, t in log.robots[e["robot"]].trust)
            after = [t for s, t in sorted(values.items()) if s >= e["step"]]
            ax.plot(e["step"], after[0] if after else 0, "kx", ms=10, mew=2)
        elif e["type"] == "reassignment":
            ax.axvline(e["step"], color="0.5", ls=":", lw=1)
        elif e["type"] == "human_plan_start":
            ax.axvline(e["step"], color=colors[e["robot"]], ls="--", lw=0.8, alpha=0.6)
    ax.set_xlabel("time step")
    ax.set_ylabel("trust")
    ax.set_ylim(0, 1.05)
    ax.legend(fontsize=8)
    ax.set_title(f"{log.scenario.name}: trust (x fault, : re-assignment, -- human plan)")
    fig.tight_layout()
    _save(fig, path)


def _key_steps(log: MissionLog, count: int = 4) -> list[int]:
    kinds = ("human_plan_start", "fault", "reassignment", "supervisor", "goal_reached")
    steps = sorted({e["step"] for e in log.events if e["type"] in kinds})
    if len(steps) > count:
        idx = [round(i * (len(steps) - 1) / (count - 1)) for i in range(count)]
        steps = [steps[i] for i in idx]
    while len(steps) < count:
        steps.append(log.steps * (len(steps) + 1) // count)
    return sorted(set(steps))[:count]


def _draw_at(ax: Any, log: MissionLog, step: int, view: ObstacleView) -> None:
    _axes(log, view, ax)
    colors = _colors(log)
    for r in log.scenario.robots:
        traj = [
            row for row in log.robots[r.id].trajectory if row[0] <= step * log.scenario.dt + 1e-9
        ]
        if not traj:
            continue
        xs = [row[1] for row in traj]
        ys = [row[2] for row in traj]
        ax.plot(xs, ys, "-", color=colors[r.id], lw=1.5, zorder=5)
        ax.plot(xs[-1], ys[-1], "o", color=colors[r.id], ms=9, mec="k", zorder=7)
        ax.add_patch(
            plt.Circle(
                (xs[-1], ys[-1]),
                r.sensor_range,
                fill=False,
                ls="--",
                color=colors[r.id],
                lw=0.7,
                zorder=4,
            )
        )
    ax.set_title(f"step {step}", fontsize=9)


def snapshots_figure(log: MissionLog, steps: Sequence[int] | None = None) -> Figure:
    """Return the panels at key moments of the run (thesis Fig. 4.6).

    Parameters
    ----------
    log : MissionLog
    steps : sequence of int, optional
        Simulation steps of the panels; by default up to four key moments (human plans,
        faults, re-assignments, supervisor calls, goals reached).

    Each panel shows the obstacles detected by its step apart from those not detected yet;
    one legend below the panels names the styles.
    """
    steps = list(_key_steps(log) if steps is None else steps)
    truth = obstacles_of(log.scenario.workspace)
    first = detection_steps(log, truth)
    fig, axes = plt.subplots(1, len(steps), figsize=(4 * len(steps), 4.6), squeeze=False)
    labels: list[str] = []
    for ax, step in zip(axes[0], steps, strict=True):
        view = obstacle_view(log, step, truth, first)
        _draw_at(ax, log, step, view)
        labels += [lab for lab in view.labels() if lab not in labels]
    fig.suptitle(f"{log.scenario.name}: key moments")
    if labels:
        fig.legend(
            handles=_legend_handles(labels), loc="lower center", ncol=len(labels), fontsize=8
        )
    fig.tight_layout(rect=(0.0, 0.05 if labels else 0.0, 1.0, 1.0))
    return fig


def plot_snapshots(log: MissionLog, path: Path) -> None:
    """Save :func:`snapshots_figure` (thesis Fig. 4.6) as ``path``."""
    _save(snapshots_figure(log), path)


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


def animation_frames(log: MissionLog, frames: int = 80) -> AnimationFrames:
    """Return the frames of the animation of the whole run.

    The map is drawn once by matplotlib; the obstacles are drawn again (blitted) only when
    the team's detected set changes, and the robots (trail, position, sensor range) are
    drawn on copies of that picture with Pillow, which keeps long runs quick.
    """
    from matplotlib.colors import to_rgb
    from PIL import Image, ImageDraw

    ws = log.scenario.workspace
    truth = obstacles_of(ws)
    first = detection_steps(log, truth)
    total = max(1, log.steps)
    steps = sorted({round(i * total / (frames - 1)) for i in range(frames)})
    views = [obstacle_view(log, step, truth, first) for step in steps]
    labels: list[str] = []
    for view in views:
        labels += [lab for lab in view.labels() if lab not in labels]
    size = min(6.0, 3.0 + 0.25 * max(ws.cols, ws.rows))
    extra = 0.35 if labels else 0.0
    fig, ax = plt.subplots(figsize=(size, size * ws.rows / ws.cols + extra), dpi=80)
    try:
        draw_workspace(ax, ws.with_obstacles(), show_labels=False)
        goals = _draw_goals(ax, log)  # drawn again over the obstacles of each frame
        for line in goals:
            line.set_animated(True)
        ax.set_title(f"{log.scenario.name}")
        if labels:
            fig.legend(
                handles=_legend_handles(labels), loc="lower center", ncol=len(labels), fontsize=7
            )
            fig.subplots_adjust(bottom=0.1 + extra / (size + extra))
        fig.canvas.draw()
        canvas: Any = fig.canvas
        base = canvas.copy_from_bbox(fig.bbox)
        backgrounds: list[Any] = []
        last: tuple[int, ...] | None = None
        for view in views:
            key = tuple(o.index for o in view.detected)
            if key != last:
                canvas.restore_region(base)
                drawn = _draw_obstacles(ax, log, view)
                for artist in drawn:
                    artist.set_animated(True)
                for artist in drawn + goals:
                    ax.draw_artist(artist)
                for artist in drawn:
                    artist.remove()
                image = Image.fromarray(np.asarray(canvas.buffer_rgba())).convert("RGB")
                last = key
            backgrounds.append(image)
        height = backgrounds[0].height
        to_data = ax.transData.transform

        def to_pixel(points: np.ndarray) -> np.ndarray:
            px = np.array(to_data(np.asarray(points, dtype=float).reshape(-1, 2)))
            px[:, 1] = height - px[:, 1]
            return px

        scale = abs(to_data((1.0, 0.0))[0] - to_data((0.0, 0.0))[0])
    finally:
        plt.close(fig)
    colors = {rid: tuple(int(255 * v) for v in to_rgb(c)) for rid, c in _colors(log).items()}
    tracks = {}
    for r in log.scenario.robots:
        traj = np.array(log.robots[r.id].trajectory)
        tracks[r.id] = (traj[:, 0], to_pixel(traj[:, 1:3]), r.sensor_range * scale)
    images = []
    for step, background in zip(steps, backgrounds, strict=True):
        frame = background.copy()
        pen = ImageDraw.Draw(frame)
        for rid, (times, px, ring) in tracks.items():
            n = int(np.searchsorted(times, step * log.scenario.dt + 1e-9, side="right"))
            pts = [tuple(p) for p in px[: max(n, 1)]]
            if len(pts) > 1:
                pen.line(pts, fill=colors[rid], width=2)
            x, y = pts[-1]
            pen.ellipse([x - ring, y - ring, x + ring, y + ring], outline=colors[rid], width=1)
            pen.ellipse([x - 6, y - 6, x + 6, y + 6], fill=colors[rid], outline=(0, 0, 0))
        pen.text((8, 8), f"step {step}", fill=(0, 0, 0))
        images.append(frame)
    return AnimationFrames(steps, images, to_pixel)


def animate(log: MissionLog, path: Path, frames: int = 80) -> None:
    """Write an animated GIF of the whole run (the frames of :func:`animation_frames`)."""
    images = animation_frames(log, frames).images
    write_atomic(
        path,
        lambda fh: images[0].save(
            fh, format="GIF", save_all=True, append_images=images[1:], duration=100, loop=0
        ),
    )


def save_figures(log: MissionLog, out: Path, animation: bool = True) -> list[Path]:
    """Save paths.png, trust.png, snapshots.png and (optionally) run.gif in ``out``."""
    written = [out / "paths.png", out / "trust.png", out / "snapshots.png"]
    plot_paths(log, written[0])
    plot_trust(log, written[1])
    plot_snapshots(log, written[2])
    if animation:
        animate(log, out / "run.gif")
        written.append(out / "run.gif")
    return written
