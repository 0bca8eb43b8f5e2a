"""``hri run``: the multi-robot mission of a scenario."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from hri_formal.cli.common import (
    EXIT_NEGATIVE,
    FiguresOpt,
    Format,
    FormatOpt,
    OutOpt,
    Progress,
    QuietOpt,
    ScenarioArg,
    TimeoutOpt,
    check_out_dir,
    prepare_out_dir,
    reported_errors,
    whole_number,
    write_json_atomic,
)

__all__ = ["run"]


def run(
    scenario: ScenarioArg,
    out: OutOpt,
    seed: Annotated[
        int | None,
        typer.Option(
            "--seed", parser=whole_number(), metavar="N", help="Overrides the scenario's seed."
        ),
    ] = None,
    figures: FiguresOpt = True,
    fmt: FormatOpt = Format.png,
    report: Annotated[
        bool, typer.Option("--report/--no-report", help="Also write report.html.")
    ] = False,
    timeout: TimeoutOpt = 60.0,
    quiet: QuietOpt = False,
    replay: Annotated[
        Path | None,
        typer.Option(
            "--replay",
            metavar="FILE",
            help="Take the operator's answers from this file: an earlier run.json (its "
            "operator_log) or a session log ({\"answers\": [...]}), each at its recorded step.",
            show_default=False,
        ),
    ] = None,
) -> None:
    """Run the multi-robot mission of a scenario (unknown obstacles, trust, operator).

    Writes run.json (traces, events, assignments, operator_log, result) and, unless
    --no-figures, paths.png, trust.png, snapshots.png (or .svg, .pdf) and run.gif in the
    --out folder; with --report also report.html. Exit 0 when the independent check finds
    every goal reached with no collision and no contact, 1 otherwise (what failed is
    printed: which robot, which conjunct, at which step).
    """
    from hri_formal.core.files import staged_folder
    from hri_formal.mission import Mission, ReplayOperator, check_log, run_json
    from hri_formal.mission.explain import failure_sentences
    from hri_formal.scenario.load import load_scenario

    progress = Progress(quiet)
    with reported_errors():
        check_out_dir(out)  # before the work: a bad --out fails at once
        sc = load_scenario(scenario)
        operator = ReplayOperator.from_file(replay) if replay is not None else None
        mission = Mission(sc, operator=operator, seed=seed, timeout=timeout)
        with progress.bar(f"{sc.name}: step", sc.max_steps) as update:
            while not mission.done:  # run_mission's loop, with a progress bar
                view = mission.step()
                goals = f"{view.team_goals_reached}/{view.team_goals} goals"
                update(view.step, description=f"{sc.name}: {goals}, step")
            update(mission.log.steps, total=mission.log.steps)
        log = mission.log
        result = check_log(log)
        out_dir = prepare_out_dir(out)
        doc = run_json(log, result)
        # Staged, then moved into OUT together: a failure leaves the earlier run intact.
        with staged_folder(out_dir) as stage:
            write_json_atomic(stage / "run.json", doc)
            if figures:
                from hri_formal.viz.mission import save_figures

                save_figures(doc, stage, fmt=fmt.value)
            if report:
                from hri_formal.viz.report import write_report

                write_report(stage)
        if report:
            progress(f"wrote {out_dir / 'report.html'}")
        progress(
            f"{sc.name}: {log.steps} steps, {log.seconds:.1f} s; goals reached: "
            f"{result['all_goals_reached']}, collisions: {result['collisions']}, "
            f"contacts: {result['obstacle_contacts']}, spec satisfied: {result['spec_satisfied']}"
        )
        progress(f"wrote {out_dir / 'run.json'}")
    if not result["spec_satisfied"]:
        typer.echo("error: the mission did not satisfy its specification:", err=True)
        for sentence in failure_sentences(doc, sc):
            typer.echo(f"  - {sentence}", err=True)
        raise typer.Exit(EXIT_NEGATIVE)
