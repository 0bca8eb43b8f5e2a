"""``hri plan`` and ``hri smv``: single-robot plans of every robot of a scenario."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from hri_formal.checker import nusmv
from hri_formal.cli.common import (
    EXIT_FAILURE,
    EXIT_NEGATIVE,
    EXIT_UNKNOWN,
    CommandTimeoutOpt,
    EngineOpt,
    Progress,
    QuietOpt,
    ScenarioArg,
    WeightOpt,
    check_out_dir,
    prepare_out_dir,
    reported_errors,
    time_limit,
)
from hri_formal.core.files import staged_folder, write_json_atomic, write_text_atomic
from hri_formal.core.messages import clip, excerpt
from hri_formal.planning import ENGINES
from hri_formal.planning.report import team_plan_json
from hri_formal.planning.single import move_costs
from hri_formal.planning.team import plan_scenario, robot_model
from hri_formal.scenario import load_scenario

__all__ = ["plan", "smv"]


def _check_engine(engine: str, weight: float = 1.0) -> None:
    if engine not in ENGINES:
        raise typer.BadParameter(
            f"{excerpt(engine, 40)} is not one of {', '.join(ENGINES)}", param_hint="--engine"
        )
    try:
        move_costs(weight)
    except ValueError as exc:
        raise typer.BadParameter(str(exc), param_hint="--loop-weight") from None


def plan(
    scenario: ScenarioArg,
    out: Annotated[Path, typer.Option("--out", "-o", help="Output folder.")],
    engine: EngineOpt = "auto",
    timeout: CommandTimeoutOpt = nusmv.DEFAULT_TIMEOUT,
    quiet: QuietOpt = False,
    figure: Annotated[bool, typer.Option(help="Save plan.png.")] = True,
    weight: WeightOpt = 1.0,
) -> None:
    """Plan for every robot of a scenario (all obstacles known).

    Writes plan.json, one ROBOT.smv per robot and plan.png in OUT. Exit 0 when every robot
    has a plan, 1 when one has none, 2 for bad input, 3 on a time-out.
    """
    _check_engine(engine, weight)
    progress = Progress(quiet)
    with reported_errors():
        check_out_dir(out)  # before the work: a bad --out fails at once
        with time_limit(timeout, "planning"):
            sc = load_scenario(scenario)
            result = plan_scenario(
                sc, engine=engine, timeout=timeout, progress=progress, weight=weight
            )
        if any(o.status == "error" for o in result.outcomes.values()):
            # a tool failure (NuSMV crashed or rejected a model): keep the previous outputs
            for rid, o in result.outcomes.items():
                if o.status == "error":
                    typer.echo(f"error: {rid}: {clip(str(o.error))}", err=True)
            raise typer.Exit(EXIT_FAILURE)
        out_dir = prepare_out_dir(out)
        # Every file is staged first and moved into place only when all are written: a
        # failure (a full disk, say) leaves the previous outputs as they were.
        with staged_folder(out_dir) as stage:
            for rid, outcome in result.outcomes.items():
                if outcome.model is not None:
                    write_text_atomic(stage / f"{rid}.smv", outcome.model.text)
            write_json_atomic(stage / "plan.json", team_plan_json(result))
            if figure:
                from hri_formal.viz.grid import plot_team_plan

                plot_team_plan(result, stage / "plan.png")
        for rid, o in result.outcomes.items():
            if o.plan is not None:
                p = o.plan
                progress(
                    f"{rid}: prefix {p.prefix_moves} + loop {p.loop_moves} moves, cost "
                    f"{p.cost:g} ({p.engine}, {p.seconds:.2f} s)"
                )
            else:  # failures are reported even with --quiet
                label = o.status.replace("_", " ")
                typer.echo(f"error: {rid}: {label}: {clip(str(o.error))}", err=True)
        progress(f"wrote {out_dir / 'plan.json'}")
    status = result.status
    if status == "no_plan":
        raise typer.Exit(EXIT_NEGATIVE)
    if status == "timeout":
        raise typer.Exit(EXIT_UNKNOWN)
    if status == "error":
        raise typer.Exit(EXIT_FAILURE)


def smv(
    scenario: ScenarioArg,
    robot: Annotated[
        str | None, typer.Option("--robot", help="Robot id (default: the first robot).")
    ] = None,
    engine: EngineOpt = "auto",
    weight: WeightOpt = 1.0,
) -> None:
    """Print the NuSMV model of a robot's plan (pipe it to NuSMV to rerun it by hand)."""
    _check_engine(engine, weight)
    with reported_errors():
        sc = load_scenario(scenario)
        rid = robot if robot is not None else sc.robots[0].id
        sc.robot(rid)
        typer.echo(robot_model(sc, rid, engine, weight).text, nl=False)
