"""Scaling benchmark (issue: multi-robot mission): decomposition against a centralized model.

On the Moving AI map random-64-64-10 (64 x 64, 10% blocked), for teams of 1, 2, 4, 8, 16
and 32 robots with seeded random starts and goals (each goal a final goal, every obstacle
known), prints the wall time of

- the decomposed mission (`hri run` without figures: each robot plans alone with NuSMV,
  collisions are handled by the protocol of section 4.3.1), with its success and sum of
  costs; and
- one centralized NuSMV model of the whole team (the product of the robots' transition
  systems with the collision constraints, `hri_formal.planning.single.plan_joint`), with a time
  limit; once it passes the limit (300 s by default) it is not tried for larger teams.

Usage: .venv/bin/python benchmarks/bench_scaling.py [--robots 1 2 4 8 16 32] [--limit 300]
       [--seed 0] [--map ../shared/benchmarks/mapf/maps-all/random-64-64-10.map]
"""

from __future__ import annotations

import argparse
import random
import sys
import time
from pathlib import Path

import networkx as nx
from _progress import track

from hri_formal.core.transition import grid_transition_system
from hri_formal.core.workspace import Workspace, cell_prop
from hri_formal.errors import CheckTimeout, ModelCheckerError, NoPlanError
from hri_formal.ltl import mission_spec
from hri_formal.mission import check_log, run_mission
from hri_formal.mission.report import arrival_step, decision_cells
from hri_formal.planning import plan_joint
from hri_formal.scenario import scenario_from_dict
from hri_formal.scenario.movingai import read_map

ROOT = Path(__file__).resolve().parent.parent


def team(m, n: int, seed: int) -> list[tuple[tuple[int, int], tuple[int, int]]]:
    """n (start, goal) pairs in the largest free component, all distinct (seeded)."""
    ws = Workspace(m.width, m.height, obstacle_cells=m.blocked)
    ts = grid_transition_system(ws, (0, 0))
    free = ts.graph.subgraph(ws.free_cells).to_undirected()
    big = sorted(max(nx.connected_components(free), key=len))
    rng = random.Random(seed)
    cells = rng.sample(big, 2 * n)
    return list(zip(cells[:n], cells[n:], strict=True))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--robots", type=int, nargs="+", default=[1, 2, 4, 8, 16, 32])
    ap.add_argument("--limit", type=float, default=300.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--map",
        type=Path,
        default=ROOT.parent / "shared" / "benchmarks" / "mapf" / "maps-all" / "random-64-64-10.map",
    )
    args = ap.parse_args(argv)
    m = read_map(args.map)
    print(f"map {args.map.name}: {m.width} x {m.height}, {len(m.blocked)} blocked cells")
    print(
        f"{'robots':>6} | {'decomposed s':>12} {'ok':>3} {'SoC':>6} | "
        f"{'centralized s':>14} {'makespan':>8}"
    )
    central_alive = True
    for n in track(args.robots, "team sizes"):
        pairs = team(m, n, args.seed)
        data = {
            "name": f"scaling-{n}",
            "obstacles_known": True,
            "workspace": {
                "cols": m.width,
                "rows": m.height,
                "obstacles": [list(c) for c in sorted(m.blocked)],
            },
            "robots": [
                {"id": f"r{i + 1}", "start": list(s), "final_goals": [list(g)]}
                for i, (s, g) in enumerate(pairs)
            ],
            "max_steps": 50000,
        }
        sc = scenario_from_dict(data, f"scaling n={n}")
        t0 = time.perf_counter()
        log = run_mission(sc)
        dec = time.perf_counter() - t0
        res = check_log(log)
        soc = sum(
            arrival_step(decision_cells(log, r.id), next(iter(r.final_goals[0].cells)))
            for r in sc.robots
        )
        ok = res["all_goals_reached"] and res["collisions"] == 0
        central = "skipped"
        makespan = "-"
        if central_alive:
            systems = {r.id: grid_transition_system(sc.workspace, r.start) for r in sc.robots}
            specs = {
                r.id: mission_spec(
                    final_goals=[cell_prop(next(iter(r.final_goals[0].cells)))],
                    obstacles=["obstacle"],
                )
                for r in sc.robots
            }
            t0 = time.perf_counter()
            try:
                jp = plan_joint(systems, specs, timeout=args.limit)
                central = f"{time.perf_counter() - t0:.2f}"
                makespan = str(jp.makespan)
            except CheckTimeout:
                central = f">{args.limit:.0f}"
                central_alive = False
            except (ModelCheckerError, NoPlanError) as exc:
                central = f"failed: {str(exc).splitlines()[0][:30]}"
                central_alive = False
        print(
            f"{n:>6} | {dec:>12.2f} {'yes' if ok else 'NO':>3} {soc:>6} | "
            f"{central:>14} {makespan:>8}",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
