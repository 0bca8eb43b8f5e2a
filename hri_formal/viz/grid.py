"""Figures of grid plans: the workspace with labels, obstacles, regions, goals and paths.

:func:`plan_figure` draws ``plan.png`` from a ``plan.json`` document alone (it carries the
scenario as read, ``scenario_data``), so ``hri figures`` can draw it again later. Every
mark has a legend entry; cell labels are written only where they stay legible and never
over hatching; region names go on a region cell free of markers; paths that share cells
are drawn side by side (each robot's line offset a little) and the lasso's loop is drawn
as a closed dashed loop with arrows.

A leaf module: nothing in the library imports it. Uses matplotlib's Agg backend, so it
works without a screen.
"""

from __future__ import annotations

from collections.abc import Collection, Hashable, Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import FancyArrowPatch, Patch, Rectangle  # noqa: E402
from matplotlib.patches import Polygon as MplPolygon  # noqa: E402

from hri_formal.core.files import write_atomic  # noqa: E402
from hri_formal.core.workspace import Cell, Workspace  # noqa: E402

__all__ = [
    "ROBOT_COLORS",
    "REGION_COLORS",
    "draw_workspace",
    "workspace_handles",
    "draw_path",
    "plan_figure",
    "plan_figure_file",
    "save_figure",
    "figure_size",
]

ROBOT_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:pink")
REGION_COLORS = ("#cfe8ff", "#ffe3c4", "#d8f5d0", "#f1d8f5", "#fff6b0")
OBSTACLE_STYLE: dict[str, Any] = {"facecolor": "#d9d9d9", "edgecolor": "0.4", "hatch": "xx"}
RISKY_STYLE: dict[str, Any] = {"facecolor": "#f6c9c9", "edgecolor": "0.4", "hatch": ".."}
POLYGON_STYLE: dict[str, Any] = {"facecolor": "0.25", "alpha": 0.85}
# A cell label needs this many points of cell width to be read (5 pt type, "x10y10").
_LABEL_POINTS = 24.0


def figure_size(ws: Workspace, scale: float = 0.12, base: float = 4.0) -> tuple[float, float]:
    """Return a figure size (inches) for a map of ``ws``, at most 12 inches wide."""
    size = min(12.0, base + scale * max(ws.cols, ws.rows))
    return size, size * ws.rows / ws.cols + 0.6


def _cell_points(ax: Axes, ws: Workspace) -> float:
    """Return the width of one cell in points on ``ax``."""
    fig: Any = ax.figure
    width_in = fig.get_figwidth() * ax.get_position().width
    return 72.0 * width_in / ws.cols


def draw_workspace(
    ax: Axes,
    ws: Workspace,
    show_labels: bool | None = None,
    busy: Collection[Cell] = (),
) -> None:
    """Draw the grid, obstacle cells (hatched), risky cells, polygons and regions.

    Parameters
    ----------
    ax : matplotlib Axes
    ws : Workspace
    show_labels : bool, optional
        Write each free cell's proposition (``x3y4``); by default only when a cell is wide
        enough on the figure for the label to be read. Never over obstacle hatching or on
        ``busy`` cells.
    busy : collection of Cell
        Cells with markers (starts, goals): no cell label there, and a region's name goes
        on another of its cells when it can.
    """
    s = ws.cell_size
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
    busy = set(busy)
    for i, (name, cells) in enumerate(sorted(ws.regions.items())):
        color = REGION_COLORS[i % len(REGION_COLORS)]
        for c in cells:
            ax.add_patch(Rectangle((c[0] * s, c[1] * s), s, s, color=color, zorder=1))
        free = sorted(cells - busy - ws.obstacles, key=lambda c: (-c[1], c[0]))
        at = free[0] if free else sorted(cells, key=lambda c: (-c[1], c[0]))[0]
        ax.text(
            (at[0] + 0.5) * s,
            (at[1] + 0.92) * s,
            name,
            ha="center",
            va="top",
            fontsize=7,
            zorder=8,
            bbox={"boxstyle": "round,pad=0.15", "fc": color, "ec": "0.5", "lw": 0.4},
        )
    for c in ws.obstacles:
        style = RISKY_STYLE if c in ws.risky else OBSTACLE_STYLE
        ax.add_patch(Rectangle((c[0] * s, c[1] * s), s, s, lw=0.4, zorder=2, **style))
    for poly in ws.obstacle_polygons:
        ax.add_patch(MplPolygon(list(poly.exterior.coords), closed=True, zorder=3, **POLYGON_STYLE))
    if show_labels is None:
        show_labels = _cell_points(ax, ws) >= _LABEL_POINTS
    if show_labels:
        for c in ws.cells():
            if c in ws.obstacles or c in busy:
                continue
            ax.text(
                (c[0] + 0.05) * s,
                (c[1] + 0.05) * s,
                f"x{c[0]}y{c[1]}",
                fontsize=5,
                color="0.45",
                zorder=4,
            )


