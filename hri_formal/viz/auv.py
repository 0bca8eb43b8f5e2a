"""Figures of the AUV studies (matplotlib, Agg backend; a leaf module).

Each function writes one figure (the format from the file's suffix: png, svg or pdf) and
returns its path. They draw from the *recorded* outputs: a run's ``timeseries.json`` read
back as :class:`~hri_formal.auv.record.MissionSeries` or
:class:`~hri_formal.auv.record.ObstacleSeries`, and the studies' JSON documents, so
:func:`redraw_auv` (``hri figures``) draws the same figures again without simulating.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from hri_formal.auv.currents import BandCurrent  # noqa: E402
from hri_formal.auv.record import MissionSeries, ObstacleSeries  # noqa: E402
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
    "plot_cross_track",
    "plot_comparison",
    "plot_epsilon_study",
    "plot_mode_preference",
    "mission_figures",
    "plot_calibration",
    "plot_sensor_mode",
    "plot_obstacle_stages",
    "obstacle_figures",
    "redraw_auv",
    "AUV_OUTPUTS",
]


def _save(fig: plt.Figure, path: Path) -> Path:
    try:
        fig.tight_layout()
        fmt = path.suffix.lstrip(".") or "png"
        write_atomic(path, lambda fh: fig.savefig(fh, dpi=110, format=fmt))
    finally:
        plt.close(fig)
    return path


def plot_path_3d(res: MissionSeries, path: Path, title: str = "") -> Path:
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


def plot_depth(res: MissionSeries, path: Path) -> Path:
    """Depth over time, as Fig. 2.3a."""
    fig, ax = plt.subplots(figsize=(7, 3))
    ax.plot(res.t, res.states[:, 2])
    ax.invert_yaxis()
    ax.set_xlabel("t (s)")
    ax.set_ylabel("depth z (m)")
    ax.grid(alpha=0.3)
    return _save(fig, path)


def plot_inputs(res: MissionSeries | ObstacleSeries, path: Path) -> Path:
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


def plot_mode_time(res: MissionSeries, path: Path) -> Path:
    """Mode over time (1 manual, 2 autonomous) with waypoint times, as Fig. 2.6a."""
    fig, ax = plt.subplots(figsize=(7, 2.6))
    ax.step(res.t, res.mode, where="post")
    for t in res.reached_time_s:
        ax.axvline(t, ls="--", color="gray", lw=0.8)
    ax.set_yticks([1, 2], ["manual", "auto"])
    ax.set_xlabel("t (s)")
    ax.set_ylim(0.7, 2.3)
    return _save(fig, path)


def plot_mode_position(res: MissionSeries, path: Path, current: BandCurrent | None = None) -> Path:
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


def plot_utilization(res: MissionSeries, path: Path) -> Path:
    """Utilization ratio gamma over time (eq. 2.8)."""
    fig, ax = plt.subplots(figsize=(7, 2.6))
    ax.plot(res.t, res.gamma)
    ax.set_ylim(0, 1)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("utilization")
    ax.grid(alpha=0.3)
    return _save(fig, path)


def plot_plan_view(res: MissionSeries, path: Path, current: BandCurrent | None = None) -> Path:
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


def _draw_obstacles(ax: Any, res: ObstacleSeries, highlight: int | None = None) -> None:
    for i, ob in enumerate(res.obstacles):
        x0, y0, x1, y1 = ob.bounds
        color = "C3" if i == highlight else "k"
        ax.add_patch(plt.Rectangle((x0, y0), x1 - x0, y1 - y0, color=color, alpha=0.6))


def plot_obstacle_route(res: ObstacleSeries, path: Path) -> Path:
    """Top view with obstacles, requests (stars) and operator waypoints (triangles), Fig. 3.2."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
    s = res.states
    ax.plot(s[:, 0], s[:, 1], lw=1.0, label="path")
    _draw_obstacles(ax, res)
    ax.plot(res.waypoints[:, 0], res.waypoints[:, 1], "kx", label="waypoints")
    for i, r in enumerate(res.requests):
        ax.plot(*r["position"], "r*", ms=10, label="request" if i == 0 else None)
        for j, d in enumerate(r["detour"]):
            ax.plot(*d, "g^", label="operator waypoint" if (i == 0 and j == 0) else None)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(fontsize=8)
    return _save(fig, path)


