"""``hri run``: the multi-robot mission of a scenario."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from hri_formal.cli.common import (
    EXIT_NEGATIVE,
    EXIT_UNKNOWN,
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
from hri_formal.core.files import staged_folder
from hri_formal.scenario import load_scenario

__all__ = ["run", "write_run_outputs"]


def write_run_outputs(
    log: Any, out_dir: Path, figures: bool, result: dict[str, Any] | None = None
) -> list[Path]:
    """Write run.json (with the independent check's result) and, if asked, the figures.

    The one writer of a mission's outputs, for ``hri run`` and ``hri console`` alike:
    staged, then moved into ``out_dir`` together, so a failure leaves an earlier run
    intact. ``result`` is :func:`~hri_formal.mission.check_log`'s, computed when not given.
    Returns the paths written in ``out_dir``.
    """
    from hri_formal.mission import check_log, run_json

    if result is None:
        result = check_log(log)
    names = ["run.json"]
    with staged_folder(out_dir) as stage:
        write_json_atomic(stage / "run.json", run_json(log, result))
        if figures:
            from hri_formal.viz.mission import save_figures

            names.extend(p.name for p in save_figures(log, stage))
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


def run(
    scenario: ScenarioArg,
    out: Annotated[Path, typer.Option("--out", "-o", help="Output folder.")],
    seed: Annotated[
        int | None,
        typer.Option("--seed", parser=whole_number(), help="Overrides the scenario's seed."),
    ] = None,
    figures: Annotated[
        bool, typer.Option("--figures/--no-figures", help="Save figures and the GIF.")
    ] = True,
    timeout: TimeoutOpt = 60.0,
    quiet: QuietOpt = False,
    replay: Annotated[
        Path | None,
        typer.Option(
            "--replay",
            help="Take the operator's answers from this file: an earlier run.json (its "
            "operator_log), a console session log (session.jsonl; its seed too, unless "
            "--seed) or {\"answers\": [...]}, each at its recorded step.",
            show_default=False,
        ),
    ] = None,
) -> None:
    """Run the multi-robot mission of a scenario (unknown obstacles, trust, operator).

    Writes run.json (traces, events, assignments, operator_log, result) and, unless
    --no-figures, paths.png, trust.png, snapshots.png and run.gif in OUT. Exit 0 when the
    independent check finds eq. 4.2 satisfied (every goal reached, the collision term,
    moves of the transition system, no collision, no contact), 1 when it is violated, 3 when
    the run was stopped by max_steps with liveness conjuncts undecided.
    """
    from hri_formal.mission import ReplayOperator, check_log, run_mission

    progress = Progress(quiet)
    with reported_errors():
        check_out_dir(out)  # before the work: a bad --out fails at once
        sc = load_scenario(scenario)
        operator = None
        if replay is not None:
            operator = ReplayOperator.from_file(replay)
            seed = _session_seed(replay, scenario, seed, progress)
        log = run_mission(sc, seed=seed, timeout=timeout, progress=progress, operator=operator)
        result = check_log(log)
        out_dir = prepare_out_dir(out)
        write_run_outputs(log, out_dir, figures, result)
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
        typer.echo(f"error: the mission did not satisfy its specification: {result}", err=True)
        raise typer.Exit(EXIT_NEGATIVE)
