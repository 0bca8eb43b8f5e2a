"""The ``hri`` command line: a thin layer over the library, one module per command group.

Commands::

    hri plan SCENARIO --out DIR [--engine auto|ltl|shortest] [--timeout S] [--format F]
    hri smv SCENARIO [--robot ID] [--engine ...]
    hri verify SCENARIO --out DIR [--timeout S]
    hri run SCENARIO --out DIR [--seed N] [--figures/--no-figures] [--report]
    hri import-movingai MAP SCEN --out FILE
    hri sweep STUDY.yaml --out DIR [--scheduler ADDRESS]
    hri console SCENARIO.yaml --out DIR [--port P] [--host H] [--session-log F] [--speed S]
    hri fit-trust SESSION.jsonl... --out trust.yaml
    hri simulate-session SCENARIO.yaml --out session.jsonl
    hri figures OUT_DIR [--format F]      # figures again, from the JSON outputs alone
    hri report OUT_DIR                    # OUT_DIR/report.html
    hri schema plan|run|verify|metrics    # JSON Schemas of the outputs
    hri auv ...

Every command imports the heavy libraries (numpy, networkx, shapely, matplotlib, pynusmv)
only when it runs, so ``hri --help`` starts quickly (``benchmarks/bench_cli.py``).

Exit codes are those of :mod:`hri_formal.errors` (:func:`~hri_formal.errors.exit_code`);
:mod:`hri_formal.cli.common` is the only place that turns exceptions into them.
"""

from __future__ import annotations

from typing import Annotated

import typer

from hri_formal import __version__
from hri_formal.cli import (
    auv,
    console,
    fit_trust,
    movingai,
    output,
    plan,
    run,
    sweep,
    verify,
)
from hri_formal.cli.common import HriCommand

__all__ = ["app", "main"]

app = typer.Typer(
    name="hri",
    help="Formal human-robot interaction: plan, verify and simulate human-robot teams.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"hri-formal {__version__}")
        raise typer.Exit()


@app.callback()
def _main(
    version: Annotated[
        bool,
        typer.Option(
            "--version", callback=_version, is_eager=True, help="Print the version and exit."
        ),
    ] = False,
) -> None:
    """Formal human-robot interaction: plan, verify and simulate human-robot teams."""


app.command("plan", cls=HriCommand)(plan.plan)
app.command("smv", cls=HriCommand)(plan.smv)
app.command("run", cls=HriCommand)(run.run)
app.command("verify", cls=HriCommand)(verify.verify)
app.command("import-movingai", cls=HriCommand)(movingai.import_movingai)
app.command("sweep", cls=HriCommand)(sweep.sweep)
app.command("figures", cls=HriCommand)(output.figures)
app.command("report", cls=HriCommand)(output.report)
app.command("schema", cls=HriCommand)(output.schema)
app.command("console", cls=HriCommand)(console.console)
app.command("fit-trust", cls=HriCommand)(fit_trust.fit_trust)
app.command("simulate-session", cls=HriCommand)(fit_trust.simulate_session)
app.add_typer(auv.app, name="auv", help="AUV companion module (thesis chapters 2-3).")


def main() -> None:
    """Run the ``hri`` command."""
    app()
