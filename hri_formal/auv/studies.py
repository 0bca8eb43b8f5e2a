"""The studies of chapters 2 and 3 as library functions (the CLI only calls these).

- :func:`run_crosscurrent`: section 2.4, one mode;
- :func:`run_sweep`: Table 2.2, the 27 band currents run in parallel on Dask;
- :func:`run_obstacles`: chapter 3, Algorithm 2;
- :func:`run_figure8`: Figs. 2.2-2.3;
- ``write_*``: ``metrics.json`` and figures into an output directory.
"""

from __future__ import annotations

import csv
import io
import itertools
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hri_formal.auv.currents import BandCurrent
from hri_formal.auv.missions import (
    ControlDesign,
    MissionResult,
    Mode,
    design_controllers,
    simulate_mission,
)
from hri_formal.auv.obstacles import (
    ObstacleResult,
    design_obstacle_controller,
    simulate_obstacle_mission,
)
from hri_formal.auv.scenario import (
    CrosscurrentScenario,
    Figure8Scenario,
    ObstaclesScenario,
    SweepScenario,
)
from hri_formal.auv.vehicle import VehicleParams, load_vehicle
from hri_formal.core.files import write_json_atomic, write_text_atomic
from hri_formal.errors import ScenarioError

__all__ = [
    "SweepRun",
    "SweepResult",
    "run_crosscurrent",
    "run_figure8",
    "run_obstacles",
    "run_sweep",
    "sweep_cases",
    "summarize_sweep",
    "write_crosscurrent",
    "write_figure8",
    "write_obstacles",
    "write_sweep",
]


def _vehicle(path: str | None) -> VehicleParams:
    return load_vehicle(path)


def run_crosscurrent(
    scn: CrosscurrentScenario, mode: Mode | None = None, design: ControlDesign | None = None
) -> MissionResult:
    """Run the cross-current study in one mode (``mode`` overrides the scenario's).

    Parameters
    ----------
    scn : CrosscurrentScenario
    mode : {"auto", "manual", "collaborative"}, optional
    design : ControlDesign, optional
        Re-use a design (its switched Riccati set is needed for ``collaborative``).

    Returns
    -------
    MissionResult
    """
    mode = mode or scn.mode
    if design is None:
        design = design_controllers(
            _vehicle(scn.vehicle_file), scn.control.config(), with_slqr=(mode == "collaborative")
        )
    return simulate_mission(
        design,
        scn.waypoint_array(),
        scn.start.state(),
        mode,
        current=scn.current.field() if scn.current else None,
        max_time_s=scn.max_time_s,
        radius_m=scn.radius_m,
        compensate_current=scn.compensate_current,
    )


def run_figure8(scn: Figure8Scenario) -> MissionResult:
    """Autonomous (or manual-weight) LQR through the figure eight in still water."""
    design = design_controllers(_vehicle(scn.vehicle_file), scn.control.config(), with_slqr=False)
    return simulate_mission(
        design,
        scn.waypoint_array(),
        scn.start.state(),
        scn.mode,
        max_time_s=scn.max_time_s,
        radius_m=scn.radius_m,
    )


def run_obstacles(scn: ObstaclesScenario) -> ObstacleResult:
    """Chapter 3: Algorithm 2 through the box obstacles."""
    design = design_obstacle_controller(_vehicle(scn.vehicle_file), scn.control.config())
    return simulate_obstacle_mission(
        design,
        scn.waypoint_array(),
        [o.box() for o in scn.obstacles],
        scn.start.state(),
        max_time_s=scn.max_time_s,
        radius_m=scn.radius_m,
    )


@dataclass(frozen=True)
class SweepRun:
    """One run of the sweep.

    Attributes
    ----------
    index : int
    width_m, center_m, strength_mps : float
    metrics : dict
        :meth:`MissionResult.metrics` of the run.
    """

    index: int
    width_m: float
    center_m: float
    strength_mps: float
    metrics: dict[str, Any]


