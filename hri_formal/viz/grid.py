"""Figures: the workspace grid with labels, obstacles and robot paths.

A leaf module: nothing in the library imports it. Uses matplotlib's Agg backend, so it
works without a screen.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.patches import Polygon as MplPolygon  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

from hri_formal.core.files import write_atomic  # noqa: E402
from hri_formal.core.workspace import Workspace  # noqa: E402
from hri_formal.planning.team import TeamPlan, robot_goals  # noqa: E402

__all__ = ["draw_workspace", "draw_path", "plot_team_plan", "ROBOT_COLORS"]

ROBOT_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:pink")


def draw_workspace(ax: Axes, ws: Workspace, show_labels: bool | None = None) -> None:
    """Draw the grid, obstacle cells (hatched, 'X'), risky cells, polygons and regions.

    Parameters
    ----------
    ax : matplotlib Axes
    ws : Workspace
    show_labels : bool, optional
        Write each cell's proposition; by default only on grids of at most 12 x 12.
    """
    s = ws.cell_size
    if show_labels is None:
        show_labels = ws.cols <= 12 and ws.rows <= 12
    ax.set_xlim(0, ws.cols * s)
    ax.set_ylim(0, ws.rows * s)
    ax.set_aspect("equal")
    step = max(1, max(ws.cols, ws.rows) // 20)
    ax.set_xticks([x * s for x in range(0, ws.cols + 1, step)])
    ax.set_yticks([y * s for y in range(0, ws.rows + 1, step)])
    if max(ws.cols, ws.rows) <= 60:
        for x in range(ws.cols + 1):
            ax.axvline(x * s, color="0.85", lw=0.5, zorder=0)
        for y in range(ws.rows + 1):
            ax.axhline(y * s, color="0.85", lw=0.5, zorder=0)
    palette = ["#cfe8ff", "#ffe3c4", "#d8f5d0", "#f1d8f5", "#fff6b0"]
    for i, (name, cells) in enumerate(sorted(ws.regions.items())):
        for c in cells:
            ax.add_patch(
                Rectangle((c[0] * s, c[1] * s), s, s, color=palette[i % len(palette)], zorder=1)
            )
        cx = sum(c[0] for c in cells) / len(cells)
        cy = sum(c[1] for c in cells) / len(cells)
        ax.text((cx + 0.5) * s, (cy + 0.5) * s, name, ha="center", va="center", fontsize=7)
    for c in ws.obstacles:
        risky = c in ws.risky
        ax.add_patch(
            Rectangle(
                (c[0] * s, c[1] * s),
                s,
                s,
                facecolor="#f6c9c9" if risky else "#d9d9d9",
                edgecolor="0.4",
                lw=0.4,
                hatch="xx" if not risky else "..",
                zorder=2,
            )
        )
    for poly in ws.obstacle_polygons:
        ax.add_patch(
            MplPolygon(list(poly.exterior.coords), closed=True, color="0.25", alpha=0.85, zorder=3)
        )
    if show_labels:
        for c in ws.cells():
            ax.text(
                (c[0] + 0.05) * s,
                (c[1] + 0.05) * s,
                f"x{c[0]}y{c[1]}",
                fontsize=5,
                color="0.5",
                zorder=4,
            )


def draw_path(
    ax: Axes,
    ws: Workspace,
    path: Sequence[Hashable],
    loop_start: int,
    color: str,
    label: str,
) -> None:
    """Draw a plan's path through cell midpoints, its start (circle) and its loop."""
    pts = [ws.center(c) for c in path]  # type: ignore[arg-type]
    xs, ys = zip(*pts, strict=True)
    ax.plot(xs, ys, "-", color=color, lw=2, label=label, zorder=5)
    ax.plot(xs[0], ys[0], "o", color=color, ms=10, zorder=6)
    ax.text(xs[0], ys[0], label, color="white", ha="center", va="center", fontsize=6, zorder=7)
    if len(path) - loop_start > 1:
        lx, ly = zip(*(pts[loop_start:] + [pts[loop_start]]), strict=True)
        ax.plot(lx, ly, "--", color=color, lw=1.2, zorder=5)
    ax.plot(xs[-1], ys[-1], "s", color=color, ms=5, zorder=6)


def plot_team_plan(result: TeamPlan, path: Path, title: str | None = None) -> None:
    """Save the figure of a team plan: workspace, goals (diamonds) and every robot's path.

    Parameters
    ----------
    result : TeamPlan
    path : Path
        PNG file to write.
    title : str, optional
        Defaults to the scenario's name and status.
    """
    sc = result.scenario
    ws = sc.workspace
    size = min(12.0, 4.0 + 0.12 * max(ws.cols, ws.rows))
    fig, ax = plt.subplots(figsize=(size, size * ws.rows / ws.cols + 0.6))
    try:
        draw_workspace(ax, ws)
        colors: Mapping[str, str] = {
            r.id: ROBOT_COLORS[i % len(ROBOT_COLORS)] for i, r in enumerate(sc.robots)
        }
        for r in sc.robots:
            reach, final = robot_goals(sc, r.id, result.assignment)
            for g in reach + final:
                for c in g.cells:
                    cx, cy = ws.center(c)
                    marker = "D" if g in reach else "*"
                    ax.plot(cx, cy, marker, color=colors[r.id], ms=9, mec="k", zorder=6)
            o = result.outcomes[r.id]
            if o.plan is not None:
                draw_path(ax, ws, o.plan.path, o.plan.loop_start, colors[r.id], r.id)
            else:
                cx, cy = ws.center(r.start)
                ax.plot(cx, cy, "o", color=colors[r.id], ms=10, zorder=6)
                ax.text(cx, cy, "!", color="white", ha="center", va="center", zorder=7)
        ax.set_title(title or f"{sc.name}: {result.status}")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        fig.tight_layout()
        write_atomic(path, lambda fh: fig.savefig(fh, dpi=110, format="png"))
    finally:
        plt.close(fig)
