"""``hri plan`` and ``hri smv``: single-robot plans of every robot of a scenario."""

from __future__ import annotations

from typing import Annotated

import typer

from hri_formal.cli.common import (
    COMMAND_TIMEOUT,
    EXIT_FAILURE,
    EXIT_NEGATIVE,
    EXIT_UNKNOWN,
    CommandTimeoutOpt,
    Engine,
    EngineOpt,
    FiguresOpt,
    Format,
    FormatOpt,
    OutOpt,
    Progress,
    QuietOpt,
    ScenarioArg,
    WeightOpt,
    check_out_dir,
    prepare_out_dir,
    reported_errors,
    time_limit,
)

__all__ = ["plan", "smv"]


def _check_weight(weight: float) -> None:
    from hri_formal.planning.single import move_costs

    try:
        move_costs(weight)
    except ValueError as exc:
        raise typer.BadParameter(str(exc), param_hint="--loop-weight") from None


def plan(
    scenario: ScenarioArg,
    out: OutOpt,
    engine: EngineOpt = Engine.auto,  # type: ignore[attr-defined]
    timeout: CommandTimeoutOpt = COMMAND_TIMEOUT,
    quiet: QuietOpt = False,
    figures: FiguresOpt = True,
    fmt: FormatOpt = Format.png,
    weight: WeightOpt = 1.0,
) -> None:
    """Plan for every robot of a scenario (all obstacles known).

    Writes plan.json, one ROBOT.smv per robot and the figure plan.png (or .svg, .pdf)
    in the --out folder. Exit 0 when every robot has a plan, 1 when one has none, 2 for
    bad input, 3 on a time-out.
    """
    from hri_formal.core.files import staged_folder, write_json_atomic, write_text_atomic
    from hri_formal.core.messages import clip
    from hri_formal.planning.report import moves_text, team_plan_json
    from hri_formal.planning.team import plan_scenario
    from hri_formal.scenario.load import load_scenario

    _check_weight(weight)
    progress = Progress(quiet)
    with reported_errors():
        check_out_dir(out)  # before the work: a bad --out fails at once
        with time_limit(timeout, "planning"):
            sc = load_scenario(scenario)
            result = plan_scenario(
                sc, engine=engine.value, timeout=timeout, progress=progress, weight=weight
            )
        if any(o.status == "error" for o in result.outcomes.values()):
            # a tool failure (NuSMV crashed or rejected a model): keep the previous outputs
            for rid, o in result.outcomes.items():
                if o.status == "error":
                    typer.echo(f"error: {rid}: {clip(str(o.error))}", err=True)
            raise typer.Exit(EXIT_FAILURE)
        out_dir = prepare_out_dir(out)
        doc = team_plan_json(result)
        # Every file is staged first and moved into place only when all are written: a
        # failure (a full disk, say) leaves the previous outputs as they were.
        with staged_folder(out_dir) as stage:
            for rid, outcome in result.outcomes.items():
                if outcome.model is not None:
                    write_text_atomic(stage / f"{rid}.smv", outcome.model.text)
            write_json_atomic(stage / "plan.json", doc)
            if figures:
                from hri_formal.viz.grid import plan_figure_file

                plan_figure_file(doc, stage, fmt.value)
        for rid, o in result.outcomes.items():
            if o.plan is not None:
                text = moves_text(doc["robots"][rid])
                how = f"{o.plan.engine}, {o.plan.seconds:.2f} s"
                progress(f"{rid}: {text}, cost {o.plan.cost:g} ({how})")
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
        str | None,
        typer.Option("--robot", metavar="ID", help="Robot id (default: the first robot)."),
    ] = None,
    engine: EngineOpt = Engine.auto,  # type: ignore[attr-defined]
    weight: WeightOpt = 1.0,
) -> None:
    """Print the NuSMV model of a robot's plan (pipe it to NuSMV to rerun it by hand)."""
    from hri_formal.planning.team import robot_model
    from hri_formal.scenario.load import load_scenario

    _check_weight(weight)
    with reported_errors():
        sc = load_scenario(scenario)
        rid = robot if robot is not None else sc.robots[0].id
        sc.robot(rid)
        typer.echo(robot_model(sc, rid, engine.value, weight).text, nl=False)