@dataclass(frozen=True)
class SweepResult:
    """All runs and their statistics.

    Attributes
    ----------
    runs : tuple of SweepRun
        In grid order.
    summary : dict
        Means and standard deviations (Table 2.2 and the text of section 2.4).
    wall_time_s : float
    workers : int
    """

    runs: tuple[SweepRun, ...]
    summary: dict[str, Any]
    wall_time_s: float
    workers: int


def sweep_cases(scn: SweepScenario) -> list[tuple[float, float, float]]:
    """Grid (width, centre, strength) in order widths x centres x strengths."""
    s = scn.sweep
    return list(itertools.product(s.widths_m, s.centers_m, s.strengths_mps))


def _sweep_task(
    design: ControlDesign,
    scn: SweepScenario,
    index: int,
    width: float,
    center: float,
    strength: float,
) -> SweepRun:
    d = np.asarray(scn.sweep.direction, dtype=float)
    norm = float(np.linalg.norm(d))
    if norm == 0:
        raise ScenarioError("sweep direction must be non-zero", key="sweep.direction")
    v = d / norm * strength
    res = simulate_mission(
        design,
        scn.waypoint_array(),
        scn.start.state(),
        scn.mode,
        current=BandCurrent(center, width, (float(v[0]), float(v[1]), float(v[2]))),
        max_time_s=scn.max_time_s,
        radius_m=scn.radius_m,
        compensate_current=scn.compensate_current,
    )
    return SweepRun(index, width, center, strength, res.metrics())


def summarize_sweep(runs: list[SweepRun]) -> dict[str, Any]:
    """Mean and standard deviation (population, as over the whole grid) per statistic.

    Per-waypoint deviations are averaged over the runs that reached the waypoint.
    """
    n_wp = len(runs[0].metrics["deviation_m"])
    dev_mean, dev_std, dev_n = [], [], []
    for i in range(n_wp):
        vals = [
            r.metrics["deviation_m"][i] for r in runs if r.metrics["deviation_m"][i] is not None
        ]
        dev_mean.append(round(float(np.mean(vals)), 3) if vals else None)
        dev_std.append(round(float(np.std(vals)), 3) if vals else None)
        dev_n.append(len(vals))
    share = np.array([r.metrics["operator_share"] for r in runs])
    umax = np.array([r.metrics["max_utilization"] for r in runs])
    mt = np.array([r.metrics["mission_time_s"] for r in runs])
    return {
        "runs": len(runs),
        "finished": int(sum(bool(r.metrics["finished"]) for r in runs)),
        "deviation_mean_m": dev_mean,
        "deviation_std_m": dev_std,
        "deviation_count": dev_n,
        "operator_share_mean": round(float(share.mean()), 4),
        "operator_share_std": round(float(share.std()), 4),
        "max_utilization_mean": round(float(umax.mean()), 4),
        "max_utilization_std": round(float(umax.std()), 4),
        "mission_time_mean_s": round(float(mt.mean()), 2),
        "mission_time_std_s": round(float(mt.std()), 2),
    }


def run_sweep(
    scn: SweepScenario,
    scheduler: str | None = None,
    workers: int = 2,
    progress: bool = True,
    design: ControlDesign | None = None,
    cases: list[tuple[float, float, float]] | None = None,
) -> SweepResult:
    """Run the sweep on Dask: a local cluster, or the cluster at ``scheduler``.

    The controller design (including the switched Riccati set) is computed once here and
    scattered to the workers; each run is an independent task.

    Parameters
    ----------
    scn : SweepScenario
    scheduler : str, optional
        Address of an existing Dask scheduler (``tcp://host:8786``).
    workers : int
        Worker processes of the local cluster (ignored with ``scheduler``).
    progress : bool
        Show a tqdm progress bar (stderr).
    design : ControlDesign, optional
    cases : list of (width, centre, strength), optional
        Subset of the grid (default: the whole grid).

    Returns
    -------
    SweepResult
    """
    from dask.distributed import Client, LocalCluster, as_completed
    from tqdm import tqdm

    if workers < 1:
        raise ScenarioError(f"workers must be >= 1, got {workers}", key="workers")
    t0 = time.perf_counter()
    if design is None:
        design = design_controllers(
            _vehicle(scn.vehicle_file),
            scn.control.config(),
            with_slqr=(scn.mode == "collaborative"),
        )
    grid = cases if cases is not None else sweep_cases(scn)
    cluster = None
    try:
        if scheduler:
            client = Client(scheduler)
        else:
            cluster = LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
            )
            client = Client(cluster)
    except OSError as exc:
        raise ScenarioError(f"cannot reach Dask scheduler: {exc}", key="scheduler") from exc
    try:
        n_workers = len(client.scheduler_info()["workers"])
        d_future = client.scatter(design, broadcast=True)
        futures = [
            client.submit(_sweep_task, d_future, scn, i, w, c, s, pure=False)
            for i, (w, c, s) in enumerate(grid)
        ]
        runs: list[SweepRun] = []
        bar = tqdm(total=len(futures), desc="sweep", disable=not progress, unit="run")
        for fut in as_completed(futures):
            runs.append(fut.result())
            bar.update(1)
        bar.close()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    runs.sort(key=lambda r: r.index)
    return SweepResult(
        runs=tuple(runs),
        summary=summarize_sweep(runs),
        wall_time_s=time.perf_counter() - t0,
        workers=n_workers,
    )