def workspace_handles(ws: Workspace) -> list[Any]:
    """Return legend handles for the obstacle kinds and regions that ``ws`` has."""
    handles: list[Any] = []
    if ws.obstacles - ws.risky:
        handles.append(Patch(label="obstacle cell", lw=0.4, **OBSTACLE_STYLE))
    if ws.risky:
        handles.append(Patch(label="risky cell (partly free)", lw=0.4, **RISKY_STYLE))
    if ws.obstacle_polygons:
        handles.append(Patch(label="obstacle (true shape)", **POLYGON_STYLE))
    if ws.regions:
        handles.append(
            Patch(facecolor=REGION_COLORS[0], edgecolor="0.5", lw=0.4, label="region (named)")
        )
    return handles


def draw_path(
    ax: Axes,
    ws: Workspace,
    path: Sequence[Hashable],
    loop_start: int,
    color: str,
    label: str,
    offset: tuple[float, float] = (0.0, 0.0),
) -> None:
    """Draw a plan's path through cell midpoints (shifted by ``offset`` metres).

    The prefix is a solid line from the start (a circle with the robot's name) to the loop;
    the loop, ``path[loop_start:]`` and back to ``path[loop_start]``, is a dashed closed
    line with arrows, entered at a ring. A plan that stays put at its end ends in a square.
    """
    dx, dy = offset
    pts = [(x + dx, y + dy) for x, y in (ws.center(c) for c in path)]  # type: ignore[arg-type]
    prefix = pts[: loop_start + 1]
    if len(prefix) > 1:
        xs, ys = zip(*prefix, strict=True)
        ax.plot(xs, ys, "-", color=color, lw=2, alpha=0.85, zorder=5, solid_capstyle="round")
    loop = pts[loop_start:] + [pts[loop_start]]
    moving = len({path[i] for i in range(loop_start, len(path))}) > 1
    if moving:
        lx, ly = zip(*loop, strict=True)
        ax.plot(lx, ly, "--", color=color, lw=1.6, alpha=0.9, zorder=5)
        for a, b in zip(loop, loop[1:], strict=False):
            if a == b:
                continue
            mid = ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)
            ax.add_patch(
                FancyArrowPatch(
                    a, mid, arrowstyle="-|>", mutation_scale=9, color=color, lw=0, zorder=6
                )
            )
        ax.plot(*pts[loop_start], "o", mfc="none", mec=color, mew=2, ms=12, zorder=6)
    else:
        ax.plot(*pts[-1], "s", color=color, mec="k", ms=6, zorder=6)
    ax.plot(*pts[0], "o", color=color, mec="k", ms=11, zorder=7)
    ax.text(*pts[0], label, color="white", ha="center", va="center", fontsize=6, zorder=8)


def _goals(scenario: Any, robot_id: str, assigned: Sequence[Any]) -> tuple[list[Any], list[Any]]:
    """Return a robot's reach and final goals from its ``plan.json`` assignment."""
    robot = scenario.robot(robot_id)
    by_json = {repr(g.to_json()): g for g in (*scenario.goals, *scenario.final_goals)}
    finals = {g.prop for g in scenario.final_goals}
    given = [by_json[repr(j)] for j in assigned if repr(j) in by_json]
    reach = list(robot.goals) + [g for g in given if g.prop not in finals]
    final = list(robot.final_goals) + [g for g in given if g.prop in finals]
    return reach, final


