"""Cheapest plans for LTL tasks (issue 13): the optimal engine against the reference and `ltl`.

On seeded random square grids (12% of the cells blocked; labels a, b, c on 2 x 2 blocks of
free cells reachable from the start) and four task families

- sequencing  F (a & F (b & F c)) & G !obstacle
- until       (!b U a) & F b & G !obstacle
- patrolling  G F a & G F b & G !obstacle
- response    G F a & G (a -> X F b) & G !obstacle

prints per family and size: the optimal engine's cost (prefix moves + weight * loop moves)
against the optimum of the independent explicit product search
(hri_formal.planning.reference.optimal_lasso), which must be equal on every instance; the
median times of the optimal engine, of the reference and of the plain LTLSPEC engine
(`ltl`, worker already running, model generation and plan verification included); and the
`ltl` engine's cost relative to the optimum. Exits 1 if any cost differs.

Usage: .venv/bin/python benchmarks/bench_ltl.py [--sizes 10 20 40 60] [--seeds 3]
       [--weight 1] [--families sequencing until patrolling response]
"""

from __future__ import annotations

import argparse
import random
import statistics
import sys
import time
from fractions import Fraction

import networkx as nx

from hri_formal.checker import nusmv
from hri_formal.core.transition import TransitionSystem, grid_transition_system
from hri_formal.core.workspace import Workspace
from hri_formal.ltl import parse
from hri_formal.planning import plan
from hri_formal.planning.reference import optimal_lasso
from hri_formal.planning.single import move_costs

FAMILIES = {
    "sequencing": "F (a & F (b & F c)) & G !obstacle",
    "until": "(!b U a) & F b & G !obstacle",
    "patrolling": "G F a & G F b & G !obstacle",
    "response": "G F a & G (a -> X F b) & G !obstacle",
}


def instance(n: int, seed: int, blocked: float = 0.12) -> TransitionSystem:
    """A random n x n grid with regions a, b, c (2 x 2 blocks, free cells only), seeded."""
    rng = random.Random(seed * 7919 + n)
    cells = [(x, y) for y in range(n) for x in range(n)]
    while True:
        obstacles = frozenset(rng.sample(cells, int(round(blocked * n * n))))
        free = [c for c in cells if c not in obstacles]
        start = rng.choice(free)
        g = grid_transition_system(Workspace(n, n, obstacle_cells=obstacles), start).graph
        comp = nx.node_connected_component(g.subgraph(free).to_undirected(), start)
        corners = rng.sample(sorted(comp - {start}), 3)
        regions = {}
        for name, (x, y) in zip("abc", corners, strict=True):
            block = {(x + dx, y + dy) for dx in (0, 1) for dy in (0, 1)}
            regions[name] = frozenset(c for c in block if c in comp and c != start)
        if all(regions.values()):
            ws = Workspace(n, n, obstacle_cells=obstacles, regions=regions)
            return grid_transition_system(ws, start)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--sizes", type=int, nargs="+", default=[10, 20, 40, 60])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--weight", type=float, default=1.0, help="loop-move weight")
    ap.add_argument(
        "--families", nargs="+", choices=sorted(FAMILIES), default=list(FAMILIES),
        help="task families to run (default: all)",
    )
    args = ap.parse_args(argv)
    loop_cost, prefix_cost = move_costs(args.weight)
    weight = Fraction(loop_cost, prefix_cost)
    plan(instance(6, 0), parse("G F a"), "optimal")  # start the NuSMV worker
    print(f"weight {float(weight):g}; {args.seeds} seeds per size; times are medians")
    header = (
        f"{'family':<11} {'n':>3} {'cost':>7} {'optimum':>7} {'equal':>5} "
        f"{'optimal s':>9} {'ref s':>6} {'ltl s':>6} {'opt/ltl':>7} {'ltl cost':>8}"
    )
    print(header)
    mismatches = 0
    for family in args.families:
        spec = parse(FAMILIES[family])
        for n in args.sizes:
            costs, optima, t_opt, t_ref, t_ltl, ltl_ratio = [], [], [], [], [], []
            equal = 0
            for seed in range(args.seeds):
                ts = instance(n, seed)
                t0 = time.perf_counter()
                ref = optimal_lasso(ts, spec, weight)
                t_ref.append(time.perf_counter() - t0)
                t0 = time.perf_counter()
                p = plan(ts, spec, "optimal", weight=args.weight)
                t_opt.append(time.perf_counter() - t0)
                t0 = time.perf_counter()
                q = plan(ts, spec, "ltl", weight=args.weight)
                t_ltl.append(time.perf_counter() - t0)
                assert ref is not None, "every instance has a plan"
                costs.append(p.cost)
                optima.append(float(ref.cost))
                if Fraction(p.prefix_moves) + weight * p.loop_moves == ref.cost:
                    equal += 1
                else:
                    mismatches += 1
                ltl_ratio.append(q.cost / float(ref.cost))
            mo, ml = statistics.median(t_opt), statistics.median(t_ltl)
            print(
                f"{family:<11} {n:>3} {statistics.median(costs):>7g} "
                f"{statistics.median(optima):>7g} {equal:>2}/{args.seeds:<2} "
                f"{mo:>9.2f} {statistics.median(t_ref):>6.2f} {ml:>6.2f} {mo / ml:>7.2f} "
                f"{min(ltl_ratio):.2f}-{max(ltl_ratio):.2f}x"
            )
    nusmv.shutdown()
    print(
        "costs equal to the optimum on every instance"
        if not mismatches
        else f"{mismatches} instance(s) with a cost other than the optimum"
    )
    return 1 if mismatches else 0


if __name__ == "__main__":
    sys.exit(main())
