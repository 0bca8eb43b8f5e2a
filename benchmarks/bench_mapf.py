"""Moving AI multi-agent path-finding benchmark (issue: multi-robot mission).

For empty-16-16, random-32-32-10 and room-32-32-4, the first k = 10, 20, 30 agents of their
`-random-1` scenarios, runs the mission (`hri run` without figures: all obstacles known,
each agent's goal a final goal) and prints: success (the independent check: every agent at
its goal, zero collisions), the sum of costs (each agent's arrival step at its goal, the
last time it arrives and then stays, summed), the makespan, the sum of single-agent
shortest distances (a lower bound on the sum of costs), their ratio, and the wall time.

Usage: .venv/bin/python benchmarks/bench_mapf.py [--maps empty-16-16 ...] [--agents 10 20 30]
       [--bench-dir ../shared/benchmarks/mapf]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import networkx as nx
from _progress import track

from hri_formal.core.transition import grid_transition_system
from hri_formal.mission import check_log, run_mission
from hri_formal.mission.report import arrival_step, decision_cells
from hri_formal.scenario import scenario_from_dict
from hri_formal.scenario.movingai import scenario_data

ROOT = Path(__file__).resolve().parent.parent


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--maps", nargs="+", default=["empty-16-16", "random-32-32-10", "room-32-32-4"])
    ap.add_argument("--agents", type=int, nargs="+", default=[10, 20, 30])
    ap.add_argument(
        "--bench-dir", type=Path, default=ROOT.parent / "shared" / "benchmarks" / "mapf"
    )
    args = ap.parse_args(argv)
    print(
        f"{'instance':<28} {'ok':>3} {'coll':>4} {'SoC':>6} {'LB':>6} {'SoC/LB':>7} "
        f"{'makespan':>8} {'wall s':>7}"
    )
    failures = 0
    for name in track(args.maps, "maps"):
        for k in args.agents:
            data = scenario_data(
                args.bench_dir / f"{name}.map", args.bench_dir / f"{name}-random-1.scen", k
            )
            sc = scenario_from_dict(data, f"{name}-random-1 k={k}")
            t0 = time.perf_counter()
            log = run_mission(sc)
            wall = time.perf_counter() - t0
            res = check_log(log)
            soc = makespan = lb = 0
            free = grid_transition_system(sc.workspace, sc.robots[0].start).graph.subgraph(
                sc.workspace.free_cells
            )
            for r in sc.robots:
                goal = next(iter(r.final_goals[0].cells))
                a = arrival_step(decision_cells(log, r.id), goal)
                soc += a
                makespan = max(makespan, a)
                lb += nx.shortest_path_length(free, r.start, goal)
            ok = res["all_goals_reached"] and res["collisions"] == 0
            failures += not ok
            print(
                f"{name + ' k=' + str(k):<28} {'yes' if ok else 'NO':>3} "
                f"{res['collisions']:>4} {soc:>6} {lb:>6} "
                f"{soc / lb if lb else float('nan'):>7.3f} {makespan:>8} {wall:>7.1f}",
                flush=True,
            )
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