def plot_sensor_mode(res: ObstacleSeries, path: Path) -> Path:
    """Forward sensor reading and mode against time, with the requests and the waypoints.

    Top: the reading :math:`r` (m, :math:`-r_S` with nothing in range) and the sensor
    range. Middle: the mode (stopped for the operator or autonomous). Bottom: the surge
    speed and the propeller speed, which is 0 rpm (not reversed) while stopped.
    """
    fig, (a1, a2, a3) = plt.subplots(
        3, 1, figsize=(8, 6.4), sharex=True, gridspec_kw={"height_ratios": [1.4, 0.8, 1.2]}
    )
    a1.plot(res.t, res.sensor, color="C0", lw=1.0, label="sensor reading r")
    a1.axhline(
        -res.sensor_range_m,
        color="0.5",
        ls=":",
        lw=1.0,
        label=f"nothing in range (-r_S = -{res.sensor_range_m:g} m)",
    )
    a1.axhline(0.0, color="k", lw=0.6)
    for i, r in enumerate(res.requests):
        for ax in (a1, a2, a3):
            ax.axvline(
                r["time_s"],
                color="C3",
                ls="--",
                lw=0.8,
                label="request" if (ax is a1 and i == 0) else None,
            )
    for t in res.reached_time_s:
        for ax in (a1, a2, a3):
            ax.axvline(t, color="0.6", ls="-", lw=0.6)
    a1.set_ylabel("r (m)")
    a1.set_ylim(-res.sensor_range_m * 1.1, 2.0)
    a1.legend(fontsize=7, loc="lower left")
    a1.grid(alpha=0.3)
    a2.step(res.t, res.mode, where="post", color="C3")
    a2.set_yticks([1, 2], ["stopped\n(operator)", "auto"])
    a2.set_ylim(0.7, 2.3)
    a3.plot(res.t, res.states[:, 6], color="C0", label="surge speed u (m/s)")
    a3.set_ylabel("u (m/s)")
    a4 = a3.twinx()
    a4.plot(res.t, res.inputs[:, 2], color="C2", lw=0.8, label="propeller (rpm)")
    a4.set_ylabel("rpm")
    a4.set_ylim(bottom=0)
    h1, l1 = a3.get_legend_handles_labels()
    h2, l2 = a4.get_legend_handles_labels()
    a3.legend(h1 + h2, l1 + l2, fontsize=7, loc="lower right")
    a3.set_xlabel("t (s)  (grey lines: waypoints reached)")
    a3.grid(alpha=0.3)
    return _save(fig, path)


