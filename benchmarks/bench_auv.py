"""Performance figures of the AUV module (issue 5).

Run from the repository root::

    .venv/bin/python benchmarks/bench_auv.py            # everything, ~10 min on 2 cores
    .venv/bin/python benchmarks/bench_auv.py --quick    # sweep on 6 of the 27 cases
    .venv/bin/python benchmarks/bench_auv.py --sweep-only [--quick]

The sweep comparison needs an otherwise idle machine: on a 2-core machine shared with
other jobs, two workers only compete with them for the same cores.

Prints:
- offline switched-Riccati computation to convergence: time, steps, set sizes, SDP solves
  (chapter 2; chapter 3 is reported too, it runs to its step bound);
- online mode selection and input (eq. 2.13-2.15), median microseconds per step;
- wall time of a 500 s mission (50,000 steps of 10 ms) and of the collaborative
  cross-current mission;
- the sweep with 1 and with 2 Dask workers.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np

from hri_formal.auv.missions import (
    ControlConfig,
    collaborative_problem,
    design_controllers,
    simulate_mission,
)
from hri_formal.auv.obstacles import ObstacleConfig, obstacle_problem
from hri_formal.auv.scenario import SCENARIO_DIR, load_scenario
from hri_formal.auv.slqr import RedundancyTester, SwitchedPolicy, switched_riccati_sets
from hri_formal.auv.studies import run_sweep, sweep_cases
from hri_formal.auv.vehicle import load_vehicle


def bench_offline(params, out: dict) -> None:
    cfg = ControlConfig()
    design = design_controllers(params, cfg, with_slqr=False)
    tester = RedundancyTester()
    t0 = time.perf_counter()
    srs = switched_riccati_sets(
        collaborative_problem(design),
        epsilon=cfg.epsilon,
        max_steps=cfg.max_riccati_steps,
        hold_steps=cfg.hold_steps,
        scaling=cfg.scaling,
        rtol=cfg.fixed_point_rtol,
        tester=tester,
    )
    out["offline_ch2"] = {
        "seconds": round(time.perf_counter() - t0, 3),
        "steps": srs.steps,
        "samples_per_step": cfg.hold_steps,
        "stop_reason": srs.stop_reason,
        "final_set_size": len(srs.final),
        "max_set_size": max(srs.sizes),
        "sdp_solves": srs.sdp_solves,
        "compiled_sdp_problems": len(tester._cache),
        "epsilon": srs.epsilon,
    }
    ocfg = ObstacleConfig()
    t0 = time.perf_counter()
    srs3 = switched_riccati_sets(
        obstacle_problem(design.model, ocfg),
        epsilon=ocfg.epsilon,
        max_steps=ocfg.max_riccati_steps,
        hold_steps=ocfg.hold_steps,
        scaling=ocfg.scaling,
        tester=tester,
    )
    out["offline_ch3"] = {
        "seconds": round(time.perf_counter() - t0, 3),
        "steps": srs3.steps,
        "stop_reason": srs3.stop_reason,
        "last_change": srs3.last_change,
        "final_set_size": len(srs3.final),
        "max_set_size": max(srs3.sizes),
        "sdp_solves": srs3.sdp_solves,
    }


def bench_cache(params, out: dict) -> None:
    """Time of a design whose Riccati set comes from the cache (computed once first)."""
    import tempfile
    from pathlib import Path

    from hri_formal.auv.missions import riccati_cache

    with tempfile.TemporaryDirectory() as tmp:
        sup = riccati_cache(Path(tmp))
        design_controllers(params, ControlConfig(), riccati=sup)
        t0 = time.perf_counter()
        d = design_controllers(params, ControlConfig(), riccati=sup)
        out["offline_cached"] = {
            "seconds": round(time.perf_counter() - t0, 3),
            "loaded": d.srs_cached,
        }


def bench_online(design, out: dict) -> None:
    cfg = design.config
    policy = SwitchedPolicy(design.srs.final, q_xi=cfg.q_xi, t_xi=cfg.t_xi_s, mode=2)
    rng = np.random.default_rng(0)
    zs = np.column_stack(
        [
            rng.standard_normal((20000, 10)) * [1, 0.05, 0.3, 0.3, 0.1, 0.05, 0.02, 0.05, 3.0, 0.2],
            rng.uniform(0, 1, 20000),
            np.ones(20000),
        ]
    )
    times = []
    for z in zs:
        t0 = time.perf_counter_ns()
        policy.decide(z, 0.01)
        times.append(time.perf_counter_ns() - t0)
    out["online_decide_us"] = {
        "median": round(statistics.median(times) / 1000, 2),
        "p95": round(float(np.percentile(times, 95)) / 1000, 2),
        "set_size": len(design.srs.final),
    }


def bench_missions(design, out: dict) -> None:
    scn = load_scenario(SCENARIO_DIR / "auv_crosscurrent.yaml")
    cur = scn.current.field() if scn.current else None
    for mode in ("auto", "collaborative"):
        t0 = time.perf_counter()
        r = simulate_mission(
            design, scn.waypoint_array(), scn.start.state(), mode, cur, max_time_s=500.0
        )
        out[f"mission_500s_{mode}"] = {
            "wall_s": round(time.perf_counter() - t0, 2),
            "simulated_s": round(r.t[-1], 2),
            "steps": int(round(r.t[-1] / 0.01)),
            "finished": r.finished,
        }


def bench_sweep(design, out: dict, quick: bool) -> None:
    scn = load_scenario(SCENARIO_DIR / "auv_sweep.yaml")
    cases = sweep_cases(scn)
    if quick:
        cases = cases[::5][:6]
    for workers in (1, 2):
        res = run_sweep(scn, workers=workers, design=design, cases=cases)
        out[f"sweep_{workers}_workers"] = {
            "runs": len(res.runs),
            "wall_s": round(res.wall_time_s, 2),
            "finished": res.summary["finished"],
        }
    out["sweep_summary"] = res.summary


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="sweep over 6 cases only")
    ap.add_argument("--skip-sweep", action="store_true")
    ap.add_argument("--sweep-only", action="store_true", help="only the 1 vs 2 workers sweep")
    args = ap.parse_args()
    params = load_vehicle()
    out: dict = {}
    if args.sweep_only:
        bench_sweep(design_controllers(params, ControlConfig()), out, args.quick)
        s1, s2 = out["sweep_1_workers"], out["sweep_2_workers"]
        print(f"sweep {s1['runs']} runs: 1 worker {s1['wall_s']} s, 2 workers {s2['wall_s']} s")
        return
    bench_offline(params, out)
    print(json.dumps({k: out[k] for k in ("offline_ch2", "offline_ch3")}), flush=True)
    bench_cache(params, out)
    print(json.dumps({"offline_cached": out["offline_cached"]}), flush=True)
    design = design_controllers(params, ControlConfig())
    bench_online(design, out)
    print(json.dumps({"online_decide_us": out["online_decide_us"]}), flush=True)
    bench_missions(design, out)
    print(json.dumps({k: v for k, v in out.items() if k.startswith("mission")}), flush=True)
    if not args.skip_sweep:
        bench_sweep(design, out, args.quick)
        print(json.dumps({k: v for k, v in out.items() if k.startswith("sweep")}), flush=True)
    print("--- summary ---")
    c2 = out["offline_ch2"]
    print(
        f"offline Riccati (ch. 2): {c2['seconds']} s, {c2['steps']} steps, stopped at "
        f"{c2['stop_reason']}, final set {c2['final_set_size']}, max {c2['max_set_size']}"
    )
    print(f"offline Riccati from the cache: {out['offline_cached']['seconds']} s")
    print(f"online decide: median {out['online_decide_us']['median']} us/step")
    for mode in ("auto", "collaborative"):
        m = out[f"mission_500s_{mode}"]
        print(f"mission ({mode}): {m['simulated_s']} s simulated in {m['wall_s']} s wall")
    if not args.skip_sweep:
        s1, s2 = out["sweep_1_workers"], out["sweep_2_workers"]
        print(f"sweep {s1['runs']} runs: 1 worker {s1['wall_s']} s, 2 workers {s2['wall_s']} s")


if __name__ == "__main__":
    main()
