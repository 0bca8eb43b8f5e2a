"""Planning benchmark (issue: foundation).

For one robot on square grids of 20, 50, 100 and 150 cells a side, 12% of the cells blocked
at random (seeded), 5 goals and a final goal (all reachable), prints per size:

- generation + check time of the shortest-plan engine (model generation, NuSMV, plan
  verification; median over the seeds, worker already running), and of the first run on a
  fresh worker (cold, includes starting NuSMV's process);
- peak memory of the NuSMV job processes (resident set, the largest over the seeds);
- plan moves against the optimum from an independent breadth-first search over
  (cell, goals visited), which must match exactly;
- side by side, the general LTL engine over the same x/y encoding, and the plain encoding a
  first attempt would write (one enumerated cell variable, `case` transitions, LTLSPEC),
  each with a time limit.

Usage: .venv/bin/python benchmarks/bench_planning.py [--sizes 20 50 100 150] [--seeds 5]
       [--plain-timeout 120] [--ltl-timeout 120]
"""

from __future__ import annotations

import argparse
import random
import statistics
import sys
import time

import networkx as nx

from hri_formal.checker import nusmv
from hri_formal.checker.smv import ltl_model
from hri_formal.core.transition import TransitionSystem, grid_transition_system
from hri_formal.core.workspace import Workspace, cell_prop
from hri_formal.errors import CheckTimeout, ModelCheckerError
from hri_formal.ltl import mission_spec, reach_avoid_parts
from hri_formal.planning import plan
from hri_formal.planning.reference import optimal_moves


def instance(n: int, seed: int, blocked: float = 0.12, goals: int = 5):
    """A random n x n workspace, a start and reachable goals (seeded)."""
    rng = random.Random(seed * 1000 + n)
    cells = [(x, y) for y in range(n) for x in range(n)]
    while True:
        obstacles = set(rng.sample(cells, int(round(blocked * n * n))))
        free = [c for c in cells if c not in obstacles]
        start = rng.choice(free)
        ws = Workspace(n, n, obstacle_cells=frozenset(obstacles))
        ts = grid_transition_system(ws, start)
        component = nx.node_connected_component(ts.graph.subgraph(free).to_undirected(), start)
        candidates = sorted(component - {start})
        if len(candidates) > goals + 1:
            break
    chosen = rng.sample(candidates, goals + 1)
    spec = mission_spec(
        [cell_prop(c) for c in chosen[:goals]], [cell_prop(chosen[goals])], ["obstacle"]
    )
    return ts, spec


def plain_system(ts: TransitionSystem) -> TransitionSystem:
    """The same system without grid information: generated with one enumerated variable."""
    return TransitionSystem(ts.graph, ts.initial, ts.labeling, ts.propositions, None, ts.workspace)


def timed_ltl(ts: TransitionSystem, spec, timeout: float) -> str:
    model = ltl_model(ts, spec)
    t0 = time.perf_counter()
    try:
        (res,) = nusmv.check_ltl(model.text, timeout=timeout, reorder=False)
    except CheckTimeout:
        return f">{timeout:.0f} s"
    except ModelCheckerError as exc:
        return f"failed ({str(exc).splitlines()[0][:40]})"
    mem = nusmv.peak_memory_mb(reset=True)
    assert not res.holds
    return f"{time.perf_counter() - t0:.2f} s, {mem:.0f} MB"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--sizes", type=int, nargs="+", default=[20, 50, 100, 150])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--plain-timeout", type=float, default=120.0)
    ap.add_argument("--ltl-timeout", type=float, default=120.0)
    args = ap.parse_args(argv)

    print(
        f"{'grid':>8} | {'shortest median':>15} {'cold':>7} {'peak MB':>8} {'optimal':>9} | "
        f"{'ltl x/y (seed 0)':>18} | {'plain enum+LTL (seed 0)':>24}"
    )
    ok = True
    for n in args.sizes:
        nusmv.peak_memory_mb(reset=True)  # peak memory per size
        times, matches = [], 0
        cold = None
        for seed in range(args.seeds):
            ts, spec = instance(n, seed)
            t0 = time.perf_counter()
            p = plan(ts, spec, engine="shortest")
            dt = time.perf_counter() - t0
            if cold is None:
                cold = dt
                t0 = time.perf_counter()
                p = plan(ts, spec, engine="shortest")
                dt = time.perf_counter() - t0
            times.append(dt)
            best = optimal_moves(ts, reach_avoid_parts(spec))
            matches += p.moves == best
            if p.moves != best:
                ok = False
                print(f"  seed {seed}: plan has {p.moves} moves, optimum {best}", file=sys.stderr)
        mem = nusmv.peak_memory_mb(reset=True)
        ts0, spec0 = instance(n, 0)
        ltl = timed_ltl(ts0, spec0, args.ltl_timeout)
        plain = timed_ltl(plain_system(ts0), spec0, args.plain_timeout)
        print(
            f"{n:>4}x{n:<3} | {statistics.median(times):>13.3f} s {cold:>5.2f} s {mem:>8.0f} "
            f"{matches:>4}/{args.seeds:<4} | {ltl:>18} | {plain:>24}",
            flush=True,
        )
    nusmv.shutdown()
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