def plot_obstacle_stages(res: ObstacleSeries, path: Path) -> Path:
    """Draw the stages of Fig. 3.2: one panel per path request and one of the whole route.

    Panel k shows the path travelled until the vehicle passed obstacle k (the next
    request, or the end), zoomed on the obstacle: the request point (star) with the
    sensor's beam at the request, where the operator's path arrived (circle) and the
    operator's waypoints (triangles). The last panel is the finished route.
    """
    reqs = list(res.requests)
    n = len(reqs) + 1
    cols = 2 if n > 1 else 1
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 4.2 * rows), squeeze=False)
    flat = axes.ravel()
    s = res.states
    letters = "abcdefghijklmnopqrstuvwxyz"
    for k, r in enumerate(reqs):
        ax = flat[k]
        t_end = reqs[k + 1]["time_s"] if k + 1 < len(reqs) else res.t[-1]
        upto = res.t <= t_end
        ax.plot(s[upto, 0], s[upto, 1], lw=1.0, color="C0", label="path")
        _draw_obstacles(ax, res, highlight=int(r["obstacle"]))
        ax.plot(res.waypoints[:, 0], res.waypoints[:, 1], "kx", label="route waypoints")
        i_req = int(np.searchsorted(res.t, r["time_s"]))
        psi = float(s[min(i_req, len(s) - 1), 5])
        px, py = r["position"]
        ax.plot(
            [px, px + res.sensor_range_m * math.cos(psi)],
            [py, py + res.sensor_range_m * math.sin(psi)],
            color="C1",
            lw=2,
            alpha=0.7,
            label=f"sensor beam ({res.sensor_range_m:g} m)",
        )
        ax.plot(px, py, "r*", ms=12, label=f"request, {r['distance_m']:.1f} m away")
        ax.plot(
            *r["answer_position"],
            "o",
            mfc="none",
            mec="C3",
            ms=8,
            label=f"path arrives ({r['speed_at_answer_mps']:.2f} m/s)",
        )
        det = np.array(r["detour"]).reshape(-1, 2)
        if len(det):
            ax.plot(det[:, 0], det[:, 1], "g^", ms=8, label="operator waypoints")
        ob = res.obstacles[int(r["obstacle"])]
        cx, cy = ob.center
        half = 45.0 + 0.5 * max(ob.size)
        ax.set_xlim(cx - half, cx + half)
        ax.set_ylim(cy - half, cy + half)
        ax.set_aspect("equal")
        ax.set_title(
            f"({letters[k]}) obstacle {int(r['obstacle']) + 1}: request at t = {r['time_s']:.0f} s",
            fontsize=9,
        )
        ax.legend(fontsize=6, loc="best")
        ax.grid(alpha=0.3)
    ax = flat[n - 1]
    ax.plot(s[:, 0], s[:, 1], lw=1.0, color="C0", label="path")
    _draw_obstacles(ax, res)
    ax.plot(res.waypoints[:, 0], res.waypoints[:, 1], "kx", label="route waypoints")
    for r in reqs:
        ax.plot(*r["position"], "r*", ms=9)
        det = np.array(r["detour"]).reshape(-1, 2)
        if len(det):
            ax.plot(det[:, 0], det[:, 1], "g^", ms=6)
    done = len(res.reached_time_s)
    ax.set_title(
        f"({letters[n - 1]}) the route: {done}/{len(res.waypoints)} waypoints, "
        f"{res.mission_time_s:.0f} s",
        fontsize=9,
    )
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=6, loc="best")
    for extra in flat[n:]:
        extra.set_visible(False)
    for a in flat[:n]:
        a.set_xlabel("x (m)")
        a.set_ylabel("y (m)")
    return _save(fig, path)


def obstacle_figures(res: ObstacleSeries, out: Path, fmt: str = "png") -> list[Path]:
    """Draw the obstacle study's figures: route, stages (Fig. 3.2), sensor and mode, inputs."""
    out.mkdir(parents=True, exist_ok=True)
    return [
        plot_obstacle_route(res, out / f"route.{fmt}"),
        plot_obstacle_stages(res, out / f"stages.{fmt}"),
        plot_sensor_mode(res, out / f"sensor_mode.{fmt}"),
        plot_inputs(res, out / f"inputs.{fmt}"),
    ]


