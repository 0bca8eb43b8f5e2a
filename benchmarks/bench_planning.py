"""Planning benchmark (issue: foundation).

For one robot on square grids of 20, 50, 100, 150 and 200 cells a side, 12% of the cells
blocked at random (seeded), 5 goals and a final goal (all reachable), prints per size:

- generation + check time of the shortest-plan engine (model generation, NuSMV, plan
  verification; median over the seeds, worker already running), and of the first run on a
  fresh worker (cold, includes starting NuSMV's process);
- side by side, a plain breadth-first search in Python over (cell, goals visited) on the
  same graph, and the ratio of the two (median over the seeds of each seed's ratio; the
  target is at most 3 at 200 x 200);
- where the time of one plan goes (seed 0, median of three runs): model generation (of
  which the labels), NuSMV reading the model (parse, flatten, encode, build the BDDs), the
  breadth-first search, the trace, the transfer to and from the worker, and the plan's
  verification;
- peak memory of the NuSMV job processes (resident set, the largest over the seeds);
- plan moves against the optimum from an independent breadth-first search over
  (cell, goals visited), which must match exactly;
- side by side, the general LTL engine over the same x/y encoding, and the plain encoding a
  first attempt would write (one enumerated cell variable, `case` transitions, LTLSPEC),
  each with a time limit.

Usage: .venv/bin/python benchmarks/bench_planning.py [--sizes 20 50 100 150 200] [--seeds 5]
       [--plain-timeout 120] [--ltl-timeout 120] [--ltl-max-size 100]
"""

from __future__ import annotations

import argparse
import os
import random
import statistics
import sys
import time
from collections import deque

import networkx as nx
from _progress import track

from hri_formal.checker import nusmv
from hri_formal.checker.smv import _labels_context, _names, ltl_model
from hri_formal.core.transition import TransitionSystem, grid_transition_system
from hri_formal.core.workspace import Workspace, cell_prop
from hri_formal.errors import CheckTimeout, ModelCheckerError
from hri_formal.ltl import mission_spec, reach_avoid_parts
from hri_formal.planning import build_model, plan, verify_plan
from hri_formal.planning.reference import optimal_moves
from hri_formal.planning.single import Plan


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


def plain_bfs(ts: TransitionSystem, spec) -> list | None:
    """A plain breadth-first search in Python over (cell, goals visited): the comparator.

    Labels are read from the workspace (goal cells, obstacle cells) once; the search then
    walks the graph's adjacency with a parent dictionary and a deque.
    """
    parts = reach_avoid_parts(spec)
    ws = ts.workspace
    blocked = set().union(*(ws.label_cells(f.arg.name) for f in parts.invariants))
    bit = {}
    for i, r in enumerate(parts.reach):
        for c in ws.label_cells(r.name):
            bit[c] = bit.get(c, 0) | (1 << i)
    final = set(ws.label_cells(parts.final[0].name))
    full = (1 << len(parts.reach)) - 1
    adj = ts.graph.adj
    start = (ts.initial, bit.get(ts.initial, 0))
    parent = {start: None}
    queue = deque([start])
    while queue:
        node = queue.popleft()
        cell, mask = node
        if mask == full and cell in final:
            path = []
            while node is not None:
                path.append(node[0])
                node = parent[node]
            return path[::-1]
        for nxt in adj[cell]:
            if nxt in blocked:
                continue
            succ = (nxt, mask | bit.get(nxt, 0))
            if succ not in parent:
                parent[succ] = node
                queue.append(succ)
    return None


