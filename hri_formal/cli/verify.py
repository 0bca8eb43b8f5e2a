"""``hri verify``: check the assume-guarantee decomposition of a scenario.

Registered in :mod:`hri_formal.cli` as ``app.command("verify")(cli_verify.verify)``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from hri_formal.checker import nusmv
from hri_formal.cli.common import (
    EXIT_NEGATIVE,
    EXIT_UNKNOWN,
    CommandTimeoutOpt,
    check_out_dir,
    prepare_out_dir,
    reported_errors,
    time_limit,
    write_json_atomic,
)
from hri_formal.contracts.decomposition import verify_scenario
from hri_formal.contracts.report import verification_json, verification_table
from hri_formal.scenario.load import load_scenario

__all__ = ["verify"]


def verify(
    scenario: Annotated[Path, typer.Argument(help="Scenario YAML file.", show_default=False)],
    out: Annotated[
        Path | None,
        typer.Option("--out", "-o", help="Folder for verify.json (default: the current folder)."),
    ] = None,
    timeout: CommandTimeoutOpt = nusmv.DEFAULT_TIMEOUT,
) -> None:
    """Check the assume-guarantee contracts that decompose a scenario's team specification.

    Prints one line per proof obligation (each robot implements its contract, each
    robot's environment meets its assumption, the guarantees imply the team
    specification, the assignment covers every goal) and writes verify.json. Exit 0 when
    every obligation holds, 1 when one fails, 2 for bad input, 3 when one is unknown.
    """
    with reported_errors():
        check_out_dir(out if out is not None else Path("."))
        with time_limit(timeout, "the verification"):
            sc = load_scenario(scenario)
            result = verify_scenario(sc, timeout=timeout)
        out_dir = prepare_out_dir(out if out is not None else Path("."))
        write_json_atomic(out_dir / "verify.json", verification_json(result))
    typer.echo(verification_table(result))
    typer.echo(f"wrote {out_dir / 'verify.json'}", err=True)
    if result.status == "fail":
        raise typer.Exit(EXIT_NEGATIVE)
    if result.status == "unknown":
        raise typer.Exit(EXIT_UNKNOWN)