def plot_cross_track(res: MissionSeries, path: Path, current: BandCurrent | None = None) -> Path:
    """Cross-track error against x, manual samples marked, with the current band."""
    fig, ax = plt.subplots(figsize=(7, 2.8))
    x = res.states[:, 0]
    ax.plot(x, res.cross_track, color="0.4", lw=0.8, label="cross-track error")
    man = res.mode == 1
    if man.any():
        ax.plot(x[man], res.cross_track[man], ".", ms=2, color="C3", label="manual")
    band = _band_x(current)
    if band:
        ax.axvspan(*band, color="C1", alpha=0.15, label="current")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("e (m)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    return _save(fig, path)


_MODE_STYLE = {"auto": ("C0", "-"), "manual": ("C2", "--"), "collaborative": ("C3", "-")}


def plot_comparison(
    results: dict[str, MissionSeries], path: Path, current: BandCurrent | None = None
) -> Path:
    """Draw the three modes on the same axes (Table 2.1's situation, Figs. 2.4-2.6).

    Top: the paths in plan view with the waypoints (missed ones circled) and the current
    band. Middle: cross-track error against x. Bottom: operator engagement against time
    (collaborative and manual) with the utilization ratio; a mode that never engages the
    operator is said so in the legend instead of a flat line.
    """
    fig, (a1, a2, a3) = plt.subplots(
        3, 1, figsize=(8, 10), gridspec_kw={"height_ratios": [2.2, 1, 1]}
    )
    band = _band_x(current)
    if band:
        for ax in (a1, a2):
            ax.axvspan(*band, color="C1", alpha=0.12, label="current band" if ax is a1 else None)
    first = next(iter(results.values()))
    w = first.waypoints
    a1.plot(w[:, 0], w[:, 1], "kx", ms=7, label="waypoints")
    for i, (wx, wy, _) in enumerate(w):
        a1.annotate(str(i + 1), (wx, wy), textcoords="offset points", xytext=(4, 4), fontsize=7)
    for name, r in results.items():
        color, ls = _MODE_STYLE.get(name, ("C4", "-"))
        missed = [i for i, o in enumerate(r.outcomes) if o != "reached"]
        label = f"{name}: {r.waypoints_reached}/{len(r.outcomes)} reached"
        a1.plot(r.states[:, 0], r.states[:, 1], ls, color=color, lw=1.1, label=label)
        if missed:
            a1.plot(w[missed, 0], w[missed, 1], "o", mfc="none", mec=color, ms=11)
        a2.plot(r.states[:, 0], r.cross_track, ls, color=color, lw=1.0, label=name)
        if r.operator_time_s > 0:
            a3.step(
                r.t,
                (r.mode == 1).astype(float),
                where="post",
                color=color,
                lw=0.9,
                label=f"{name}: operator engaged ({r.operator_time_s:.0f} s)",
            )
            a3.plot(r.t, r.gamma, ":", color=color, lw=1.2, label=f"{name}: utilization")
        else:
            a3.plot([], [], " ", label=f"{name}: operator never engaged")
    a1.set_aspect("equal")
    a1.set_xlabel("x (m)")
    a1.set_ylabel("y (m)")
    a1.legend(fontsize=7, loc="lower center")
    a1.set_title("autonomous, manual and collaborative runs")
    a2.set_xlabel("x (m)")
    a2.set_ylabel("cross-track error (m)")
    a2.grid(alpha=0.3)
    a2.legend(fontsize=7)
    a3.set_xlabel("t (s)")
    a3.set_ylabel("engaged / utilization")
    a3.set_ylim(-0.05, 1.1)
    a3.grid(alpha=0.3)
    a3.legend(fontsize=7, loc="center right")
    return _save(fig, path)


def plot_mode_preference(res: MissionSeries, path: Path) -> Path:
    """Draw the mode the switched LQR prefers against cross-track error and drift, and the run.

    Background: eq. 2.13's choice at states that are nominal except for the cross-track
    error and the drift estimate (the record's ``preference`` map). Points: the run's
    samples, red where the operator was engaged.
    """
    grid = res.preference_grid()
    if grid is None:
        raise ValueError("a collaborative run is needed (its record carries the map)")
    es, ds, modes = grid
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.contourf(
        es, ds, (modes == 1).astype(float), levels=[-0.5, 0.5, 1.5], colors=["#dce9f5", "#f6d5d0"]
    )
    man = res.mode == 1
    ax.plot(res.cross_track[~man], res.drift[~man], ".", ms=1.5, color="C0", label="auto")
    ax.plot(res.cross_track[man], res.drift[man], ".", ms=1.5, color="C3", label="manual")
    ax.set_xlabel("cross-track error e (m)")
    ax.set_ylabel("drift estimate d (m/s)")
    ax.set_title("shaded: mode preferred by eq. 2.13 (red manual, blue auto)", fontsize=9)
    ax.legend(fontsize=8, loc="upper right")
    return _save(fig, path)


def plot_epsilon_study(runs: Sequence[Any], path: Path) -> Path:
    """Set size per backward step for each epsilon, and size/time/suboptimality vs epsilon.

    ``runs`` are :class:`hri_formal.auv.studies.EpsilonRun` records.
    """
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.8))
    for r in runs:
        a1.plot(range(1, len(r.sizes) + 1), r.sizes, label=f"eps = {r.epsilon:g}")
    a1.set_xlabel("backward step")
    a1.set_ylabel("matrices in the set")
    a1.grid(alpha=0.3)
    a1.legend(fontsize=7)
    eps = [r.epsilon for r in runs]
    a2.plot(eps, [r.final_size for r in runs], "o-", label="final set size")
    a2.plot(eps, [r.seconds for r in runs], "s--", label="time (s)")
    if min(eps) > 0:
        a2.set_xscale("log")
    else:
        a2.set_xscale("symlog", linthresh=1e-3)
    a2.set_xlabel("epsilon")
    a2.grid(alpha=0.3)
    a3 = a2.twinx()
    a3.plot(eps, [100 * r.suboptimality for r in runs], "^:", color="C3", label="worst excess (%)")
    a3.set_ylabel("worst value excess over the smallest epsilon (%)")
    h1, l1 = a2.get_legend_handles_labels()
    h3, l3 = a3.get_legend_handles_labels()
    a2.legend(h1 + h3, l1 + l3, fontsize=7, loc="upper left")
    a2.set_title(f"scaling: {runs[0].scaling}" if runs else "")
    return _save(fig, path)