def profile(ts: TransitionSystem, spec, runs: int = 3) -> dict[str, float]:
    """Where the time of one plan goes, seconds (median of ``runs``)."""
    rows = []
    for _ in range(runs):
        t0 = time.perf_counter()
        model = build_model(ts, spec, "shortest")
        t1 = time.perf_counter()
        _labels_context(ts, spec.propositions(), "grid", _names(ts))
        t2 = time.perf_counter()
        res = nusmv.shortest_path_to(model.text, model.target, interleave=model.interleave)
        t3 = time.perf_counter()
        path = tuple(model.decode(v) for v in res.states)
        p = Plan(path, len(path) - 1, model.encoding, spec, 0.0, model)
        verify_plan(ts, p)
        t4 = time.perf_counter()
        rows.append(
            {
                "model generation": t1 - t0,
                "  of which labels": t2 - t1,
                "NuSMV read model": res.phases["read"],
                "NuSMV search": res.phases["search"],
                "NuSMV trace": res.phases["trace"],
                "worker transfer": (t3 - t2) - res.seconds,
                "decode + verification": t4 - t3,
            }
        )
    return {k: statistics.median(r[k] for r in rows) for k in rows[0]}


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
    ap.add_argument("--sizes", type=int, nargs="+", default=[20, 50, 100, 150, 200])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--plain-timeout", type=float, default=120.0)
    ap.add_argument("--ltl-timeout", type=float, default=120.0)
    ap.add_argument(
        "--ltl-max-size",
        type=int,
        default=100,
        help="largest grid for the two LTL-engine columns (slow)",
    )
    args = ap.parse_args(argv)

    print(f"load average (1, 5, 15 min): {', '.join(f'{x:.1f}' for x in os.getloadavg())}")
    print(
        f"{'grid':>8} | {'shortest median':>15} {'cold':>7} {'peak MB':>8} {'optimal':>9} | "
        f"{'plain BFS':>9} {'ratio':>6} | "
        f"{'ltl x/y (seed 0)':>18} | {'plain enum+LTL (seed 0)':>24}"
    )
    ok = True
    profiles = {}
    for n in track(args.sizes, "grid sizes"):
        nusmv.peak_memory_mb(reset=True)  # peak memory per size
        times, matches, bfs_times, ratios = [], 0, [], []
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
            t0 = time.perf_counter()
            plain_path = plain_bfs(ts, spec)
            bfs_times.append(time.perf_counter() - t0)
            ratios.append(dt / bfs_times[-1])
            best = optimal_moves(ts, reach_avoid_parts(spec))
            if plain_path is None or len(plain_path) - 1 != best:
                ok = False
                print(
                    f"  seed {seed}: the plain search disagrees with the reference", file=sys.stderr
                )
            matches += p.moves == best
            if p.moves != best:
                ok = False
                print(f"  seed {seed}: plan has {p.moves} moves, optimum {best}", file=sys.stderr)
        mem = nusmv.peak_memory_mb(reset=True)
        ts0, spec0 = instance(n, 0)
        profiles[n] = profile(ts0, spec0)
        if n <= args.ltl_max_size:
            ltl = timed_ltl(ts0, spec0, args.ltl_timeout)
            plain = timed_ltl(plain_system(ts0), spec0, args.plain_timeout)
        else:
            ltl = plain = "skipped"
        print(
            f"{n:>4}x{n:<3} | {statistics.median(times):>13.3f} s {cold:>5.2f} s {mem:>8.0f} "
            f"{matches:>4}/{args.seeds:<4} | {statistics.median(bfs_times):>7.3f} s "
            f"{statistics.median(ratios):>5.2f}x | {ltl:>18} | {plain:>24}",
            flush=True,
        )
    print("\nwhere the time of one plan goes (seed 0, seconds, median of 3 runs):")
    names = list(next(iter(profiles.values())))
    print(f"{'':<24}" + "".join(f"{f'{n}x{n}':>10}" for n in profiles))
    for name in names:
        print(f"{name:<24}" + "".join(f"{profiles[n][name]:>10.3f}" for n in profiles))
    print(f"load average (1, 5, 15 min): {', '.join(f'{x:.1f}' for x in os.getloadavg())}")
    nusmv.shutdown()
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
