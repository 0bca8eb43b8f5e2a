"""Start-up time of the command line: ``hri --help`` and ``hri <command> --help``.

Each is run as a fresh process several times; the minimum and the median wall time are
printed with the minimum CPU time of the process (user + system). On a busy machine the wall
time includes waiting for a core; the CPU time is what the start-up itself costs.

    .venv/bin/python benchmarks/bench_cli.py [--repeat N]
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

HRI = Path(sys.executable).with_name("hri")
COMMANDS = [
    [],
    ["plan"],
    ["smv"],
    ["verify"],
    ["run"],
    ["import-movingai"],
    ["figures"],
    ["report"],
    ["schema"],
    ["auv"],
]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    from rich.progress import track

    rows = []
    for cmd in track(COMMANDS, description="hri ... --help", transient=True):
        times, cpus = [], []
        for _ in range(args.repeat):
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            t0 = time.perf_counter()
            subprocess.run([str(HRI), *cmd, "--help"], check=True, capture_output=True)
            times.append(time.perf_counter() - t0)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpus.append(after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime)
        name = " ".join(["hri", *cmd, "--help"])
        rows.append((name, min(times), statistics.median(times), min(cpus)))
    print(f"{'command':<32} {'wall min s':>10} {'wall median s':>13} {'cpu min s':>9}")
    for name, best, median, cpu in rows:
        print(f"{name:<32} {best:10.3f} {median:13.3f} {cpu:9.3f}")
    print(
        f"slowest: wall {max(r[1] for r in rows):.3f} s, cpu {max(r[3] for r in rows):.3f} s "
        f"(target < 0.3 s; load average {os.getloadavg()[0]:.1f})"
    )


if __name__ == "__main__":
    main()
