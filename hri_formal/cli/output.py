"""``hri figures``, ``hri report`` and ``hri schema``: work on outputs already written.

``figures`` and ``report`` read the JSON files a command wrote (``plan.json``,
``run.json``, ``verify.json``, the AUV studies' ``timeseries.json``, ``comparison.json``,
``calibration.json``, ``epsilon_study.json``) and nothing else; they never plan or
simulate again.
"""

from __future__ import annotations

from enum import Enum
from pathlib import Path
from typing import Annotated

import typer

from hri_formal.cli.common import (
    EXIT_INPUT,
    Format,
    FormatOpt,
    Progress,
    QuietOpt,
    fail,
    reported_errors,
)

__all__ = ["figures", "report", "schema"]

OutDirArg = Annotated[
    Path,
    typer.Argument(
        help="Output folder of plan, verify, run or auv (or a folder of several such folders).",
        metavar="OUT_DIR",
        show_default=False,
    ),
]


def figures(
    out_dir: OutDirArg,
    fmt: FormatOpt = Format.png,
    animation: Annotated[
        bool, typer.Option("--animation/--no-animation", help="Also draw run.gif for a run.")
    ] = True,
    quiet: QuietOpt = False,
) -> None:
    """Draw the figures of an output folder again from its recorded JSON files alone.

    Writes plan.png next to plan.json, paths.png, trust.png, snapshots.png and run.gif
    next to run.json, and the AUV figures next to timeseries.json, comparison.json,
    calibration.json and epsilon_study.json (or .svg, .pdf with --format).
    """
    from hri_formal.viz.redraw import redraw

    progress = Progress(quiet)
    with reported_errors():
        written = redraw(out_dir, fmt.value, animation=animation)
    if not written:
        raise fail(
            f"{out_dir}: no plan.json or run.json (nor an AUV record such as timeseries.json) "
            "here or in its sub-folders",
            EXIT_INPUT,
        )
    for path in written:
        progress(f"wrote {path}")


def report(out_dir: OutDirArg, quiet: QuietOpt = False) -> None:
    """Write OUT_DIR/report.html: one self-contained page of everything in the folder.

    The scenario, the plan or mission result with its independent checks, the contract
    obligations with their counterexamples step by step, the event timeline (filterable),
    the figures and the SMV models, for plan, verify and run outputs. Nothing is fetched
    from the network to view it.
    """
    from hri_formal.viz.report import write_report

    with reported_errors():
        path = write_report(out_dir)
    Progress(quiet)(f"wrote {path}")


class SchemaKind(str, Enum):
    """The machine-readable outputs that have a JSON Schema."""

    plan = "plan"
    run = "run"
    verify = "verify"
    metrics = "metrics"
    timeseries = "timeseries"


def schema(
    kind: Annotated[
        SchemaKind,
        typer.Argument(
            help="Which output: plan, run, verify, metrics or timeseries.",
            metavar="KIND",
            show_default=False,
        ),
    ],
) -> None:
    """Print the JSON Schema of plan, run, verify, metrics or timeseries (.json)."""
    import json

    from hri_formal.schemas import schema_of

    typer.echo(json.dumps(schema_of(kind.value), indent=2))
