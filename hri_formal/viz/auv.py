"""Figures of the AUV studies (matplotlib, Agg backend; a leaf module).

Each function writes one PNG and returns its path.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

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
    "plot_cross_track",
    "plot_comparison",
    "plot_epsilon_study",
    "preferred_mode_map",
    "plot_mode_preference",
    "mission_figures",
    "plot_calibration",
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


def plot_cross_track(res: MissionResult, path: Path, current: BandCurrent | None = None) -> Path:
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
    results: dict[str, MissionResult], path: Path, current: BandCurrent | None = None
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


def preferred_mode_map(
    riccati: Any, cross_m: np.ndarray, drift_mps: np.ndarray, gamma: float = 0.1
) -> np.ndarray:
    """Mode of eq. 2.13 at states with cross-track error ``e`` and drift ``d`` (others nominal).

    Returns
    -------
    ndarray of int, shape (len(drift_mps), len(cross_m))
    """
    n = riccati.P.shape[1]
    out = np.empty((len(drift_mps), len(cross_m)), dtype=int)
    z = np.zeros(n)
    z[-1], z[-2] = 1.0, gamma
    for i, d in enumerate(drift_mps):
        for j, e in enumerate(cross_m):
            z[8], z[9] = e, d
            out[i, j] = int(riccati.mode[int(np.argmin(riccati.values(z)))])
    return out


def plot_mode_preference(res: MissionResult, path: Path) -> Path:
    """Draw the mode the switched LQR prefers against cross-track error and drift, and the run.

    Background: eq. 2.13's choice at states that are nominal except for the cross-track
    error and the drift estimate (utilization 0.1). Points: the run's samples, red where
    the operator was engaged.
    """
    if res.srs is None:
        raise ValueError("a collaborative run is needed (it carries the Riccati set)")
    es = np.linspace(-12.0, 12.0, 121)
    ds = np.linspace(-0.4, 0.4, 81)
    grid = preferred_mode_map(res.srs.final, es, ds)
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.contourf(
        es, ds, (grid == 1).astype(float), levels=[-0.5, 0.5, 1.5], colors=["#dce9f5", "#f6d5d0"]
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


def mission_figures(
    res: MissionResult, out: Path, current: BandCurrent | None = None, prefix: str = ""
) -> list[Path]:
    """All the figures of one mission into ``out``; returns their paths.

    The utilization figure is drawn only for a run that engages the operator.
    """
    out.mkdir(parents=True, exist_ok=True)
    p = prefix
    files = [
        plot_path_3d(res, out / f"{p}path3d.png"),
        plot_plan_view(res, out / f"{p}plan.png", current),
        plot_depth(res, out / f"{p}depth.png"),
        plot_inputs(res, out / f"{p}inputs.png"),
        plot_cross_track(res, out / f"{p}cross_track.png", current),
    ]
    if res.operator_time_s > 0:
        files.append(plot_utilization(res, out / f"{p}utilization.png"))
    if res.mode_name == "collaborative":
        files.append(plot_mode_time(res, out / f"{p}mode_time.png"))
        files.append(plot_mode_position(res, out / f"{p}mode_position.png", current))
        if res.srs is not None:
            files.append(plot_mode_preference(res, out / f"{p}mode_preference.png"))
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
    front = set(doc["front"])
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
    for i in front:
        p = pts[i]
        a1.annotate(
            f"{p['gamma_weight']:g}, {p['engagement_weight']:g}",
            (share[i], rel[i]),
            textcoords="offset points",
            xytext=(5, 4),
            fontsize=6,
            color="C3",
        )
    bound = 1 + doc["tolerance"]
    a1.axhline(bound, ls="--", color="C3", lw=0.8, label=f"rule: deviation <= {bound:g} x manual")
    a1.plot(1.0, 1.0, "D", color="k", ms=7, label="ours: manual")
    a_rel = ref_a["deviation_m"] / dev0
    missed = ref_a["waypoints_total"] - ref_a["waypoints_reached"]
    a1.plot(
        ref_a["operator_share"],
        a_rel,
        "v",
        color="k",
        ms=7,
        label=f"ours: auto ({missed} waypoints missed)" if missed else "ours: auto",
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
