"""Scaling benchmark (issue 14): the decomposed mission against the centralized product model.

On the Moving AI map random-64-64-10 (64 x 64, 10 % blocked), for teams of 1, 2, 4, ...,
128 robots (the first n agents of ``random-64-64-10-random-1.scen``, generated with the
Moving AI conventions and shipped in ``tests/data/movingai/``; each goal a final goal,
every obstacle known), prints

- the decomposed mission (``hri run`` without figures: each robot plans with NuSMV around
  the others' plans, section 4.3.1's protocol on top): wall and processor time (this
  process and the NuSMV jobs), success, conflicts, sum of costs and its ratio to the sum
  of single-agent distances; and
- one centralized NuSMV model of the whole team (the product of the robots' transition
  systems with the collision constraints, :func:`hri_formal.planning.plan_joint`) with a
  time limit (``--limit``, default 60 s): its wall time and makespan, or ``>limit`` where
  it times out; once it has timed out it is not tried for larger teams;

and with ``--plot FILE`` draws both curves (wall time against team size, log-log), the
centralized time-outs marked at the limit.

Usage: .venv/bin/python benchmarks/bench_scaling.py [--robots 1 2 4 8 16 32 64 128]
       [--limit 60] [--plot out/scaling.png] [--fast | --no-fast]
       [--map tests/data/movingai/random-64-64-10.map]
       [--scen tests/data/movingai/random-64-64-10-random-1.scen]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import networkx as nx
from _progress import track

from hri_formal.checker import nusmv
from hri_formal.core.transition import grid_transition_system
from hri_formal.core.workspace import cell_prop
from hri_formal.errors import CheckTimeout, ModelCheckerError, NoPlanError
from hri_formal.ltl import mission_spec
from hri_formal.mission import check_log, run_mission
from hri_formal.mission.report import arrival_step, decision_cells
from hri_formal.planning import plan_joint
from hri_formal.scenario import scenario_from_dict
from hri_formal.scenario.movingai import scenario_data

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data" / "movingai"


def decomposed(sc, fast: bool) -> dict:
    """Run the mission and return its figures."""
    nusmv.job_cpu_seconds(reset=True)
    cpu0 = time.process_time()
    t0 = time.perf_counter()
    log = run_mission(sc, fast=fast)
    wall = time.perf_counter() - t0
    res = check_log(log)
    ws = sc.workspace
    free = grid_transition_system(ws, sc.robots[0].start).graph.subgraph(ws.free_cells)
    soc = lb = 0
    for r in sc.robots:
        goal = next(iter(r.final_goals[0].cells))
        soc += arrival_step(decision_cells(log, r.id), goal)
        lb += nx.shortest_path_length(free, r.start, goal)
    return {
        "wall": wall,
        "cpu": time.process_time() - cpu0,
        "job_cpu": nusmv.job_cpu_seconds(),
        "ok": res["all_goals_reached"],
        "conflicts": res["collisions"],
        "soc": soc,
        "ratio": soc / lb if lb else 1.0,
    }


def centralized(sc, limit: float) -> tuple[str, float | None, str]:
    """Plan the team with one product model; return (status, seconds, makespan)."""
    systems = {r.id: grid_transition_system(sc.workspace, r.start) for r in sc.robots}
    specs = {
        r.id: mission_spec(
            final_goals=[cell_prop(next(iter(r.final_goals[0].cells)))], obstacles=["obstacle"]
        )
        for r in sc.robots
    }
    t0 = time.perf_counter()
    try:
        jp = plan_joint(systems, specs, timeout=limit)
    except CheckTimeout:
        return "timeout", None, "-"
    except (ModelCheckerError, NoPlanError) as exc:
        return f"failed: {str(exc).splitlines()[0][:30]}", None, "-"
    return "ok", time.perf_counter() - t0, str(jp.makespan)


def plot(path: Path, rows: list[dict], limit: float) -> None:
    """Draw wall time against team size for both approaches."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    ns = [r["n"] for r in rows]
    ax.plot(ns, [r["wall"] for r in rows], "o-", label="decomposed mission (wall)")
    ax.plot(ns, [r["cpu"] + r["job_cpu"] for r in rows], "s--", label="decomposed (CPU)")
    done = [r for r in rows if r["central"] == "ok"]
    ax.plot([r["n"] for r in done], [r["central_s"] for r in done], "^-", label="centralized")
    out = [r for r in rows if r["central"] == "timeout"]
    if out:
        ax.plot(
            [r["n"] for r in out],
            [limit] * len(out),
            "rx",
            ms=10,
            label=f"centralized: time-out at {limit:g} s",
        )
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xlabel("robots")
    ax.set_ylabel("seconds")
    ax.set_title("random-64-64-10: decomposed against centralized")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="lower right", fontsize="small")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120, bbox_inches="tight")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--robots", type=int, nargs="+", default=[1, 2, 4, 8, 16, 32, 64, 128])
    ap.add_argument("--limit", type=float, default=60.0)
    ap.add_argument("--plot", type=Path, default=None)
    ap.add_argument("--fast", action=argparse.BooleanOptionalAction, default=True)
    ap.add_argument("--map", type=Path, default=DATA / "random-64-64-10.map")
    ap.add_argument("--scen", type=Path, default=DATA / "random-64-64-10-random-1.scen")
    args = ap.parse_args(argv)
    print(f"map {args.map.name}, scenario {args.scen.name}; {os.cpu_count()} cores")
    print(
        f"{'robots':>6} | {'wall s':>7} {'cpu s':>6} {'NuSMV':>6} {'ok':>3} {'conf':>4} "
        f"{'SoC':>6} {'SoC/LB':>6} | {'centralized s':>13} {'makespan':>8} | {'load':>4}"
    )
    rows = []
    central_alive = True
    for n in track(args.robots, "team sizes"):
        data = scenario_data(args.map, args.scen, n)
        sc = scenario_from_dict(data, f"scaling n={n}")
        d = decomposed(sc, args.fast)
        status, secs, makespan = ("skipped", None, "-")
        if central_alive:
            status, secs, makespan = centralized(sc, args.limit)
            central_alive = status == "ok"
        shown = (
            f"{secs:.2f}"
            if secs is not None
            else (f">{args.limit:g}" if status == "timeout" else status)
        )
        rows.append({"n": n, **d, "central": status, "central_s": secs})
        print(
            f"{n:>6} | {d['wall']:>7.2f} {d['cpu']:>6.1f} {d['job_cpu']:>6.1f} "
            f"{'yes' if d['ok'] else 'NO':>3} {d['conflicts']:>4} {d['soc']:>6} "
            f"{d['ratio']:>6.3f} | {shown:>13} {makespan:>8} | {os.getloadavg()[0]:>4.1f}",
            flush=True,
        )
    if args.plot is not None:
        plot(args.plot, rows, args.limit)
        print(f"plot: {args.plot}")
    return 0 if all(r["ok"] and r["conflicts"] == 0 for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
