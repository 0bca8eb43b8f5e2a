"""Figures of a mission run: final paths (Fig. 4.7), trust (Fig. 4.8), snapshots (Fig. 4.6), GIF.

A leaf module, like :mod:`hri_formal.plotting`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from hri_formal.mission.sim import MissionLog  # noqa: E402
from hri_formal.plotting import ROBOT_COLORS, draw_workspace  # noqa: E402

__all__ = ["plot_paths", "plot_trust", "plot_snapshots", "animate", "save_figures"]


def _colors(log: MissionLog) -> dict[str, str]:
    return {r.id: ROBOT_COLORS[i % len(ROBOT_COLORS)] for i, r in enumerate(log.scenario.robots)}


def _draw_goals(ax: Any, log: MissionLog) -> None:
    ws = log.scenario.workspace
    for g in list(log.scenario.goals) + list(log.scenario.final_goals):
        for c in g.cells:
            x, y = ws.center(c)
            ax.plot(x, y, "D", color="gold", mec="k", ms=9, zorder=6)


def _save(fig: Any, path: Path) -> None:
    tmp = path.with_name(f".{path.name}.tmp{path.suffix}")
    fig.savefig(tmp, dpi=100)
    tmp.replace(path)
    plt.close(fig)


def _axes(log: MissionLog, ax: Any = None) -> tuple[Any, Any]:
    ws = log.scenario.workspace
    if ax is None:
        size = min(10.0, 3.5 + 0.35 * max(ws.cols, ws.rows))
        fig, ax = plt.subplots(figsize=(size, size * ws.rows / ws.cols))
    else:
        fig = ax.figure
    draw_workspace(ax, ws, show_labels=False)
    _draw_goals(ax, log)
    return fig, ax


def plot_paths(log: MissionLog, path: Path) -> None:
    """Plot the final paths of the robots (thesis Fig. 4.7) and their sensor ranges."""
    fig, ax = _axes(log)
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
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"{log.scenario.name}: final paths")
    _save(fig, path)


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


def _draw_at(ax: Any, log: MissionLog, step: int) -> None:
    _axes(log, ax)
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


def plot_snapshots(log: MissionLog, path: Path) -> None:
    """Panels at key moments of the run (thesis Fig. 4.6)."""
    steps = _key_steps(log)
    fig, axes = plt.subplots(1, len(steps), figsize=(4 * len(steps), 4.2))
    for ax, step in zip(list(axes) if len(steps) > 1 else [axes], steps, strict=True):
        _draw_at(ax, log, step)
    fig.suptitle(f"{log.scenario.name}: key moments")
    fig.tight_layout()
    _save(fig, path)


def animate(log: MissionLog, path: Path, frames: int = 80) -> None:
    """Write an animated GIF of the whole run.

    The workspace is drawn once by matplotlib; the robots (trail, position, sensor range)
    are drawn on copies of that picture with Pillow, which keeps long runs quick.
    """
    from matplotlib.colors import to_rgb
    from PIL import Image, ImageDraw

    ws = log.scenario.workspace
    size = min(6.0, 3.0 + 0.25 * max(ws.cols, ws.rows))
    fig, ax = plt.subplots(figsize=(size, size * ws.rows / ws.cols), dpi=80)
    _axes(log, ax)
    ax.set_title(f"{log.scenario.name}")
    fig.canvas.draw()
    rgba = np.asarray(fig.canvas.buffer_rgba())  # type: ignore[attr-defined]
    background = Image.fromarray(rgba).convert("RGB")
    height = background.height
    to_px = ax.transData.transform
    scale = abs(to_px((1.0, 0.0))[0] - to_px((0.0, 0.0))[0])
    plt.close(fig)
    colors = {rid: tuple(int(255 * v) for v in to_rgb(c)) for rid, c in _colors(log).items()}
    total = max(1, log.steps)
    steps = sorted({round(i * total / (frames - 1)) for i in range(frames)})
    tracks = {}
    for r in log.scenario.robots:
        traj = np.array(log.robots[r.id].trajectory)
        px = to_px(traj[:, 1:3])
        px[:, 1] = height - px[:, 1]
        tracks[r.id] = (traj[:, 0], px, r.sensor_range * scale)
    images = []
    for step in steps:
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
    tmp = path.with_name(f".{path.name}.tmp.gif")
    images[0].save(tmp, save_all=True, append_images=images[1:], duration=100, loop=0)
    tmp.replace(path)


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