def mission_figures(res: MissionSeries, out: Path, fmt: str = "png") -> list[Path]:
    """All the figures of one mission into ``out``; returns their paths.

    The utilization figure is drawn only for a run that engages the operator.
    """
    out.mkdir(parents=True, exist_ok=True)
    current = res.current
    files = [
        plot_path_3d(res, out / f"path3d.{fmt}"),
        plot_plan_view(res, out / f"plan.{fmt}", current),
        plot_depth(res, out / f"depth.{fmt}"),
        plot_inputs(res, out / f"inputs.{fmt}"),
        plot_cross_track(res, out / f"cross_track.{fmt}", current),
    ]
    if res.operator_time_s > 0:
        files.append(plot_utilization(res, out / f"utilization.{fmt}"))
    if res.mode_name == "collaborative":
        files.append(plot_mode_time(res, out / f"mode_time.{fmt}"))
        files.append(plot_mode_position(res, out / f"mode_position.{fmt}", current))
        if res.preference is not None:
            files.append(plot_mode_preference(res, out / f"mode_preference.{fmt}"))
    return files


def plot_calibration(doc: dict[str, Any], path: Path) -> Path:
    """Draw the calibration's operator-share vs deviation curve from ``calibration.json``.

    Left: every grid point's operator share against its mean waypoint deviation relative
    to the manual mode's (runs that miss a waypoint as crosses), the Pareto front joined
    and labelled with its weights, the chosen point, the deviation bound of the rule, the
    single-mode references and the thesis's points (EcoMapper; the shape to compare).
    Right: the same runs' maximum utilization against the operator share, with the
    thesis's 0.36 +- 0.02 over its sweep.
    """
    pts = doc["points"]
    ref_m, ref_a, th = doc["references"]["manual"], doc["references"]["auto"], doc["thesis"]
    dev0 = ref_m["deviation_m"]
    chosen = doc["chosen"]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.6))
    share = np.array([p["operator_share"] for p in pts])
    rel = np.array([p["deviation_m"] / dev0 for p in pts])
    umax = np.array([p["max_utilization"] for p in pts])
    done = np.array([p["finished"] for p in pts], dtype=bool)
    for ax, ys in ((a1, rel), (a2, umax)):
        ax.plot(share[done], ys[done], "o", color="0.6", ms=5, label="grid point")
        if (~done).any():
            ax.plot(share[~done], ys[~done], "x", color="0.5", ms=6, label="misses a waypoint")
        order = [i for i in doc["front"]]
        ax.plot(share[order], ys[order], "o-", color="C3", ms=6, lw=1.2, label="Pareto front")
        if chosen is not None:
            k = next(
                i
                for i, p in enumerate(pts)
                if p["gamma_weight"] == chosen["gamma_weight"]
                and p["engagement_weight"] == chosen["engagement_weight"]
            )
            ax.plot(share[k], ys[k], "*", color="gold", mec="k", ms=16, zorder=5, label="chosen")
        cur = doc["scenario_weights"]
        for i, p in enumerate(pts):
            if (p["gamma_weight"], p["engagement_weight"]) == (
                cur["gamma_weight"],
                cur["engagement_weight"],
            ):
                ax.plot(
                    share[i], ys[i], "s", mfc="none", mec="C0", ms=11, label="scenario's weights"
                )
    for n, i in enumerate(doc["front"]):
        p = pts[i]
        a1.annotate(
            f"{p['gamma_weight']:g}, {p['engagement_weight']:g}",
            (share[i], rel[i]),
            textcoords="offset points",
            xytext=(6, 6 if n % 2 == 0 else -10),
            fontsize=6,
            color="C3",
        )
    bound = 1 + doc["tolerance"]
    a1.axhline(bound, ls="--", color="C3", lw=0.8, label=f"rule: deviation <= {bound:g} x manual")
    a1.plot(1.0, 1.0, "D", color="k", ms=7, label="ours: manual")
    a_rel = ref_a["deviation_m"] / dev0
    missed = ref_a["waypoints_total"] - ref_a["waypoints_reached"]
    top = max(2.0, 1.15 * float(np.max(rel)), 1.1 * bound)
    shown = min(a_rel, 0.97 * top)  # autonomy alone may lie far above: drawn at the top
    a1.plot(
        ref_a["operator_share"],
        shown,
        "^" if shown < a_rel else "v",
        color="k",
        ms=7,
        label=f"ours: auto, {a_rel:.2f} x ({missed} waypoints missed)"
        if missed
        else f"ours: auto, {a_rel:.2f} x",
    )
    m_s, s_s = th["sweep_operator_share_mean"], th["sweep_operator_share_std"]
    a1.axvspan(
        m_s - s_s, m_s + s_s, color="C2", alpha=0.15, label="thesis sweep: share 57 % +- 3.4 %"
    )
    a1.plot(
        th["table21_collaborative_operator_share"],
        th["table21_relative_deviation"],
        "^",
        color="C2",
        mec="k",
        ms=9,
        label="thesis Table 2.1: collaborative",
    )
    a1.set_xlabel("operator share (operator time / mission time)")
    a1.set_ylabel(f"mean waypoint deviation / manual's ({dev0:.2f} m; thesis 2.32 m)")
    a1.set_xlim(-0.03, 1.05)
    a1.set_ylim(min(0.8, float(np.min(rel)) - 0.05), top)
    a1.grid(alpha=0.3)
    a1.legend(fontsize=6, loc="upper right")
    a1.set_title(
        "q_gamma, q_e swept: the trade (EcoMapper vs REMUS 100: compare the shape)", fontsize=8
    )
    a2.plot(1.0, ref_m["max_utilization"], "D", color="k", ms=7, label="ours: manual")
    a2.errorbar(
        m_s,
        th["sweep_max_utilization_mean"],
        xerr=s_s,
        yerr=th["sweep_max_utilization_std"],
        fmt="^",
        color="C2",
        mec="k",
        ms=9,
        capsize=3,
        label="thesis sweep: 0.36 +- 0.02",
    )
    a2.plot(
        1.0,
        th["table21_manual_final_utilization"],
        "D",
        mfc="none",
        mec="C2",
        ms=8,
        label="thesis manual (final, 0.61)",
    )
    a2.set_xlabel("operator share")
    a2.set_ylabel("maximum utilization")
    a2.set_xlim(-0.03, 1.05)
    a2.set_ylim(0, 1)
    a2.grid(alpha=0.3)
    a2.legend(fontsize=6, loc="upper left")
    return _save(fig, path)


