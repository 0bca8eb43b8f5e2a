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
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hri_formal.auv.currents import BandCurrent
from hri_formal.auv.missions import (
    ControlDesign,
    MissionResult,
    Mode,
    SRSResult,
    design_controllers,
    simulate_mission,
)
from hri_formal.auv.obstacles import (
    BoxObstacle,
    ObstacleResult,
    design_obstacle_controller,
    simulate_obstacle_mission,
)
from hri_formal.auv.parallel import ProgressFn, map_tasks
from hri_formal.auv.record import mission_timeseries, obstacle_timeseries
from hri_formal.auv.scenario import (
    CrosscurrentScenario,
    Figure8Scenario,
    ObstaclesScenario,
    SweepScenario,
)
from hri_formal.auv.vehicle import VehicleParams, load_vehicle
from hri_formal.core.files import write_json_atomic, write_text_atomic
from hri_formal.errors import ScenarioError

RiccatiSupplier = Callable[[ControlDesign], tuple[SRSResult, bool]]

__all__ = [
    "MODES",
    "design_for",
    "EpsilonRun",
    "run_epsilon_study",
    "write_epsilon_study",
    "run_comparison",
    "comparison_json",
    "write_comparison",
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


def design_for(
    scn: CrosscurrentScenario | SweepScenario | Figure8Scenario,
    with_slqr: bool,
    riccati: RiccatiSupplier | None = None,
) -> ControlDesign:
    """Design the controllers of a scenario (the switched Riccati set if ``with_slqr``)."""
    return design_controllers(
        _vehicle(scn.vehicle_file), scn.control.config(), with_slqr=with_slqr, riccati=riccati
    )


def run_crosscurrent(
    scn: CrosscurrentScenario,
    mode: Mode | None = None,
    design: ControlDesign | None = None,
    riccati: RiccatiSupplier | None = None,
) -> MissionResult:
    """Run the cross-current study in one mode (``mode`` overrides the scenario's).

    Parameters
    ----------
    scn : CrosscurrentScenario
    mode : {"auto", "manual", "collaborative"}, optional
    design : ControlDesign, optional
        Re-use a design (its switched Riccati set is needed for ``collaborative``).
    riccati : callable, optional
        Supplier of the switched Riccati set (e.g. :func:`~hri_formal.auv.missions.riccati_cache`).

    Returns
    -------
    MissionResult
    """
    mode = mode or scn.mode
    if design is None:
        design = design_for(scn, mode == "collaborative", riccati)
    return simulate_mission(
        design,
        scn.waypoint_array(),
        scn.start.state(),
        mode,
        current=scn.current.field() if scn.current else None,
        max_time_s=scn.max_time_s,
        radius_m=scn.radius_m,
        compensate_current=scn.compensate_current,
        human=scn.operator.limits(),
    )


MODES: tuple[Mode, ...] = ("auto", "manual", "collaborative")


def run_comparison(
    scn: CrosscurrentScenario,
    design: ControlDesign | None = None,
    riccati: RiccatiSupplier | None = None,
) -> dict[str, MissionResult]:
    """Run the three modes on the same scenario with one design (Table 2.1)."""
    if design is None:
        design = design_for(scn, True, riccati)
    return {m: run_crosscurrent(scn, m, design) for m in MODES}


def comparison_json(results: dict[str, MissionResult]) -> dict[str, Any]:
    """``{"modes": {mode: metrics}}``: each mode's ``metrics.json`` fields (Table 2.1).

    Every entry carries ``switches`` (the number of mode switches) and ``switch_log``.
    """
    return {"modes": {m: r.metrics() for m, r in results.items()}}


def run_figure8(scn: Figure8Scenario) -> MissionResult:
    """Autonomous (or manual-weight) LQR through the figure eight in still water."""
    design = design_for(scn, False)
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
        human=scn.operator.limits(),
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
    progress: ProgressFn | None = None,
    design: ControlDesign | None = None,
    cases: list[tuple[float, float, float]] | None = None,
    riccati: RiccatiSupplier | None = None,
) -> SweepResult:
    """Run the sweep on Dask: a local cluster, or the cluster at ``scheduler``.

    The controller design (including the switched Riccati set) is computed once here and
    scattered to the workers; each run is an independent task
    (:func:`~hri_formal.auv.parallel.map_tasks`; ``workers=1`` runs them in this process).

    Parameters
    ----------
    scn : SweepScenario
    scheduler : str, optional
        Address of an existing Dask scheduler (``tcp://host:8786``).
    workers : int
        Worker processes of the local cluster (ignored with ``scheduler``).
    progress : callable, optional
        ``progress(done, total)`` after each run (the CLI draws a rich progress bar).
    design : ControlDesign, optional
    cases : list of (width, centre, strength), optional
        Subset of the grid (default: the whole grid).
    riccati : callable, optional
        Supplier of the switched Riccati set (e.g. the cache).

    Returns
    -------
    SweepResult
    """
    if workers < 1:
        raise ScenarioError(f"workers must be >= 1, got {workers}", key="workers")
    t0 = time.perf_counter()
    if design is None:
        design = design_for(scn, scn.mode == "collaborative", riccati)
    grid = cases if cases is not None else sweep_cases(scn)
    tasks = [(scn, i, w, c, s) for i, (w, c, s) in enumerate(grid)]
    runs, n_workers = map_tasks(_sweep_task, design, tasks, scheduler, workers, progress)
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
    """Write ``metrics.json`` and ``timeseries.json`` (:mod:`hri_formal.auv.record`).

    Returns the files written (figures: :mod:`hri_formal.viz.auv`, from the time series).
    """
    out.mkdir(parents=True, exist_ok=True)
    _write_json(out / "metrics.json", res.metrics())
    _write_json(out / "timeseries.json", mission_timeseries(res, current))
    return [out / "metrics.json", out / "timeseries.json"]


