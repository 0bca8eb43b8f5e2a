"""``hri run``: the multi-robot mission of a scenario."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from hri_formal.cli.common import (
    EXIT_NEGATIVE,
    EXIT_UNKNOWN,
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

__all__ = ["run", "write_run_outputs"]


def write_run_outputs(
    log: Any,
    out_dir: Path,
    figures: bool,
    result: dict[str, Any] | None = None,
    fmt: str = "png",
    report: bool = False,
) -> list[Path]:
    """Write run.json (with the independent check's result), the figures and the report.

    The one writer of a mission's outputs, for ``hri run`` and ``hri console`` alike:
    staged, then moved into ``out_dir`` together, so a failure leaves an earlier run
    intact. The figures are drawn from the run.json document alone. ``result`` is
    :func:`~hri_formal.mission.check_log`'s, computed when not given. Returns the paths
    written in ``out_dir``.
    """
    from hri_formal.core.files import staged_folder
    from hri_formal.mission import check_log, run_json

    if result is None:
        result = check_log(log)
    doc = run_json(log, result)
    names = ["run.json"]
    with staged_folder(out_dir) as stage:
        write_json_atomic(stage / "run.json", doc)
        if figures:
            from hri_formal.viz.mission import save_figures

            names.extend(p.name for p in save_figures(doc, stage, fmt=fmt))
        if report:
            from hri_formal.viz.report import write_report

            write_report(stage)
            names.append("report.html")
    return [out_dir / n for n in names]


def _session_seed(replay: Path, scenario: Path, seed: int | None, progress: Progress) -> int | None:
    """Return the seed to replay a session log with (``seed`` if given, else the log's).

    Warns when the scenario file is not the one the session was recorded with.
    """
    from hri_formal.core.files import read_text
    from hri_formal.mission.session import file_sha256, is_session_log, read_session

    if not is_session_log(read_text(replay, "operator recording")):
        return seed
    header = read_session(replay).header
    recorded = header.get("scenario_sha256")
    if recorded and recorded != file_sha256(scenario):
        typer.echo(
            f"warning: {scenario} is not the scenario file {replay} was recorded with "
            f"({header.get('scenario_file')}); the replay may differ",
            err=True,
        )
    if seed is None and isinstance(header.get("seed"), int):
        progress(f"replaying with the session's seed {header['seed']}")
        return int(header["seed"])
    return seed


def _loops_text(mission: Any) -> str:
    """Return the loops each robot with a task has completed (``r1 2/3 loops``), if any."""
    horizon = mission.scenario.horizon
    parts = [
        f"{rid} {rb.task.loops}" + (f"/{horizon}" if horizon else "") + " loops"
        for rid, rb in mission.state.robots.items()
        if rb.task is not None
    ]
    return ", ".join(parts)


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
            "operator_log), a console session log (session.jsonl; its seed too, unless "
            "--seed) or {\"answers\": [...]}, each at its recorded step.",
            show_default=False,
        ),
    ] = None,
    horizon: Annotated[
        int | None,
        typer.Option(
            "--horizon",
            parser=whole_number(1),
            metavar="N",
            help="Loop repetitions after which a robot's patrol (a recurrent LTL task) is "
            "done; overrides the scenario's horizon (default: patrol until max_steps).",
            show_default=False,
        ),
    ] = None,
    fast: Annotated[
        bool,
        typer.Option(
            "--fast/--full-rate",
            help="Record only the decision steps: while every robot is in robot mode the "
            "team's motion is simulated at once and run.json gets one sample per decision "
            "step (same decisions, plans, events and decision-step cells).",
        ),
    ] = False,
) -> None:
    """Run the multi-robot mission of a scenario (unknown obstacles, trust, operator).

    Writes run.json (traces, events, assignments, operator_log, result) and, unless
    --no-figures, paths.png, trust.png, snapshots.png (or .svg, .pdf) and run.gif in the
    --out folder; with --report also report.html. Exit 0 when the independent check finds
    eq. 4.2 satisfied (every goal reached, the collision term, moves of the transition
    system, no collision, no contact, every robot's own task), 1 when it is violated (what
    failed is printed: which robot, which conjunct, at which step), 3 when the run was
    stopped by max_steps with liveness conjuncts undecided. A task the mission cannot
    carry out is refused before the run (exit 2).
    """
    from hri_formal.mission import Mission, ReplayOperator, check_log, run_json
    from hri_formal.mission.explain import failure_sentences
    from hri_formal.scenario.load import load_scenario, with_horizon

    progress = Progress(quiet)
    with reported_errors():
        check_out_dir(out)  # before the work: a bad --out fails at once
        sc = load_scenario(scenario)
        if horizon is not None:
            sc = with_horizon(sc, horizon)
        operator = None
        if replay is not None:
            operator = ReplayOperator.from_file(replay)
            seed = _session_seed(replay, scenario, seed, progress)
        mission = Mission(sc, operator=operator, seed=seed, timeout=timeout, fast=fast)
        with progress.bar(f"{sc.name}: step", sc.max_steps) as update:
            while not mission.done:  # run_mission's loop, with a progress bar
                view = mission.step()
                goals = f"{view.team_goals_reached}/{view.team_goals} goals"
                loops = _loops_text(mission)
                goals += f", {loops}" if loops else ""
                update(view.step, description=f"{sc.name}: {goals}, step")
            update(mission.log.steps, total=mission.log.steps)
        log = mission.log
        if isinstance(operator, ReplayOperator):
            for warning in [*operator.warnings, *operator.unused()]:
                typer.echo(f"warning: {warning}", err=True)
        result = check_log(log)
        out_dir = prepare_out_dir(out)
        write_run_outputs(log, out_dir, figures, result, fmt=fmt.value, report=report)
        if report:
            progress(f"wrote {out_dir / 'report.html'}")
        progress(
            f"{sc.name}: {log.steps} steps, {log.seconds:.1f} s; goals reached: "
            f"{result['all_goals_reached']}, collisions: {result['collisions']}, "
            f"contacts: {result['obstacle_contacts']}, spec satisfied: {result['spec_satisfied']}"
        )
        progress(f"wrote {out_dir / 'run.json'}")
    if result["verdict"] == "unknown":
        typer.echo(
            "error: the run was stopped by max_steps; undecided liveness conjuncts: "
            + "; ".join(result["unknown"]),
            err=True,
        )
        raise typer.Exit(EXIT_UNKNOWN)
    if not result["spec_satisfied"]:
        typer.echo("error: the mission did not satisfy its specification:", err=True)
        for sentence in failure_sentences(run_json(log, result), sc):
            typer.echo(f"  - {sentence}", err=True)
        raise typer.Exit(EXIT_NEGATIVE)
