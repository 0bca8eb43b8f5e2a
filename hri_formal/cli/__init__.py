"""The ``hri`` command line: a thin layer over the library, one module per command group.

Commands::

    hri plan SCENARIO.yaml --out DIR [--engine auto|ltl|shortest] [--timeout S] [--quiet]
    hri smv SCENARIO.yaml [--robot ID] [--engine ...]
    hri verify SCENARIO.yaml --out DIR
    hri run SCENARIO.yaml --out DIR
    hri import-movingai MAP SCEN --out FILE
    hri sweep STUDY.yaml --out DIR [--scheduler ADDRESS]
    hri console SCENARIO.yaml --out DIR [--port P] [--host H] [--session-log F] [--speed S]
    hri fit-trust SESSION.jsonl... --out trust.yaml
    hri simulate-session SCENARIO.yaml --out session.jsonl
    hri auv ...

Exit codes are those of :mod:`hri_formal.errors` (:func:`~hri_formal.errors.exit_code`);
:mod:`hri_formal.cli.common` is the only place that turns exceptions into them.
"""

from __future__ import annotations

import typer

from hri_formal.cli import auv, console, fit_trust, movingai, plan, run, sweep, verify

__all__ = ["app", "main"]

app = typer.Typer(
    name="hri",
    help="Formal human-robot interaction: plan, verify and simulate human-robot teams.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

app.command("plan")(plan.plan)
app.command("smv")(plan.smv)
app.command("run")(run.run)
app.command("verify")(verify.verify)
app.command("import-movingai")(movingai.import_movingai)
app.command("sweep")(sweep.sweep)
app.command("console")(console.console)
app.command("fit-trust")(fit_trust.fit_trust)
app.command("simulate-session")(fit_trust.simulate_session)
app.add_typer(auv.app, name="auv", help="AUV companion module (thesis chapters 2-3).")


def main() -> None:
    """Run the ``hri`` command."""
    app()
