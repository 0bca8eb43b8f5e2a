"""Moving AI multi-agent path-finding benchmark: team missions at scale (issue 14).

For each map and team size k, the first k agents of the map's ``-random-1`` scenario run as
a mission (``hri run`` without figures: all obstacles known, each agent's goal a final
goal, every robot hears every other). Printed per instance:

- success by the independent check of the record (every agent at its goal) and the
  conflicts it counts (vertex, swap, too close) and obstacle contacts, which must be 0;
- the sum of costs (each agent's arrival step at its goal, the last time it arrives and
  then stays, summed), the lower bound (the sum of single-agent shortest distances,
  4-connected), their ratio and the makespan;
- wall time, the processor time of this process and of the NuSMV jobs, the NuSMV jobs
  and the plans; the load average of the machine at the end (it is shared);
- where the wall time went (``--phases``): sensing and sharing, planning (the rest of
  the planning round), model generation (SMV text or the data of a resident-model query),
  NuSMV, verification of the plans (the evaluator and the reservation check), the
  collision protocol, simulation of the motion, the trust update.

The targets of issue 14: room-32-32-4, warehouse-10-20-10-2-1 and random-64-64-10 at
k = 100 in under 60 s each with SoC/LB <= 1.25 and zero conflicts; k = 200 finishes on
warehouse-10-20-10-2-1 and random-64-64-10 (``--targets`` runs exactly these and prints
met / not met). random-64-64-10 has no published scenario in our set: its
``-random-1.scen`` is generated (``hri_formal.scenario.movingai.random_scen``, seed 1) and
shipped in ``tests/data/movingai/``, where the script also looks for every file it does
not find in ``--bench-dir``.

After the first planning round (prioritized planning) the team's joint plan is improved by
large-neighbourhood search (``protocol.improve_queries``, :mod:`hri_formal.mission.improve`)
within a budget of single-agent model-checker queries, set on the scenario data: by
default the budget of :data:`BUDGETS` for the map (chosen so that each k = 100 instance
fits the 60 s target on this 2-core machine: a query costs about 30-60 ms on room and
random-64, about 250 ms on warehouse, whose plans are longer and whose map is larger), else
:data:`DEFAULT_BUDGET`; ``--improve-queries N`` sets one budget for every instance
(0: prioritized planning alone, as before). Printed per instance: the queries made, the
sum of costs before and after, and the improvement's wall time.

The reference solver's figures (pymapf's PIBT / LaCAM) are not computed by this script:
it only says whether ``pymapf`` is installed (it is never a dependency).

Usage: .venv/bin/python benchmarks/bench_mapf.py [--targets] [--maps room-32-32-4 ...]
       [--agents 100 200] [--fast | --no-fast] [--phases] [--timeout 60]
       [--improve-queries N]
       [--bench-dir ../shared/benchmarks/mapf]
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
import time
from pathlib import Path

import networkx as nx
from _phases import phase_line, timed_phases

from hri_formal.checker import nusmv
from hri_formal.core.transition import grid_transition_system
from hri_formal.mission import check_log, replanning, run_mission
from hri_formal.mission.report import arrival_step, decision_cells
from hri_formal.scenario import scenario_from_dict
from hri_formal.scenario.movingai import scenario_data

ROOT = Path(__file__).resolve().parent.parent
SHIPPED = ROOT / "tests" / "data" / "movingai"
TARGETS = [
    ("room-32-32-4", 100),
    ("warehouse-10-20-10-2-1", 100),
    ("random-64-64-10", 100),
    ("warehouse-10-20-10-2-1", 200),
    ("random-64-64-10", 200),
]
BUDGETS = {"room-32-32-4": 500, "warehouse-10-20-10-2-1": 40, "random-64-64-10": 150}
DEFAULT_BUDGET = 200
TIME_TARGET = 60.0
RATIO_TARGET = 1.25


def find(bench_dir: Path, name: str) -> Path:
    """Return the benchmark file ``name`` from ``bench_dir`` (or its maps-all/) or the repo."""
    for d in (bench_dir, bench_dir / "maps-all", SHIPPED):
        if (d / name).is_file():
            return d / name
    raise FileNotFoundError(f"{name} is neither in {bench_dir} nor in {SHIPPED}")


def lower_bound(sc) -> int:
    """Sum of the single-agent 4-connected shortest distances (a lower bound on the SoC)."""
    ws = sc.workspace
    free = grid_transition_system(ws, sc.robots[0].start).graph.subgraph(ws.free_cells)
    total = 0
    for r in sc.robots:
        total += nx.shortest_path_length(free, r.start, next(iter(r.final_goals[0].cells)))
    return total


def reference(map_path: Path, scen_path: Path, k: int) -> str:
    """A note on the reference solver (pymapf is optional and has no adapter here yet)."""
    if importlib.util.find_spec("pymapf") is None:
        return "pymapf not installed (optional; never a dependency)"
    return f"pymapf is installed, but this script has no adapter for it ({map_path.name}, k={k})"


def run_instance(name: str, k: int, args: argparse.Namespace) -> dict:
    """Run one instance and return its figures."""
    map_path = find(args.bench_dir, f"{name}.map")
    scen_path = find(args.bench_dir, f"{name}-random-1.scen")
    data = scenario_data(map_path, scen_path, k)
    budget = (
        BUDGETS.get(name, DEFAULT_BUDGET) if args.improve_queries is None else args.improve_queries
    )
    data["protocol"] = {**data.get("protocol", {}), "improve_queries": budget}
    sc = scenario_from_dict(data, f"{name}-random-1 k={k}")
    nusmv.job_cpu_seconds(reset=True)
    cpu0 = time.process_time()
    t0 = time.perf_counter()
    improve_wall = [0.0]
    original = replanning.improve_plans

    def timed_improve(m):
        t = time.perf_counter()
        try:
            return original(m)
        finally:
            improve_wall[0] += time.perf_counter() - t

    replanning.improve_plans = timed_improve
    try:
        with timed_phases() as phases:
            log = run_mission(sc, timeout=args.timeout, fast=args.fast)
    finally:
        replanning.improve_plans = original
    wall = time.perf_counter() - t0
    cpu = time.process_time() - cpu0
    job_cpu = nusmv.job_cpu_seconds()
    res = check_log(log)
    soc = makespan = 0
    for r in sc.robots:
        a = arrival_step(decision_cells(log, r.id), next(iter(r.final_goals[0].cells)))
        soc += a
        makespan = max(makespan, a)
    lb = lower_bound(sc)
    plans = sum(1 for e in log.events if e["type"] == "replan")
    improved = [e for e in log.events if e["type"] == "improve"]
    return {
        "name": name,
        "k": k,
        "ok": res["all_goals_reached"],
        "conflicts": res["collisions"],
        "contacts": res["obstacle_contacts"],
        "soc": soc,
        "lb": lb,
        "ratio": soc / lb if lb else float("nan"),
        "makespan": makespan,
        "wall": wall,
        "cpu": cpu,
        "job_cpu": job_cpu,
        "jobs": int(phases.get("nusmv calls", 0)),
        "plans": plans,
        "load": os.getloadavg()[0],
        "phases": dict(phases),
        "budget": budget,
        "improve": {
            "queries": sum(e["queries"] for e in improved),
            "before": improved[0]["cost_before"] if improved else None,
            "after": improved[-1]["cost_after"] if improved else None,
            "changed": sum(len(e["plans"]) for e in improved),
            "wall": improve_wall[0],
        },
        "ref": reference(map_path, scen_path, k) if args.reference else "",
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--targets", action="store_true", help="run the targets of issue 14")
    ap.add_argument(
        "--maps", nargs="+", default=["room-32-32-4", "warehouse-10-20-10-2-1", "random-64-64-10"]
    )
    ap.add_argument("--agents", type=int, nargs="+", default=[100])
    ap.add_argument(
        "--fast",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="discrete record only, no continuous motion at full rate (default: on)",
    )
    ap.add_argument("--phases", action="store_true", help="print where the wall time went")
    ap.add_argument("--reference", action=argparse.BooleanOptionalAction, default=True)
    ap.add_argument("--timeout", type=float, default=60.0, help="time limit of each NuSMV job")
    ap.add_argument(
        "--improve-queries",
        type=int,
        default=None,
        help="budget of the improvement for every instance (default: BUDGETS per map; 0: off)",
    )
    ap.add_argument(
        "--bench-dir", type=Path, default=ROOT.parent / "shared" / "benchmarks" / "mapf"
    )
    args = ap.parse_args(argv)
    cases = TARGETS if args.targets else [(m, k) for m in args.maps for k in args.agents]
    print(f"machine: {os.cpu_count()} cores; fast={args.fast}")
    print(
        f"{'instance':<30} {'ok':>3} {'conf':>4} {'cont':>4} {'SoC':>6} {'LB':>6} "
        f"{'SoC/LB':>7} {'mksp':>5} {'wall s':>7} {'cpu s':>6} {'NuSMV cpu':>9} "
        f"{'jobs':>5} {'plans':>5} {'load':>5}"
    )
    failures = 0
    for name, k in cases:
        r = run_instance(name, k, args)
        good = r["ok"] and r["conflicts"] == 0 and r["contacts"] == 0
        failures += not good
        print(
            f"{name + ' k=' + str(k):<30} {'yes' if r['ok'] else 'NO':>3} {r['conflicts']:>4} "
            f"{r['contacts']:>4} {r['soc']:>6} {r['lb']:>6} {r['ratio']:>7.3f} "
            f"{r['makespan']:>5} {r['wall']:>7.1f} {r['cpu']:>6.1f} {r['job_cpu']:>9.1f} "
            f"{r['jobs']:>5} {r['plans']:>5} {r['load']:>5.1f}",
            flush=True,
        )
        imp = r["improve"]
        if imp["before"] is not None:
            print(
                f"    improvement: {imp['queries']} of {r['budget']} queries, SoC of the plans "
                f"{imp['before']} -> {imp['after']} ({imp['before'] / r['lb']:.3f} -> "
                f"{imp['after'] / r['lb']:.3f} LB), {imp['changed']} plans changed, "
                f"{imp['wall']:.1f} s wall",
                flush=True,
            )
        else:
            print(f"    improvement: none (budget {r['budget']})", flush=True)
        if args.phases:
            print(f"    phases (wall s): {phase_line(r['phases'])}", flush=True)
        if r["ref"]:
            print(f"    reference: {r['ref']}", flush=True)
        if args.targets:
            met = good and r["ratio"] <= RATIO_TARGET
            if k <= 100:
                met = met and r["wall"] < TIME_TARGET
                goal = f"< {TIME_TARGET:.0f} s, SoC/LB <= {RATIO_TARGET}, 0 conflicts"
            else:
                met = good
                goal = "finishes, 0 conflicts"
            print(f"    target ({goal}): {'met' if met else 'NOT met'}", flush=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
