"""``hri console``: a person supervises the mission in a browser (the operator console)."""

from __future__ import annotations

import socket
import threading
import time
from pathlib import Path
from typing import Annotated, Any

import typer

from hri_formal.cli.common import (
    Progress,
    QuietOpt,
    ScenarioArg,
    TimeoutOpt,
    check_out_dir,
    fail,
    finite_float,
    prepare_out_dir,
    reported_errors,
    whole_number,
)

__all__ = ["console"]


def console(
    scenario: ScenarioArg,
    out: Annotated[Path, typer.Option("--out", "-o", help="Output folder.")],
    port: Annotated[
        int, typer.Option("--port", parser=whole_number(0), help="Port (0: any free port).")
    ] = 8765,
    host: Annotated[
        str,
        typer.Option(
            "--host", help="Address to listen on; other than loopback, a token is required."
        ),
    ] = "127.0.0.1",
    session_log: Annotated[
        Path | None,
        typer.Option("--session-log", help="The session log (default: OUT/session.jsonl)."),
    ] = None,
    speed: Annotated[
        float,
        typer.Option(
            "--speed",
            parser=finite_float(0.0, strictly_above=True),
            help="Mission seconds per second (at most 100).",
        ),
    ] = 1.0,
    seed: Annotated[
        int | None,
        typer.Option("--seed", parser=whole_number(), help="Overrides the scenario's seed."),
    ] = None,
    figures: Annotated[
        bool, typer.Option("--figures/--no-figures", help="Save figures and the GIF at the end.")
    ] = True,
    hide_unsensed: Annotated[
        bool,
        typer.Option(
            "--hide-unsensed/--show-unsensed",
            help="Leave obstacles no robot has sensed off the page (for participants).",
        ),
    ] = False,
    exit_when_done: Annotated[
        bool,
        typer.Option("--exit-when-done", help="Stop the server a few seconds after the end."),
    ] = False,
    timeout: TimeoutOpt = 60.0,
    quiet: QuietOpt = False,
) -> None:
    """Serve the operator console: watch the mission live and act as its operator.

    Prints the address to open. The mission starts paused (the page's Start button).
    Writes the session log as it happens and, when the mission is done, run.json and
    the figures in OUT (the same as hri run). Ctrl-C stops the server.
    """
    import uvicorn

    from hri_formal.cli.run import write_run_outputs
    from hri_formal.console.access import Access
    from hri_formal.console.runner import MissionRunner
    from hri_formal.console.server import LOOPBACK_HOSTS, create_app

    progress = Progress(quiet)
    if port > 65535:
        raise fail(f"--port: {port} is not a port (0 to 65535)")
    from hri_formal.console.api import MAX_SPEED
    from hri_formal.scenario.load import load_scenario

    if speed > MAX_SPEED:
        raise fail(f"--speed: {speed:g} is faster than {MAX_SPEED:g}")
    with reported_errors():
        check_out_dir(out)  # before the work: a bad --out fails at once
        sc = load_scenario(scenario)
        out_dir = prepare_out_dir(out)
        log_path = session_log if session_log is not None else out_dir / "session.jsonl"
        if not log_path.parent.is_dir():
            raise fail(f"--session-log: the folder {log_path.parent} does not exist")
        if log_path.exists():
            raise fail(
                f"{log_path}: a session log is never overwritten; choose another --out or "
                "--session-log"
            )
        try:
            sock = socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET)
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            sock.bind((host, port))
            sock.listen(64)
        except OSError as exc:
            raise fail(
                f"--host/--port: cannot listen on {host}:{port}: {exc.strerror or exc}"
            ) from None

        def outputs(log: Any, where: Path) -> list[Path]:
            return write_run_outputs(log, where, figures)

        server: uvicorn.Server | None = None

        def finished(runner: MissionRunner) -> None:
            progress(f"mission done ({runner.done_reason}); wrote {', '.join(runner.written)}")
            if exit_when_done and server is not None:

                def later() -> None:
                    time.sleep(3.0)
                    assert server is not None
                    server.should_exit = True

                threading.Thread(target=later, daemon=True).start()

        runner = MissionRunner(
            sc,
            out_dir,
            log_path,
            scenario_file=scenario,
            seed=seed,
            speed=speed,
            timeout=timeout,
            write_outputs=outputs,
            hide_unsensed=hide_unsensed,
            on_done=finished,
        )
    access = Access.for_host(host)
    hosts = None if access.token is None else ["*"]
    if access.token is None and host not in LOOPBACK_HOSTS:
        hosts = [*LOOPBACK_HOSTS, host]
    app = create_app(runner, access, allowed_hosts=hosts)
    bound = sock.getsockname()[1]
    shown = f"[{host}]" if ":" in host else host
    address = f"http://{shown}:{bound}/" + (f"?token={access.token}" if access.token else "")
    typer.echo(f"console: open {address}", err=False)
    progress(f"session log: {log_path}; the mission starts when you press Start")
    config = uvicorn.Config(
        app, log_level="warning", lifespan="off", access_log=False, timeout_graceful_shutdown=2
    )
    server = uvicorn.Server(config)
    runner.start()
    try:
        server.run(sockets=[sock])
    finally:
        if not runner.done and runner.error is None:
            runner.session.write("end", runner.step, done_reason="interrupted", steps=runner.step)
        runner.stop()
    if runner.error is not None:
        raise fail(f"the mission stopped on an error: {runner.error}", 4)
