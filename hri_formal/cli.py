"""The ``hri`` command line: a thin layer over the library.

Commands::

    hri plan SCENARIO.yaml --out DIR [--engine auto|ltl|shortest] [--timeout S] [--quiet]
    hri smv SCENARIO.yaml [--robot ID] [--engine ...]

Exit codes are those of :mod:`hri_formal.cli_common`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from hri_formal import cli_auv, cli_verify, nusmv
from hri_formal.cli_common import (
    EXIT_CHECKER,
    EXIT_NEGATIVE,
    EXIT_UNKNOWN,
    Progress,
    prepare_out_dir,
    reported_errors,
    write_json_atomic,
    write_text_atomic,
)
from hri_formal.planning import ENGINES
from hri_formal.report import team_plan_json
from hri_formal.scenario import load_scenario
from hri_formal.team import plan_scenario, robot_model

__all__ = ["app", "main"]

app = typer.Typer(
    name="hri",
    help="Formal human-robot interaction: plan, verify and simulate human-robot teams.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

ScenarioArg = Annotated[Path, typer.Argument(help="Scenario YAML file.", show_default=False)]
EngineOpt = Annotated[
    str,
    typer.Option(
        "--engine",
        help="Encoding: 'shortest' (fewest moves, reach/avoid/final-goal specifications), "
        "'ltl' (any LTL), or 'auto' (shortest when it fits).",
    ),
]
TimeoutOpt = Annotated[
    float, typer.Option("--timeout", min=0.1, help="Time limit of each NuSMV check, seconds.")
]
QuietOpt = Annotated[bool, typer.Option("--quiet", "-q", help="No progress messages.")]


def _check_engine(engine: str) -> None:
    if engine not in ENGINES:
        raise typer.BadParameter(f"must be one of {', '.join(ENGINES)}", param_hint="--engine")


@app.command()
def plan(
    scenario: ScenarioArg,
    out: Annotated[Path, typer.Option("--out", "-o", help="Output folder.")],
    engine: EngineOpt = "auto",
    timeout: TimeoutOpt = nusmv.DEFAULT_TIMEOUT,
    quiet: QuietOpt = False,
    figure: Annotated[bool, typer.Option(help="Save plan.png.")] = True,
) -> None:
    """Plan for every robot of a scenario (all obstacles known).

    Writes plan.json, one ROBOT.smv per robot and plan.png in OUT. Exit 0 when every robot
    has a plan, 1 when one has none, 2 for bad input, 3 on a time-out.
    """
    _check_engine(engine)
    progress = Progress(quiet)
    with reported_errors():
        sc = load_scenario(scenario)
        result = plan_scenario(sc, engine=engine, timeout=timeout, progress=progress)
        out_dir = prepare_out_dir(out)
        for rid, outcome in result.outcomes.items():
            if outcome.model is not None:
                write_text_atomic(out_dir / f"{rid}.smv", outcome.model.text)
        write_json_atomic(out_dir / "plan.json", team_plan_json(result))
        if figure:
            from hri_formal.plotting import plot_team_plan

            plot_team_plan(result, out_dir / "plan.png")
        for rid, o in result.outcomes.items():
            if o.plan is not None:
                progress(f"{rid}: {o.plan.moves} moves ({o.plan.engine}, {o.plan.seconds:.2f} s)")
            else:  # failures are reported even with --quiet
                label = o.status.replace("_", " ")
                typer.echo(f"error: {rid}: {label}: {o.error}", err=True)
        progress(f"wrote {out_dir / 'plan.json'}")
    status = result.status
    if status == "no_plan":
        raise typer.Exit(EXIT_NEGATIVE)
    if status == "timeout":
        raise typer.Exit(EXIT_UNKNOWN)
    if status == "error":
        raise typer.Exit(EXIT_CHECKER)


@app.command()
def smv(
    scenario: ScenarioArg,
    robot: Annotated[
        str | None, typer.Option("--robot", help="Robot id (default: the first robot).")
    ] = None,
    engine: EngineOpt = "auto",
) -> None:
    """Print the NuSMV model of a robot's plan (pipe it to NuSMV to rerun it by hand)."""
    _check_engine(engine)
    with reported_errors():
        sc = load_scenario(scenario)
        rid = robot if robot is not None else sc.robots[0].id
        sc.robot(rid)
        typer.echo(robot_model(sc, rid, engine).text, nl=False)


@app.command()
def run(
    scenario: ScenarioArg,
    out: Annotated[Path, typer.Option("--out", "-o", help="Output folder.")],
    seed: Annotated[
        int | None, typer.Option("--seed", help="Overrides the scenario's seed.")
    ] = None,
    figures: Annotated[
        bool, typer.Option("--figures/--no-figures", help="Save figures and the GIF.")
    ] = True,
    timeout: TimeoutOpt = 60.0,
    quiet: QuietOpt = False,
) -> None:
    """Run the multi-robot mission of a scenario (unknown obstacles, trust, operator).

    Writes run.json (traces, events, assignments, result) and, unless --no-figures,
    paths.png, trust.png, snapshots.png and run.gif in OUT. Exit 0 when the independent
    check finds every goal reached with no collision and no contact, 1 otherwise.
    """
    from hri_formal.mission import check_log, run_json, run_mission

    progress = Progress(quiet)
    with reported_errors():
        sc = load_scenario(scenario)
        log = run_mission(sc, seed=seed, timeout=timeout, progress=progress)
        result = check_log(log)
        out_dir = prepare_out_dir(out)
        write_json_atomic(out_dir / "run.json", run_json(log, result))
        if figures:
            from hri_formal.mission_plots import save_figures

            save_figures(log, out_dir)
        progress(
            f"{sc.name}: {log.steps} steps, {log.seconds:.1f} s; goals reached: "
            f"{result['all_goals_reached']}, collisions: {result['collisions']}, "
            f"contacts: {result['obstacle_contacts']}, spec satisfied: {result['spec_satisfied']}"
        )
        progress(f"wrote {out_dir / 'run.json'}")
    if not result["spec_satisfied"]:
        typer.echo(f"error: the mission did not satisfy its specification: {result}", err=True)
        raise typer.Exit(EXIT_NEGATIVE)


app.command("verify")(cli_verify.verify)


@app.command("import-movingai")
def import_movingai(
    map_file: Annotated[Path, typer.Argument(help="Moving AI .map file.", show_default=False)],
    scen_file: Annotated[Path, typer.Argument(help="Moving AI .scen file.", show_default=False)],
    out: Annotated[Path, typer.Option("--out", "-o", help="Scenario YAML file to write.")],
    agents: Annotated[int, typer.Option("--agents", "-k", min=1, help="First K agents.")] = 10,
    comm_range: Annotated[
        float | None,
        typer.Option(
            "--comm-range",
            help="Every robot's communication range in cells (default: the map's diagonal, "
            "so every robot knows every plan, as in path finding).",
            show_default=False,
        ),
    ] = None,
) -> None:
    """Convert a Moving AI MAPF instance into a scenario (each agent's goal a final goal)."""
    import yaml

    from hri_formal.movingai import scenario_data

    with reported_errors():
        data = scenario_data(map_file, scen_file, agents, comm_range)
        prepare_out_dir(out.parent if str(out.parent) else Path("."))
        write_text_atomic(out, yaml.safe_dump(data, sort_keys=False, default_flow_style=None))
        load_scenario(out)  # the file we wrote must load
    typer.echo(f"wrote {out} ({agents} agents)", err=True)


app.add_typer(cli_auv.app, name="auv", help="AUV companion module (thesis chapters 2-3).")


def main() -> None:
    """Run the ``hri`` command."""
    app()
