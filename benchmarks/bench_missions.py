"""Mission guarantees on every shipped mission scenario and on random team missions.

Runs ``hri run`` (no figures) on every mission scenario in ``scenarios/`` (the AUV ones
excepted) and on random team missions of :func:`hri_formal.scenario.random.random_mission`
(the held-out missions of issue 10: grids 12-32, 2-8 robots, random cell and polygon
obstacles and walls with a gap, all unknown to the robots, every goal reachable, initial
trust around the consent threshold; ``--final-goals K`` gives K robots a final goal each),
and prints per run: the exit code, goals reached by their robots, whether the
full eq. 4.2 holds on the record (the collision term ``G (c & o -> !u)`` and moves of the
transition system included), conflicts (vertex, swap, too close), contacts, decision steps
and wall time; then the totals.

Usage: .venv/bin/python benchmarks/bench_missions.py [--random 30] [--first-seed 1000]
       [--final-goals 0] [--no-scenarios]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

from hri_formal.scenario.random import random_mission

ROOT = Path(__file__).resolve().parent.parent
HRI = [str(Path(sys.executable).parent / "hri")]


def run_one(path: Path, out: Path) -> dict:
    t0 = time.perf_counter()
    proc = subprocess.run(
        [*HRI, "run", str(path), "--out", str(out), "--no-figures", "-q"],
        capture_output=True,
        text=True,
        check=False,
    )
    seconds = time.perf_counter() - t0
    row = {"name": path.stem, "exit": proc.returncode, "seconds": seconds}
    run = out / "run.json"
    if run.exists():
        data = json.loads(run.read_text())
        r = data["result"]
        data_sc = data.get("scenario_data") or {}
        ws = data_sc.get("workspace", {})
        row.update(
            grid=f"{ws.get('cols', '?')}x{ws.get('rows', '?')}",
            robots=len(data["robots"]),
            human=sum(e["type"] == "human_plan_start" for e in data["events"]),
            goals=r["all_goals_reached"],
            eq42=r["verdict"] == "satisfied" and all(r["collision_term"].values()),
            verdict=r["verdict"],
            conflicts=r["collisions"],
            contacts=r["obstacle_contacts"],
            decisions=data["decisions"],
        )
    else:
        row.update(
            grid="?",
            robots=None,
            human=None,
            goals=False,
            eq42=False,
            verdict="error",
            conflicts=None,
            contacts=None,
            decisions=None,
            error=proc.stderr.strip()[-200:],
        )
    return row


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--random", type=int, default=30, help="random missions (default 30)")
    ap.add_argument("--first-seed", type=int, default=1000)
    ap.add_argument("--final-goals", type=int, default=0, help="robots with a final goal")
    ap.add_argument("--no-scenarios", action="store_true", help="random missions only")
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmpd = Path(tmp)
        paths = [
            p for p in sorted((ROOT / "scenarios").glob("*.yaml")) if not p.name.startswith("auv")
        ]
        if args.no_scenarios:
            paths = []
        for seed in range(args.first_seed, args.first_seed + args.random):
            p = tmpd / f"random-{seed}.yaml"
            p.write_text(yaml.safe_dump(random_mission(seed, final_goals=args.final_goals)))
            paths.append(p)
        print(
            f"{'run':24} {'grid':>6} {'rob':>3} {'hum':>3} {'exit':>4} {'goals':>5} "
            f"{'eq4.2':>5} {'verdict':>9} {'confl':>5} {'cont':>4} {'dec':>5} {'s':>6}"
        )
        for p in paths:
            row = run_one(p, tmpd / "out" / p.stem)
            rows.append(row)
            print(
                f"{row['name']:24} {row['grid']:>6} {row['robots']!s:>3} {row['human']!s:>3} "
                f"{row['exit']:>4} {row['goals']!s:>5} {row['eq42']!s:>5} "
                f"{row['verdict']:>9} {row['conflicts']!s:>5} {row['contacts']!s:>4} "
                f"{row['decisions']!s:>5} {row['seconds']:6.1f}",
                flush=True,
            )
    for label, sel in (
        ("scenarios", [r for r in rows if not r["name"].startswith("random-")]),
        ("random", [r for r in rows if r["name"].startswith("random-")]),
    ):
        print(
            f"{label}: {len(sel)} runs, goals reached {sum(bool(r['goals']) for r in sel)}, "
            f"full eq. 4.2 {sum(bool(r['eq42']) for r in sel)}, "
            f"conflicts {sum(r['conflicts'] or 0 for r in sel)}, "
            f"contacts {sum(r['contacts'] or 0 for r in sel)}, "
            f"wall {sum(r['seconds'] for r in sel):.0f} s"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
