"""Running one case of a study (in a Dask worker process): the metrics of its row.

- ``mission``: :func:`hri_formal.mission.run_mission` and the independent checks of
  :func:`hri_formal.mission.check_log`;
- ``auv``: the cross-current study (:func:`hri_formal.auv.studies.run_crosscurrent`); the
  controller design is kept per worker process for every case with the same vehicle and
  control settings (the switched Riccati set is the expensive part).

A case that fails with an hri-formal error (no plan, a time-out, ...) gives a row with
``status: "error"`` and the message, not a failed study.
"""

from __future__ import annotations

import json
import math
import time
from functools import lru_cache
from typing import Any

from hri_formal.errors import HriFormalError

__all__ = ["run_case", "mission_metrics"]


def run_case(kind: str, scenario: dict[str, Any], timeout: float) -> dict[str, Any]:
    """Run one case and return its metrics.

    Parameters
    ----------
    kind : {"mission", "auv"}
    scenario : dict
        The case's scenario data (validated when the study was read).
    timeout : float
        Mission: time limit of each model-checker call, seconds.

    Returns
    -------
    dict
        ``status`` (``"ok"`` or ``"error"``), ``error`` (the message, or ``""``),
        ``wall_s`` and the kind's metrics (flat: scalars only).
    """
    t0 = time.perf_counter()
    try:
        metrics = _auv(scenario) if kind == "auv" else _mission(scenario, timeout)
        status, error = "ok", ""
    except HriFormalError as exc:
        metrics, status, error = {}, "error", f"{type(exc).__name__}: {exc}"
    return {"status": status, "error": error, "wall_s": time.perf_counter() - t0, **metrics}


def _mission(data: dict[str, Any], timeout: float) -> dict[str, Any]:
    from hri_formal.mission import check_log, run_mission
    from hri_formal.scenario.load import scenario_from_dict

    sc = scenario_from_dict(data, "<case>")
    log = run_mission(sc, timeout=timeout)
    return mission_metrics(log, check_log(log))


def mission_metrics(log: Any, result: dict[str, Any]) -> dict[str, Any]:
    """Return the row of a mission run: the checks, its length, events and trust.

    Parameters
    ----------
    log : MissionLog
    result : dict
        :func:`hri_formal.mission.check_log` of ``log``.
    """
    counts: dict[str, int] = {}
    for e in log.events:
        counts[e["type"]] = counts.get(e["type"], 0) + 1
    finals = [r.trust[-1][1] for r in log.robots.values() if r.trust]
    gammas = [g for _, g in log.utilization]
    goals = sum(len(r.goals_reached) for r in log.robots.values())
    return {
        "spec_satisfied": bool(result["spec_satisfied"]),
        "all_goals_reached": bool(result["all_goals_reached"]),
        "goals_reached": goals,
        "missing_goals": len(result["missing_goals"]),
        "collisions": int(result["collisions"]),
        "obstacle_contacts": int(result["obstacle_contacts"]),
        "min_distance_m": result["min_distance_m"],
        "finished": bool(log.finished),
        "steps": int(log.steps),
        "decisions": int(log.decisions),
        "mission_wall_s": round(float(log.seconds), 3),
        "robots": len(log.robots),
        "replans": counts.get("replan", 0),
        "waits": counts.get("wait", 0),
        "human_plans": counts.get("human_plan_start", 0),
        "faults": counts.get("fault", 0),
        "supervisor": counts.get("supervisor", 0),
        "no_plan": counts.get("no_plan", 0),
        "final_trust_mean": round(sum(finals) / len(finals), 4) if finals else None,
        "utilization_max": round(max(gammas), 4) if gammas else None,
    }


def _auv(data: dict[str, Any]) -> dict[str, Any]:
    from hri_formal.auv.scenario import CrosscurrentScenario, parse_scenario
    from hri_formal.auv.studies import run_crosscurrent

    scn = parse_scenario(data, "<case>", kind="crosscurrent")
    assert isinstance(scn, CrosscurrentScenario)  # the kind asked for
    design = _design(
        scn.vehicle_file,
        json.dumps(scn.control.model_dump(), sort_keys=True),
        scn.mode == "collaborative",
    )
    res = run_crosscurrent(scn, design=design)
    return _flat(res.metrics())


@lru_cache(maxsize=4)
def _design(vehicle_file: str | None, control_json: str, with_slqr: bool) -> Any:
    from hri_formal.auv.missions import design_controllers
    from hri_formal.auv.scenario import ControlSpec
    from hri_formal.auv.vehicle import load_vehicle

    control = ControlSpec.model_validate(json.loads(control_json))
    return design_controllers(load_vehicle(vehicle_file), control.config(), with_slqr=with_slqr)


def _flat(metrics: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """Flatten nested metrics: dicts to dotted keys, lists of scalars to numbered columns."""
    out: dict[str, Any] = {}
    for key, value in metrics.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(_flat(value, f"{name}."))
        elif isinstance(value, list | tuple):
            if all(v is None or isinstance(v, int | float | bool | str) for v in value):
                base, unit = (name[:-2], "_m") if name.endswith("_m") else (name, "")
                for i, v in enumerate(value, start=1):
                    out[f"{base}_{i}{unit}"] = v
            else:
                out[name] = json.dumps(value)
        elif isinstance(value, float) and not math.isfinite(value):
            out[name] = None
        else:
            out[name] = value
    return out
