"""Figures of the AUV studies (matplotlib, Agg backend; a leaf module).

Each function writes one PNG and returns its path.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from hri_formal.auv.currents import BandCurrent  # noqa: E402
from hri_formal.auv.missions import MissionResult  # noqa: E402
from hri_formal.auv.obstacles import BoxObstacle, ObstacleResult  # noqa: E402
from hri_formal.core.files import write_atomic  # noqa: E402

__all__ = [
    "plot_path_3d",
    "plot_depth",
    "plot_inputs",
    "plot_mode_time",
    "plot_mode_position",
    "plot_utilization",
    "plot_obstacle_route",
    "plot_plan_view",
    "mission_figures",
]


def _save(fig: plt.Figure, path: Path) -> Path:
    try:
        fig.tight_layout()
        fmt = path.suffix.lstrip(".") or "png"
        write_atomic(path, lambda fh: fig.savefig(fh, dpi=110, format=fmt))
    finally:
        plt.close(fig)
    return path


def plot_path_3d(res: MissionResult, path: Path, title: str = "") -> Path:
    """3-D path with waypoints (x's), start (circle) and end (square), as Fig. 2.2."""
    fig = plt.figure(figsize=(7, 5))
    ax = fig.add_subplot(projection="3d")
    s = res.states
    ax.plot(s[:, 0], s[:, 1], s[:, 2], lw=1.2)
    w = res.waypoints
    ax.scatter(w[:, 0], w[:, 1], w[:, 2], marker="x", color="k", s=40, label="waypoints")
    ax.scatter(*s[0, :3], marker="o", color="g", s=40, label="start")
    ax.scatter(*s[-1, :3], marker="s", color="r", s=40, label="end")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m, down)")
    ax.invert_zaxis()
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title(title or f"{res.mode_name}: 3-D path")
    return _save(fig, path)


def plot_depth(res: MissionResult, path: Path) -> Path:
    """Depth over time, as Fig. 2.3a."""
    fig, ax = plt.subplots(figsize=(7, 3))
    ax.plot(res.t, res.states[:, 2])
    ax.invert_yaxis()
    ax.set_xlabel("t (s)")
    ax.set_ylabel("depth z (m)")
    ax.grid(alpha=0.3)
    return _save(fig, path)


def plot_inputs(res: MissionResult | ObstacleResult, path: Path) -> Path:
    """Fin angles and propeller speed over time, as Fig. 2.3b."""
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 4.5), sharex=True)
    a1.plot(res.t, np.degrees(res.inputs[:, 0]), label="alpha (stern plane)")
    a1.plot(res.t, np.degrees(res.inputs[:, 1]), label="beta (rudder)")
    a1.set_ylabel("deg")
    a1.legend(fontsize=8)
    a1.grid(alpha=0.3)
    a2.plot(res.t, res.inputs[:, 2], color="C2")
    a2.set_ylabel("rpm")
    a2.set_xlabel("t (s)")
    a2.grid(alpha=0.3)
    return _save(fig, path)


def _band_x(current: BandCurrent | None) -> tuple[float, float] | None:
    if current is None:
        return None
    return (current.center_x - 0.5 * current.width, current.center_x + 0.5 * current.width)


def plot_mode_time(res: MissionResult, path: Path) -> Path:
    """Mode over time (1 manual, 2 autonomous) with waypoint times, as Fig. 2.6a."""
    fig, ax = plt.subplots(figsize=(7, 2.6))
    ax.step(res.t, res.mode, where="post")
    for t in res.reached_time_s:
        ax.axvline(t, ls="--", color="gray", lw=0.8)
    ax.set_yticks([1, 2], ["manual", "auto"])
    ax.set_xlabel("t (s)")
    ax.set_ylim(0.7, 2.3)
    return _save(fig, path)


def plot_mode_position(res: MissionResult, path: Path, current: BandCurrent | None = None) -> Path:
    """Mode against x position with the current band and waypoints, as Fig. 2.6b."""
    fig, ax = plt.subplots(figsize=(7, 2.6))
    ax.plot(res.states[:, 0], res.mode, ".", ms=2)
    band = _band_x(current)
    if band:
        for xb in band:
            ax.axvline(xb, color="C3", lw=2)
    for w in res.waypoints:
        ax.axvline(w[0], ls="--", color="gray", lw=0.8)
    ax.set_yticks([1, 2], ["manual", "auto"])
    ax.set_xlabel("x (m)")
    ax.set_ylim(0.7, 2.3)
    return _save(fig, path)


def plot_utilization(res: MissionResult, path: Path) -> Path:
    """Utilization ratio gamma over time (eq. 2.8)."""
    fig, ax = plt.subplots(figsize=(7, 2.6))
    ax.plot(res.t, res.gamma)
    ax.set_ylim(0, 1)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("utilization")
    ax.grid(alpha=0.3)
    return _save(fig, path)


def plot_plan_view(res: MissionResult, path: Path, current: BandCurrent | None = None) -> Path:
    """Top view coloured by mode, with the current band, as Figs. 2.4-2.5."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
    s = res.states
    man = res.mode == 1
    ax.plot(s[:, 0], s[:, 1], color="0.7", lw=0.8)
    ax.plot(s[man, 0], s[man, 1], ".", ms=2, color="C3", label="manual")
    ax.plot(s[~man, 0], s[~man, 1], ".", ms=2, color="C0", label="auto")
    band = _band_x(current)
    if band:
        ax.axvspan(*band, color="C1", alpha=0.15, label="current")
    ax.plot(res.waypoints[:, 0], res.waypoints[:, 1], "kx", label="waypoints")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(fontsize=8)
    return _save(fig, path)


def plot_obstacle_route(res: ObstacleResult, obstacles: Sequence[BoxObstacle], path: Path) -> Path:
    """Top view with obstacles, requests (stars) and operator waypoints (triangles), Fig. 3.2."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
    s = res.states
    ax.plot(s[:, 0], s[:, 1], lw=1.0)
    for ob in obstacles:
        x0, y0, x1, y1 = ob.bounds
        ax.add_patch(plt.Rectangle((x0, y0), x1 - x0, y1 - y0, color="k", alpha=0.6))
    ax.plot(res.waypoints[:, 0], res.waypoints[:, 1], "kx", label="waypoints")
    for i, r in enumerate(res.requests):
        ax.plot(*r.position, "r*", ms=10, label="request" if i == 0 else None)
        for j, d in enumerate(r.detour):
            ax.plot(*d, "g^", label="operator waypoint" if (i == 0 and j == 0) else None)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(fontsize=8)
    return _save(fig, path)


def mission_figures(
    res: MissionResult, out: Path, current: BandCurrent | None = None, prefix: str = ""
) -> list[Path]:
    """All the figures of one mission into ``out``; returns their paths."""
    out.mkdir(parents=True, exist_ok=True)
    p = prefix
    files = [
        plot_path_3d(res, out / f"{p}path3d.png"),
        plot_plan_view(res, out / f"{p}plan.png", current),
        plot_depth(res, out / f"{p}depth.png"),
        plot_inputs(res, out / f"{p}inputs.png"),
        plot_utilization(res, out / f"{p}utilization.png"),
    ]
    if res.mode_name == "collaborative":
        files.append(plot_mode_time(res, out / f"{p}mode_time.png"))
        files.append(plot_mode_position(res, out / f"{p}mode_position.png", current))
    return files
