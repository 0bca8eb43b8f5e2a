"""How often the console's live view updates while the mission plans (ISR scenario).

Serves the console on scenarios/isr.yaml (in this process, loopback, a free port), resumes
the mission at speed 1, reads the event stream (/api/stream) for DURATION seconds, and
prints the update rate: overall, the slowest one-second window, the longest gap between
two messages, and the rate during decision steps that took longer than 0.2 s (NuSMV
planning in the worker thread). The issue asks for 10 Hz or more throughout.

    .venv/bin/python benchmarks/bench_console.py [DURATION]
"""

from __future__ import annotations

import socket
import sys
import tempfile
import threading
import time
from pathlib import Path

import httpx
import uvicorn

from hri_formal.console.access import Access
from hri_formal.console.runner import MissionRunner
from hri_formal.console.server import create_app
from hri_formal.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent


def main(duration: float = 20.0) -> None:
    sc = load_scenario(ROOT / "scenarios" / "isr.yaml")
    tmp = Path(tempfile.mkdtemp(prefix="bench-console-"))
    runner = MissionRunner(sc, tmp, tmp / "session.jsonl", speed=1.0)
    steps: list[tuple[float, float]] = []
    inner = runner.mission.step

    def timed_step():  # type: ignore[no-untyped-def]
        t0 = time.monotonic()
        try:
            return inner()
        finally:
            steps.append((t0, time.monotonic()))

    runner.mission.step = timed_step  # type: ignore[method-assign]
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    sock.listen(8)
    server = uvicorn.Server(
        uvicorn.Config(create_app(runner, Access()), log_level="warning", lifespan="off",
                       timeout_graceful_shutdown=1)
    )
    threading.Thread(target=server.run, kwargs={"sockets": [sock]}, daemon=True).start()
    runner.start()
    while not server.started:
        time.sleep(0.02)
    url = f"http://127.0.0.1:{sock.getsockname()[1]}"
    client = httpx.Client(base_url=url, timeout=30)
    key = client.post("/api/claim", json={}).json()["key"]
    arrivals: list[float] = []
    with client.stream("GET", "/api/stream", params={"key": key}) as stream:
        client.post("/api/control", json={"action": "resume"}, headers={"X-Operator-Key": key})
        t_start = time.monotonic()
        for line in stream.iter_lines():
            if line.startswith("data:"):
                arrivals.append(time.monotonic())
            if time.monotonic() - t_start > duration or runner.done:
                break
    server.should_exit = True
    runner.stop()
    t_end = arrivals[-1]
    span = t_end - arrivals[0]
    windows = [
        sum(1 for a in arrivals if w <= a < w + 1.0)
        for w in [arrivals[0] + i for i in range(int(span))]
    ]
    gaps = [b - a for a, b in zip(arrivals, arrivals[1:], strict=False)]
    slow = [(a, b) for a, b in steps if b - a > 0.2]
    during = sum(1 for t in arrivals for a, b in slow if a <= t < b)
    slow_time = sum(b - a for a, b in slow)
    print(f"isr at speed 1: {len(arrivals)} view updates in {span:.1f} s "
          f"= {len(arrivals) / span:.1f} Hz; slowest 1-s window {min(windows)} updates; "
          f"longest gap {max(gaps) * 1000:.0f} ms")
    print(f"decision steps: {len(steps)}, of which {len(slow)} took > 0.2 s "
          f"(longest {max((b - a for a, b in steps), default=0):.2f} s); "
          f"updates during them: {during} in {slow_time:.1f} s"
          + (f" = {during / slow_time:.1f} Hz" if slow_time > 0 else ""))


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 20.0)
