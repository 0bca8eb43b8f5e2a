"""``hri verify``: check the assume-guarantee decomposition of a scenario.

Registered in :mod:`hri_formal.cli` as ``app.command("verify")(verify.verify)``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from hri_formal.cli.common import (
    COMMAND_TIMEOUT,
    EXIT_NEGATIVE,
    EXIT_UNKNOWN,
    OUT_HELP,
    CommandTimeoutOpt,
    Progress,
    QuietOpt,
    ScenarioArg,
    check_out_dir,
    prepare_out_dir,
    reported_errors,
    time_limit,
    write_json_atomic,
)

__all__ = ["verify"]


def verify(
    scenario: ScenarioArg,
    out: Annotated[Path, typer.Option("--out", "-o", help=OUT_HELP, metavar="DIR")] = Path("."),
    timeout: CommandTimeoutOpt = COMMAND_TIMEOUT,
    quiet: QuietOpt = False,
) -> None:
    """Check the assume-guarantee contracts that decompose a scenario's team specification.

    Prints one line per proof obligation (each robot implements its contract, each
    robot's environment meets its assumption, the guarantees imply the team
    specification, the assignment covers every goal) and writes verify.json. Exit 0 when
    every obligation holds, 1 when one fails, 2 for bad input, 3 when one is unknown.
    """
    from hri_formal.contracts.decomposition import verify_scenario
    from hri_formal.contracts.report import verification_json, verification_table
    from hri_formal.scenario.load import load_scenario

    with reported_errors():
        check_out_dir(out)
        with time_limit(timeout, "the verification"):
            sc = load_scenario(scenario)
            result = verify_scenario(sc, timeout=timeout)
        out_dir = prepare_out_dir(out)
        write_json_atomic(out_dir / "verify.json", verification_json(result))
    typer.echo(verification_table(result))
    Progress(quiet)(f"wrote {out_dir / 'verify.json'}")
    if result.status == "fail":
        raise typer.Exit(EXIT_NEGATIVE)
    if result.status == "unknown":
        raise typer.Exit(EXIT_UNKNOWN)