def plan_figure(doc: Mapping[str, Any], title: str | None = None) -> Figure:
    """Return the figure of a team plan from its ``plan.json`` document.

    Parameters
    ----------
    doc : mapping
        A ``plan.json`` document with its ``scenario_data``.
    title : str, optional
        Defaults to the scenario's name and status.

    Marks: each robot's start (circle with its name), its path (solid), the loop of its
    lasso (dashed, arrows, entered at a ring) or where it stays (square), its goals
    (diamonds) and final goals (stars) in its colour; obstacle, risky and region cells.
    """
    from hri_formal.scenario.load import scenario_from_dict

    sc = scenario_from_dict(doc["scenario_data"], source="plan.json: scenario_data")
    ws = sc.workspace
    n = len(sc.robots)
    colors = {r.id: ROBOT_COLORS[i % len(ROBOT_COLORS)] for i, r in enumerate(sc.robots)}
    marks: dict[str, tuple[list[Any], list[Any]]] = {
        r.id: _goals(sc, r.id, doc.get("assignment", {}).get(r.id, [])) for r in sc.robots
    }
    busy = {r.start for r in sc.robots}
    for reach, final in marks.values():
        busy |= {c for g in reach + final for c in g.cells}
    width, height = figure_size(ws)
    fig, ax = plt.subplots(figsize=(width + 2.6, height))
    fig.subplots_adjust(left=0.08, right=width / (width + 2.6), bottom=0.08, top=0.92)
    draw_workspace(ax, ws, busy=busy)
    spread = 0.22 * ws.cell_size
    handles: list[Any] = []
    for i, r in enumerate(sc.robots):
        color = colors[r.id]
        shift = spread * (i - (n - 1) / 2) / max(1, n - 1) if n > 1 else 0.0
        entry = doc["robots"].get(r.id, {})
        if "path" in entry:
            path = [tuple(c) for c in entry["path"]]
            draw_path(ax, ws, path, entry["loop_start"], color, r.id, (shift, shift))
            from hri_formal.planning.report import moves_text

            text = moves_text(entry)
        else:
            cx, cy = ws.center(r.start)
            ax.plot(cx, cy, "o", color=color, mec="k", ms=11, zorder=7)
            ax.text(cx, cy, "!", color="white", ha="center", va="center", zorder=8)
            text = entry.get("status", "no plan").replace("_", " ")
        handles.append(Line2D([], [], color=color, lw=2, label=f"{r.id}: {text}"))
        reach, final = marks[r.id]
        for goals, marker in ((reach, "D"), (final, "*")):
            for g in goals:
                for c in g.cells:
                    ax.plot(*ws.center(c), marker, color=color, mec="k", ms=10, zorder=7)
    k = "0.3"
    handles += [
        Line2D([], [], marker="o", color=k, mec="k", ms=9, ls="none", label="start"),
        Line2D([], [], marker="D", color=k, mec="k", ms=8, ls="none", label="goal"),
        Line2D([], [], marker="*", color=k, mec="k", ms=11, ls="none", label="final goal"),
        Line2D([], [], color=k, lw=2, label="path to the loop"),
        Line2D([], [], color=k, lw=1.6, ls="--", label="loop, repeated for ever"),
        Line2D([], [], marker="o", mfc="none", mec=k, mew=2, ms=10, ls="none", label="loop entry"),
        Line2D([], [], marker="s", color=k, mec="k", ms=6, ls="none", label="stays here"),
    ]
    handles += workspace_handles(ws)
    ax.legend(
        handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8, frameon=False
    )
    ax.set_title(title or f"{sc.name}: {doc.get('status', '')}")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return fig


def save_figure(fig: Figure, path: Path, dpi: int = 110) -> Path:
    """Save ``fig`` as ``path`` (format from the suffix) through a temporary file; close it."""
    fmt = path.suffix.lstrip(".") or "png"
    try:
        write_atomic(path, lambda fh: fig.savefig(fh, dpi=dpi, format=fmt, bbox_inches="tight"))
    finally:
        plt.close(fig)
    return path


def plan_figure_file(doc: Mapping[str, Any], out: Path, fmt: str = "png") -> Path:
    """Save :func:`plan_figure` of ``doc`` as ``out/plan.FMT``; return the file."""
    return save_figure(plan_figure(doc), out / f"plan.{fmt}")
