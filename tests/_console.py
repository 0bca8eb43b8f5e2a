"""A console served in the test process (uvicorn in a thread on a free loopback port)."""

from __future__ import annotations

import contextlib
import socket
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import uvicorn
import yaml

from hri_formal.cli.run import write_run_outputs
from hri_formal.console.access import Access
from hri_formal.console.runner import MissionRunner
from hri_formal.console.server import create_app
from hri_formal.scenario import load_scenario


@dataclass
class Served:
    url: str
    runner: MissionRunner
    access: Access
    out: Path


def scenario_copy(src: Path, tmp: Path, **changes) -> Path:
    """Write a copy of a scenario with top-level blocks updated (e.g. operator={...})."""
    data = yaml.safe_load(src.read_text())
    for key, value in changes.items():
        if isinstance(value, dict) and isinstance(data.get(key), dict):
            data[key].update(value)
        else:
            data[key] = value
    path = tmp / src.name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


@contextlib.contextmanager
def served(scenario: Path, out: Path, speed: float = 10.0, token: str | None = None,
           figures: bool = False, hide_unsensed: bool = False) -> Iterator[Served]:
    sc = load_scenario(scenario)
    out.mkdir(parents=True, exist_ok=True)
    runner = MissionRunner(
        sc, out, out / "session.jsonl", scenario_file=scenario, speed=speed, timeout=60.0,
        write_outputs=lambda log, where: write_run_outputs(log, where, figures),
        hide_unsensed=hide_unsensed,
    )
    access = Access(token)
    app = create_app(runner, access)
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    sock.listen(16)
    server = uvicorn.Server(
        uvicorn.Config(app, log_level="warning", lifespan="off", timeout_graceful_shutdown=2)
    )
    thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, daemon=True)
    runner.start()
    thread.start()
    deadline = time.monotonic() + 10
    while not server.started and time.monotonic() < deadline:
        time.sleep(0.02)
    try:
        yield Served(f"http://127.0.0.1:{sock.getsockname()[1]}", runner, access, out)
    finally:
        server.should_exit = True
        runner.stop()
        thread.join(5)
        sock.close()