def write_comparison(
    results: dict[str, MissionResult], out: Path, current: BandCurrent | None = None
) -> list[Path]:
    """Write ``comparison.json`` (:func:`comparison_json`) and each mode's ``MODE/`` files."""
    out.mkdir(parents=True, exist_ok=True)
    _write_json(out / "comparison.json", comparison_json(results))
    files = [out / "comparison.json"]
    for m, r in results.items():
        files += write_crosscurrent(r, out / m, current)
    return files


def write_figure8(res: MissionResult, out: Path) -> list[Path]:
    """Write ``metrics.json`` and ``timeseries.json`` of Figs. 2.2-2.3."""
    return write_crosscurrent(res, out)


def write_obstacles(
    res: ObstacleResult, out: Path, obstacles: Sequence[BoxObstacle], sensor_range_m: float
) -> list[Path]:
    """Write ``metrics.json`` and ``timeseries.json`` of the obstacle study."""
    out.mkdir(parents=True, exist_ok=True)
    _write_json(out / "metrics.json", res.metrics())
    _write_json(out / "timeseries.json", obstacle_timeseries(res, obstacles, sensor_range_m))
    return [out / "metrics.json", out / "timeseries.json"]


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


@dataclass(frozen=True)
class EpsilonRun:
    """The switched Riccati set computed at one epsilon.

    Attributes
    ----------
    epsilon : float
    scaling : str
    sizes : tuple of int
        Set size after each backward step.
    sdp_solves : int
    seconds : float
    stop_reason : str
    final_size : int
    suboptimality : float
        Worst relative excess of this set's value function over the reference set's
        (the smallest epsilon of the study) on the random states,
        :math:`\\max_z (V_\\varepsilon(z) - V_{ref}(z)) / V_{ref}(z)`.
    median_suboptimality : float
        The median of the same ratio.
    max_pruning_loss : float
        Largest per-step pruning loss divided by :math:`\\lVert z \\rVert^2`.
    """

    epsilon: float
    scaling: str
    sizes: tuple[int, ...]
    sdp_solves: int
    seconds: float
    stop_reason: str
    final_size: int
    suboptimality: float
    median_suboptimality: float
    max_pruning_loss: float

    def row(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {
            "epsilon": self.epsilon,
            "scaling": self.scaling,
            "final_size": self.final_size,
            "max_size": max(self.sizes) if self.sizes else 0,
            "steps": len(self.sizes),
            "stop_reason": self.stop_reason,
            "sdp_solves": self.sdp_solves,
            "seconds": round(self.seconds, 2),
            "worst_suboptimality": self.suboptimality,
            "median_suboptimality": self.median_suboptimality,
            "max_pruning_loss": self.max_pruning_loss,
            "sizes": list(self.sizes),
        }


def run_epsilon_study(
    design: ControlDesign,
    epsilons: list[float],
    scaling: str | None = None,
    max_steps: int | None = None,
    samples: int = 2000,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
) -> list[EpsilonRun]:
    """Compute the collaborative problem's switched Riccati set for each epsilon.

    The reference for the suboptimality is the set at the smallest epsilon; the random
    states are physical ones (depth, heading, cross-track errors, drift and utilization
    drawn over their working ranges, the constant state 1), seeded by ``seed``.

    Parameters
    ----------
    design : ControlDesign
    epsilons : list of float
        At least one value, all >= 0.
    scaling : {"none", "diagonal"}, optional
        Default the design's.
    max_steps : int, optional
        Default the design's ``max_riccati_steps``.
    samples : int
        Random states for the suboptimality.
    seed : int
    progress : callable, optional
        Called with a message after each epsilon.

    Returns
    -------
    list of EpsilonRun
        In the order of ``epsilons``.
    """
    from hri_formal.auv.missions import collaborative_problem
    from hri_formal.auv.slqr import RedundancyTester, switched_riccati_sets

    if not epsilons or min(epsilons) < 0:
        raise ScenarioError("need at least one epsilon, all >= 0", key="epsilons")
    cfg = design.config
    scaling = scaling or cfg.scaling
    steps = max_steps or cfg.max_riccati_steps
    prob = collaborative_problem(design)
    rng = np.random.default_rng(seed)
    scale = np.array([2.0, 0.05, 0.3, 0.3, 0.1, 0.05, 0.02, 0.05, 5.0, 0.3])
    zs = np.column_stack(
        [
            rng.standard_normal((samples, 10)) * scale,
            rng.uniform(0.0, 1.0, samples),
            np.ones(samples),
        ]
    )
    tester = RedundancyTester()
    results = []
    for eps in epsilons:
        srs = switched_riccati_sets(
            prob,
            epsilon=eps,
            max_steps=steps,
            hold_steps=cfg.hold_steps,
            scaling=scaling,
            rtol=cfg.fixed_point_rtol,
            tester=tester,
        )
        results.append(srs)
        if progress:
            progress(f"epsilon {eps}: {len(srs.final)} matrices, {srs.elapsed_s:.1f} s")
    ref = results[int(np.argmin(epsilons))].final.value(zs)
    out = []
    for eps, srs in zip(epsilons, results, strict=True):
        v = srs.final.value(zs)
        excess = (v - ref) / np.maximum(np.abs(ref), 1e-300)
        out.append(
            EpsilonRun(
                epsilon=float(eps),
                scaling=scaling,
                sizes=srs.sizes,
                sdp_solves=srs.sdp_solves,
                seconds=srs.elapsed_s,
                stop_reason=srs.stop_reason,
                final_size=len(srs.final),
                suboptimality=float(np.max(excess)),
                median_suboptimality=float(np.median(excess)),
                max_pruning_loss=max(srs.pruning_loss) if srs.pruning_loss else 0.0,
            )
        )
    return out


def write_epsilon_study(runs: list[EpsilonRun], out: Path) -> list[Path]:
    """Write ``epsilon_study.json`` and ``epsilon_study.csv`` (one row per epsilon)."""
    out.mkdir(parents=True, exist_ok=True)
    rows = [r.row() for r in runs]
    _write_json(out / "epsilon_study.json", {"runs": rows})
    cols = [k for k in rows[0] if k != "sizes"] if rows else []
    buffer = io.StringIO(newline="")
    w = csv.writer(buffer)
    w.writerow(cols)
    for r in rows:
        w.writerow([r[c] for c in cols])
    write_text_atomic(out / "epsilon_study.csv", buffer.getvalue())
    return [out / "epsilon_study.json", out / "epsilon_study.csv"]
