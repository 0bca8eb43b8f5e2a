"""Calibration of the manual mode's per-sample costs (``hri auv calibrate``).

The collaborative controller's manual mode pays :math:`q_\\gamma \\gamma^2 + q_e` per
sample (``control.gamma_weight`` and ``control.engagement_weight``, not given in the
thesis). :func:`run_calibration` sweeps a grid of the two, runs the cross-current mission
in collaborative mode for each (the switched Riccati set of every point comes from the
cache when it was computed before) and measures the two objectives of the trade:

- the **operator share**, the fraction of the mission time the operator is engaged;
- the **mean waypoint deviation**, the closest approach averaged over all waypoints
  (Table 2.1's "Avg.").

Both are to be made small. The *Pareto front* (:func:`pareto_front`) holds the runs that
reach every waypoint and that no other such run beats in both objectives at once.

The default is picked by a stated rule (:class:`CalibrationRule`): among the front, the
run of the **smallest operator share whose mean deviation is at most** ``1 + tolerance``
**times the manual mode's** (the thesis's claim for the collaborative mode: manual's
deviations with a fraction of its operator time). When no run meets that, the front's run
of smallest deviation is picked, and the result says so.

The thesis's point (:data:`THESIS`) is reported beside the curve, but our vehicle (a
public REMUS 100 model) is not the thesis's EcoMapper and the costs differ, so what to
compare is the shape, not the numbers.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import itertools
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hri_formal.auv.cache import default_cache_dir
from hri_formal.auv.missions import ControlDesign, MissionResult, design_controllers, riccati_cache
from hri_formal.auv.parallel import ProgressFn, map_tasks
from hri_formal.auv.scenario import CrosscurrentScenario
from hri_formal.auv.studies import design_for, run_crosscurrent
from hri_formal.auv.vehicle import load_vehicle
from hri_formal.core.files import write_json_atomic, write_text_atomic
from hri_formal.errors import ScenarioError

__all__ = [
    "THESIS",
    "DEFAULT_GAMMA_WEIGHTS",
    "DEFAULT_ENGAGEMENT_WEIGHTS",
    "CalibrationPoint",
    "CalibrationRule",
    "CalibrationResult",
    "mean_deviation",
    "pareto_front",
    "choose",
    "run_calibration",
    "write_calibration",
]

#: The thesis's figures (chapter 2, EcoMapper): Table 2.1's case and the 27-current sweep.
THESIS: dict[str, Any] = {
    "vehicle": "EcoMapper (thesis); ours is a public REMUS 100 model",
    "sweep_operator_share_mean": 0.57,
    "sweep_operator_share_std": 0.034,
    "sweep_max_utilization_mean": 0.36,
    "sweep_max_utilization_std": 0.02,
    "table21_collaborative_operator_share": round(268 / 471, 4),
    "table21_collaborative_max_utilization": 0.34,
    "table21_collaborative_mean_deviation_m": 2.43,
    "table21_manual_mean_deviation_m": 2.32,
    "table21_manual_final_utilization": 0.61,
    "table21_relative_deviation": round(2.43 / 2.32, 4),
}

DEFAULT_GAMMA_WEIGHTS: tuple[float, ...] = (0.0, 10.0, 30.0, 100.0, 300.0, 1000.0)
DEFAULT_ENGAGEMENT_WEIGHTS: tuple[float, ...] = (0.0, 0.01, 0.03, 0.1, 0.3, 1.0)


def mean_deviation(res: MissionResult) -> float:
    """Closest approach averaged over all waypoints (m), missed ones included."""
    return float(np.mean(res.closest_m))


@dataclass(frozen=True)
class CalibrationPoint:
    """One grid point of the calibration and what its collaborative run measured.

    Attributes
    ----------
    gamma_weight, engagement_weight : float
        :math:`q_\\gamma` and :math:`q_e`.
    operator_share : float
        Operator time over mission time.
    deviation_m : float
        :func:`mean_deviation` of the run.
    max_utilization : float
    waypoints_reached, waypoints_total : int
    switches : int
    cross_track_rms_m : float
    set_size : int
        Matrices in the switched Riccati set.
    cached : bool
        Whether the set was loaded from the cache.
    """

    gamma_weight: float
    engagement_weight: float
    operator_share: float
    deviation_m: float
    max_utilization: float
    waypoints_reached: int
    waypoints_total: int
    switches: int
    cross_track_rms_m: float
    set_size: int
    cached: bool

    @property
    def finished(self) -> bool:
        """Every waypoint reached."""
        return self.waypoints_reached == self.waypoints_total

    def row(self) -> dict[str, Any]:
        """JSON-ready record."""
        d = dataclasses.asdict(self)
        d["finished"] = self.finished
        for k in ("operator_share", "deviation_m", "max_utilization", "cross_track_rms_m"):
            d[k] = round(d[k], 4)
        return d


def pareto_front(share: Sequence[float], deviation: Sequence[float]) -> list[int]:
    """Return the indices of the non-dominated points (both objectives minimized), by share.

    A point is dominated when another is no worse in both objectives and better in one.
    Points equal in both are all kept.

    Parameters
    ----------
    share, deviation : sequence of float
        The two objectives, one entry per point.

    Returns
    -------
    list of int
        Ascending operator share (ties: ascending deviation).

    Examples
    --------
    >>> pareto_front([0.2, 0.5, 0.3, 1.0], [3.0, 1.0, 3.5, 1.0])
    [0, 1]
    """
    if len(share) != len(deviation):
        raise ValueError("share and deviation need one entry per point")
    pts = list(zip(share, deviation, strict=True))
    front = [
        i
        for i, (s, d) in enumerate(pts)
        if not any(
            (s2 <= s and d2 <= d) and (s2 < s or d2 < d) for j, (s2, d2) in enumerate(pts) if j != i
        )
    ]
    return sorted(front, key=lambda i: (pts[i][0], pts[i][1]))


@dataclass(frozen=True)
class CalibrationRule:
    """How the default is picked from the front.

    Attributes
    ----------
    tolerance : float
        The deviation allowed above the manual mode's, as a fraction (default 0.1: 10 %
        more; the thesis's collaborative run of Table 2.1 is 4.7 % above its manual run).
    """

    tolerance: float = 0.1

    def __post_init__(self) -> None:
        if not (math.isfinite(self.tolerance) and self.tolerance >= 0):
            raise ScenarioError(
                f"tolerance must be a number >= 0, got {self.tolerance}", key="tolerance"
            )

    def describe(self, manual_deviation_m: float) -> str:
        """Return the rule in words, with the deviation bound it gives."""
        bound = (1 + self.tolerance) * manual_deviation_m
        return (
            "the smallest operator share among the Pareto-front runs that reach every "
            f"waypoint with a mean deviation at most {1 + self.tolerance:g} x the manual "
            f"mode's ({bound:.2f} m); if none does, the front's run of smallest deviation"
        )


def choose(
    points: Sequence[CalibrationPoint],
    front: Sequence[int],
    manual_deviation_m: float,
    rule: CalibrationRule,
) -> tuple[int | None, bool]:
    """Apply ``rule`` to the front.

    Returns
    -------
    index : int or None
        The chosen point (None with an empty front: no run reached every waypoint).
    meets_target : bool
        Whether it meets the deviation bound (False: the fallback was used).
    """
    if not front:
        return None, False
    bound = (1 + rule.tolerance) * manual_deviation_m
    ok = [i for i in front if points[i].deviation_m <= bound]
    if ok:
        return min(ok, key=lambda i: (points[i].operator_share, points[i].deviation_m)), True
    return min(front, key=lambda i: (points[i].deviation_m, points[i].operator_share)), False


@dataclass(frozen=True)
class CalibrationResult:
    """The calibration's grid, front, choice and the references it is read against.

    Attributes
    ----------
    points : tuple of CalibrationPoint
        In grid order (gamma weights x engagement weights).
    front : tuple of int
        :func:`pareto_front` of the runs that reach every waypoint, by operator share.
    chosen : int or None
        The point :func:`choose` picks.
    meets_target : bool
    rule : CalibrationRule
    manual, auto : dict
        The single-mode references: operator share, mean deviation, max utilization,
        waypoints reached.
    current : tuple of float
        The scenario's own ``(gamma_weight, engagement_weight)``.
    wall_time_s : float
    workers : int
    """

    points: tuple[CalibrationPoint, ...]
    front: tuple[int, ...]
    chosen: int | None
    meets_target: bool
    rule: CalibrationRule
    manual: dict[str, Any]
    auto: dict[str, Any]
    current: tuple[float, float]
    wall_time_s: float
    workers: int

    def as_json(self) -> dict[str, Any]:
        """Return the ``calibration.json`` document."""
        pick = self.points[self.chosen] if self.chosen is not None else None
        return {
            "objectives": {
                "operator_share": "operator time / mission time (minimized)",
                "deviation_m": "closest approach averaged over all waypoints (minimized)",
            },
            "rule": self.rule.describe(self.manual["deviation_m"]),
            "tolerance": self.rule.tolerance,
            "chosen": None if pick is None else pick.row(),
            "chosen_meets_target": self.meets_target,
            "scenario_weights": {
                "gamma_weight": self.current[0],
                "engagement_weight": self.current[1],
            },
            "front": list(self.front),
            "points": [p.row() for p in self.points],
            "references": {"manual": self.manual, "auto": self.auto},
            "thesis": THESIS,
            "wall_time_s": round(self.wall_time_s, 2),
            "workers": self.workers,
        }


def _reference(res: MissionResult) -> dict[str, Any]:
    return {
        "operator_share": round(res.operator_time_s / max(res.mission_time_s, 1e-9), 4),
        "deviation_m": round(mean_deviation(res), 4),
        "max_utilization": round(res.max_utilization, 4),
        "waypoints_reached": res.waypoints_reached,
        "waypoints_total": len(res.outcomes),
    }


def _point_task(
    scn: CrosscurrentScenario,
    gamma_weight: float,
    engagement_weight: float,
    cache_dir: str,
    use_cache: bool,
) -> CalibrationPoint:
    cfg = dataclasses.replace(
        scn.control.config(), gamma_weight=gamma_weight, engagement_weight=engagement_weight
    )
    design = design_controllers(
        load_vehicle(scn.vehicle_file), cfg, riccati=riccati_cache(Path(cache_dir), use_cache)
    )
    res = run_crosscurrent(scn, "collaborative", design)
    assert design.srs is not None
    return CalibrationPoint(
        gamma_weight=gamma_weight,
        engagement_weight=engagement_weight,
        operator_share=res.operator_time_s / max(res.mission_time_s, 1e-9),
        deviation_m=mean_deviation(res),
        max_utilization=res.max_utilization,
        waypoints_reached=res.waypoints_reached,
        waypoints_total=len(res.outcomes),
        switches=len(res.switches),
        cross_track_rms_m=float(np.sqrt(np.mean(res.cross_track**2))),
        set_size=len(design.srs.final),
        cached=design.srs_cached,
    )


def _check_weights(values: Sequence[float], key: str) -> tuple[float, ...]:
    vals = tuple(float(v) for v in values)
    if not vals:
        raise ScenarioError("give at least one value", key=key)
    bad = [v for v in vals if not (math.isfinite(v) and v >= 0)]
    if bad:
        raise ScenarioError(f"weights must be numbers >= 0, got {bad[0]}", key=key)
    if len(set(vals)) != len(vals):
        raise ScenarioError(f"repeated value in {list(vals)}", key=key)
    return vals


def run_calibration(
    scn: CrosscurrentScenario,
    gamma_weights: Sequence[float] = DEFAULT_GAMMA_WEIGHTS,
    engagement_weights: Sequence[float] = DEFAULT_ENGAGEMENT_WEIGHTS,
    rule: CalibrationRule | None = None,
    cache_dir: Path | None = None,
    use_cache: bool = True,
    scheduler: str | None = None,
    workers: int = 1,
    progress: ProgressFn | None = None,
    base: ControlDesign | None = None,
) -> CalibrationResult:
    """Sweep :math:`q_\\gamma \\times q_e`, run each collaborative mission, pick the default.

    Parameters
    ----------
    scn : CrosscurrentScenario
        Route, current, operator and the other weights (its mode is not used).
    gamma_weights, engagement_weights : sequence of float
        The grid (values >= 0, no repeats).
    rule : CalibrationRule, optional
        Default ``CalibrationRule()`` (10 % above manual's deviation).
    cache_dir : Path, optional
        Riccati-set cache (default :func:`hri_formal.auv.cache.default_cache_dir`).
    use_cache : bool
        False: recompute every set (and refresh the cache).
    scheduler : str, optional
        A running Dask scheduler.
    workers : int
        1: in this process; more: a local Dask cluster.
    progress : callable, optional
        ``progress(done, total)`` after each grid point.
    base : ControlDesign, optional
        The design of the scenario's weights, for the manual and autonomous references
        (computed without a set when not given).

    Returns
    -------
    CalibrationResult
    """
    rule = rule or CalibrationRule()
    gws = _check_weights(gamma_weights, "gamma_weight")
    ews = _check_weights(engagement_weights, "engagement_weight")
    t0 = time.perf_counter()
    ref_design = base or design_for(scn, False)
    manual = _reference(run_crosscurrent(scn, "manual", ref_design))
    auto = _reference(run_crosscurrent(scn, "auto", ref_design))
    cdir = str(cache_dir or default_cache_dir())
    tasks = [(g, e, cdir, use_cache) for g, e in itertools.product(gws, ews)]
    points, n_workers = map_tasks(_point_task, scn, tasks, scheduler, workers, progress)
    done = [i for i, p in enumerate(points) if p.finished]
    sub = pareto_front(
        [points[i].operator_share for i in done], [points[i].deviation_m for i in done]
    )
    front = [done[k] for k in sub]
    chosen, meets = choose(points, front, manual["deviation_m"], rule)
    return CalibrationResult(
        points=tuple(points),
        front=tuple(front),
        chosen=chosen,
        meets_target=meets,
        rule=rule,
        manual=manual,
        auto=auto,
        current=(scn.control.gamma_weight, scn.control.engagement_weight),
        wall_time_s=time.perf_counter() - t0,
        workers=n_workers,
    )


def write_calibration(res: CalibrationResult, out: Path) -> list[Path]:
    """Write ``calibration.json`` (:meth:`CalibrationResult.as_json`) and ``calibration.csv``."""
    out.mkdir(parents=True, exist_ok=True)
    write_json_atomic(out / "calibration.json", res.as_json())
    rows = [p.row() for p in res.points]
    cols = [*rows[0], "on_front", "chosen"]
    buffer = io.StringIO(newline="")
    w = csv.writer(buffer)
    w.writerow(cols)
    for i, r in enumerate(rows):
        w.writerow([*r.values(), i in res.front, i == res.chosen])
    write_text_atomic(out / "calibration.csv", buffer.getvalue())
    return [out / "calibration.json", out / "calibration.csv"]