#: The recorded files an AUV output folder's figures are drawn from.
AUV_OUTPUTS = ("timeseries.json", "comparison.json", "calibration.json", "epsilon_study.json")


def _epsilon_runs(doc: dict[str, Any]) -> list[Any]:
    from hri_formal.auv.studies import EpsilonRun

    return [
        EpsilonRun(
            epsilon=float(r["epsilon"]),
            scaling=str(r["scaling"]),
            sizes=tuple(int(v) for v in r["sizes"]),
            sdp_solves=int(r["sdp_solves"]),
            seconds=float(r["seconds"]),
            stop_reason=str(r["stop_reason"]),
            final_size=int(r["final_size"]),
            suboptimality=float(r["worst_suboptimality"]),
            median_suboptimality=float(r["median_suboptimality"]),
            max_pruning_loss=float(r["max_pruning_loss"]),
        )
        for r in doc["runs"]
    ]


def redraw_auv(folder: Path, fmt: str = "png") -> list[Path]:
    """Draw again the AUV figures of one output folder from its recorded files alone.

    ``timeseries.json`` gives the run's figures (a mission's or the obstacle study's);
    ``comparison.json`` the comparison figure from the modes' ``MODE/timeseries.json``;
    ``calibration.json`` and ``epsilon_study.json`` their figures. Returns the files.

    Raises
    ------
    ScenarioError
        Naming the file, when a record is broken or lacks a key.
    """
    from hri_formal.auv.record import load_timeseries
    from hri_formal.errors import ScenarioError
    from hri_formal.viz.record import load_json

    written: list[Path] = []
    ts = folder / "timeseries.json"
    if ts.is_file():
        series = load_timeseries(ts)
        if isinstance(series, MissionSeries):
            written += mission_figures(series, folder, fmt)
        else:
            written += obstacle_figures(series, folder, fmt)
    for name, draw in (
        ("comparison.json", "comparison"),
        ("calibration.json", "calibration"),
        ("epsilon_study.json", "epsilon_study"),
    ):
        path = folder / name
        if not path.is_file():
            continue
        doc = load_json(path)
        try:
            if draw == "comparison":
                runs = {}
                for mode in doc["modes"]:
                    got = load_timeseries(folder / mode / "timeseries.json")
                    if not isinstance(got, MissionSeries):
                        raise ScenarioError("not a mission record", str(folder / mode))
                    runs[mode] = got
                first = next(iter(runs.values()))
                written.append(plot_comparison(runs, folder / f"comparison.{fmt}", first.current))
            elif draw == "calibration":
                written.append(plot_calibration(doc, folder / f"calibration.{fmt}"))
            else:
                written.append(
                    plot_epsilon_study(_epsilon_runs(doc), folder / f"epsilon_study.{fmt}")
                )
        except (KeyError, TypeError, ValueError, IndexError, StopIteration) as exc:
            raise ScenarioError(
                f"cannot draw its figure: missing or wrong entry {exc}", str(path)
            ) from None
    return written