def _write_json(path: Path, data: Any) -> None:
    write_json_atomic(path, data)  # standard JSON (no NaN), written atomically


def write_crosscurrent(
    res: MissionResult, out: Path, current: BandCurrent | None = None
) -> list[Path]:
    """Write ``metrics.json`` and the figures; returns the files written."""
    from hri_formal.viz.auv import mission_figures

    out.mkdir(parents=True, exist_ok=True)
    _write_json(out / "metrics.json", res.metrics())
    return [out / "metrics.json", *mission_figures(res, out, current)]


def write_figure8(res: MissionResult, out: Path) -> list[Path]:
    """Write ``metrics.json`` and the figures of Figs. 2.2-2.3."""
    return write_crosscurrent(res, out, None)


def write_obstacles(res: ObstacleResult, scn: ObstaclesScenario, out: Path) -> list[Path]:
    """Write ``metrics.json``, the route figure and the inputs."""
    from hri_formal.viz.auv import plot_inputs, plot_obstacle_route

    out.mkdir(parents=True, exist_ok=True)
    _write_json(out / "metrics.json", res.metrics())
    boxes = [o.box() for o in scn.obstacles]
    return [
        out / "metrics.json",
        plot_obstacle_route(res, boxes, out / "route.png"),
        plot_inputs(res, out / "inputs.png"),
    ]


def write_sweep(res: SweepResult, out: Path) -> list[Path]:
    """Write ``runs.csv`` (one row per run), ``metrics.json`` (summary + runs)."""
    out.mkdir(parents=True, exist_ok=True)
    n_wp = len(res.runs[0].metrics["deviation_m"]) if res.runs else 0
    buffer = io.StringIO(newline="")
    w = csv.writer(buffer)
    w.writerow(
        [
            "index",
            "width_m",
            "center_m",
            "strength_mps",
            "finished",
            "waypoints_reached",
            "mission_time_s",
            "operator_time_s",
            "operator_share",
            "max_utilization",
            "final_utilization",
            *[f"deviation_{i + 1}_m" for i in range(n_wp)],
        ]
    )
    for r in res.runs:
        m = r.metrics
        w.writerow(
            [
                r.index,
                r.width_m,
                r.center_m,
                r.strength_mps,
                m["finished"],
                m["waypoints_reached"],
                m["mission_time_s"],
                m["operator_time_s"],
                m["operator_share"],
                m["max_utilization"],
                m["final_utilization"],
                *["" if d is None else d for d in m["deviation_m"]],
            ]
        )
    write_text_atomic(out / "runs.csv", buffer.getvalue())
    _write_json(
        out / "metrics.json",
        {
            "summary": res.summary,
            "wall_time_s": round(res.wall_time_s, 2),
            "workers": res.workers,
            "runs": [
                {
                    "index": r.index,
                    "width_m": r.width_m,
                    "center_m": r.center_m,
                    "strength_mps": r.strength_mps,
                    **r.metrics,
                }
                for r in res.runs
            ],
        },
    )
    return [out / "runs.csv", out / "metrics.json"]
