"""``hri auv``: the AUV studies of chapters 2 and 3 from the command line.

Commands (the scenario YAML is the first argument; ``scenarios/auv_*.yaml`` are examples)::

    hri auv crosscurrent SCENARIO -o DIR [--mode auto|manual|collaborative|all] [--no-cache]
    hri auv sweep SCENARIO -o DIR [--scheduler ADDRESS] [--workers N] [--no-cache]
    hri auv obstacles SCENARIO -o DIR
    hri auv figure8 SCENARIO -o DIR
    hri auv epsilon-study SCENARIO -o DIR [-e 0.03 -e 0.1 ...] [--scaling none|diagonal]
    hri auv calibrate SCENARIO -o DIR [-g 30 -g 100 ...] [-w 0.03 -w 0.1 ...] [--tolerance 0.25]

Each writes ``metrics.json`` (``comparison.json`` for ``--mode all``) and figures into
``DIR``. The switched Riccati set is cached (``.npz``, keyed by a hash of the model, the
weights and epsilon) and reused by later runs with the same configuration. Errors print one
line on stderr and exit with the code of :func:`hri_formal.errors.exit_code` (2 for bad
input).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from enum import Enum
from pathlib import Path
from typing import Annotated, Any

import typer

from hri_formal.cli.common import (
    FiguresOpt,
    Format,
    FormatOpt,
    HriCommand,
    OutOpt,
    Progress,
    QuietOpt,
    ScenarioArg,
    check_out_dir,
    finite_float,
    reported_errors,
    whole_number,
)
from hri_formal.core.files import staged_folder

__all__ = ["app"]

app = typer.Typer(
    name="auv",
    help="AUV studies: LQR waypoint following, switched-LQR human-robot collaboration.",
    no_args_is_help=True,
    add_completion=False,
)


class ModeChoice(str, Enum):
    """Control modes of the cross-current study (``all``: the three on the same axes)."""

    auto = "auto"
    manual = "manual"
    collaborative = "collaborative"
    all = "all"


NoCacheOpt = Annotated[
    bool,
    typer.Option(
        "--no-cache",
        help="Recompute the switched Riccati set instead of loading it from the cache.",
    ),
]
CacheDirOpt = Annotated[
    Path | None,
    typer.Option(
        "--cache-dir",
        metavar="DIR",
        help="Folder of the Riccati-set cache (default ~/.cache/hri-formal/auv).",
    ),
]
SchedulerOpt = Annotated[
    str | None, typer.Option("--scheduler", metavar="ADDRESS", help="Dask scheduler address.")
]
WorkersOpt = Annotated[
    int,
    typer.Option(
        "--workers",
        parser=whole_number(1),
        metavar="N",
        help="Local Dask workers (1: in this process).",
    ),
]


def _load(kind: str, scenario: Path) -> Any:
    from hri_formal.auv.scenario import load_scenario

    return load_scenario(scenario, kind=kind)


def _riccati(no_cache: bool, cache_dir: Path | None) -> Any:
    from hri_formal.auv.missions import riccati_cache

    return riccati_cache(cache_dir, use_cache=not no_cache)


def _draw(folder: Path, fmt: Format) -> list[Path]:
    """Draw a folder's figures from the records just written into it (as hri figures does)."""
    from hri_formal.viz.auv import redraw_auv

    return redraw_auv(folder, fmt.value)


def _report(
    files: list[Path], metrics: dict, keys: tuple[str, ...], echo: Callable = typer.echo
) -> None:
    echo(json.dumps({k: metrics[k] for k in keys if k in metrics}))
    echo(f"wrote {len(files)} files to {files[0].parent}")


_KEYS = (
    "mode",
    "waypoints_reached",
    "waypoints_total",
    "waypoints_missed",
    "mission_time_s",
    "operator_time_s",
    "max_utilization",
    "switches",
)


@app.command(cls=HriCommand)
def crosscurrent(
    scenario: ScenarioArg,
    out: OutOpt,
    mode: Annotated[
        ModeChoice | None,
        typer.Option("--mode", help="Override the scenario's mode; 'all' compares the three."),
    ] = None,
    no_cache: NoCacheOpt = False,
    cache_dir: CacheDirOpt = None,
    figures: FiguresOpt = True,
    fmt: FormatOpt = Format.png,
    quiet: QuietOpt = False,
) -> None:
    """Cross-current study (section 2.4) in one mode, or the three compared (Table 2.1).

    Writes metrics.json and timeseries.json (the recorded run, from which hri figures
    draws the figures again); with --mode all, comparison.json and comparison.png and one
    folder per mode.
    """
    from hri_formal.auv.studies import (
        run_comparison,
        run_crosscurrent,
        write_comparison,
        write_crosscurrent,
    )

    progress = Progress(quiet)
    with reported_errors():
        check_out_dir(out)  # before the work: a bad --out fails at once
        scn = _load("crosscurrent", scenario)
        field = scn.current.field() if scn.current else None
        riccati = _riccati(no_cache, cache_dir)
        if mode == ModeChoice.all:
            progress("running the three modes")
            results = run_comparison(scn, riccati=riccati)
            with staged_folder(out) as stage:  # moved into OUT only when complete
                files = write_comparison(results, stage, field)
                if figures:
                    files += _draw(stage, fmt)
                    for name in results:
                        files += _draw(stage / name, fmt)
            files = [out / f.relative_to(stage) for f in files]
            for r in results.values():
                typer.echo(json.dumps({k: r.metrics()[k] for k in _KEYS}))
            typer.echo(f"wrote {len(files)} files to {out}")
            return
        res = run_crosscurrent(scn, mode.value if mode else None, riccati=riccati)
        with staged_folder(out) as stage:
            files = write_crosscurrent(res, stage, field)
            if figures:
                files += _draw(stage, fmt)
        files = [out / f.relative_to(stage) for f in files]
        _report(files, res.metrics(), _KEYS)


class ScalingChoice(str, Enum):
    """Coordinates of the redundancy test."""

    none = "none"
    diagonal = "diagonal"


@app.command("epsilon-study", cls=HriCommand)
def epsilon_study(
    scenario: ScenarioArg,
    out: OutOpt,
    epsilon: Annotated[
        list[float] | None,
        typer.Option(
            "--epsilon",
            "-e",
            parser=finite_float(0.0),
            metavar="EPS",
            help="An epsilon to try (repeat the option).",
        ),
    ] = None,
    scaling: Annotated[
        ScalingChoice | None, typer.Option("--scaling", help="Default: the scenario's.")
    ] = None,
    steps: Annotated[
        int | None,
        typer.Option(
            "--steps",
            parser=whole_number(1),
            metavar="N",
            help="Backward steps (default: the scenario's).",
        ),
    ] = None,
    figures: FiguresOpt = True,
    fmt: FormatOpt = Format.png,
    quiet: QuietOpt = False,
) -> None:
    """Switched Riccati sets for a list of epsilon values: size, SDPs, time, suboptimality."""
    from hri_formal.auv.studies import design_for, run_epsilon_study, write_epsilon_study

    with reported_errors():
        check_out_dir(out)
        scn = _load("crosscurrent", scenario)
        design = design_for(scn, False)
        eps = epsilon or [0.01, 0.03, 0.1, 0.3]
        runs = run_epsilon_study(
            design,
            eps,
            scaling=scaling.value if scaling else None,
            max_steps=steps,
            progress=Progress(quiet),
        )
        with staged_folder(out) as stage:
            files = write_epsilon_study(runs, stage)
            if figures:
                files += _draw(stage, fmt)
        files = [out / f.relative_to(stage) for f in files]
        for r in runs:
            row = r.row()
            row.pop("sizes")
            typer.echo(json.dumps(row))
        typer.echo(f"wrote {len(files)} files to {out}")


@app.command(cls=HriCommand)
def sweep(
    scenario: ScenarioArg,
    out: OutOpt,
    scheduler: SchedulerOpt = None,
    workers: WorkersOpt = 2,
    no_cache: NoCacheOpt = False,
    cache_dir: CacheDirOpt = None,
    quiet: QuietOpt = False,
) -> None:
    """Robustness sweep (Table 2.2) over a grid of band currents, in parallel on Dask."""
    from hri_formal.auv.studies import run_sweep, write_sweep

    with reported_errors():
        check_out_dir(out)  # before the work: a bad --out fails at once
        scn = _load("sweep", scenario)
        riccati = _riccati(no_cache, cache_dir)
        with Progress(quiet).bar("sweep", 1) as update:
            res = run_sweep(
                scn,
                scheduler=scheduler,
                workers=workers,
                riccati=riccati,
                progress=lambda done, total: update(done, total),
            )
        with staged_folder(out) as stage:  # moved into OUT only when complete
            files = write_sweep(res, stage)
        files = [out / f.relative_to(stage) for f in files]
        typer.echo(json.dumps(res.summary))
        typer.echo(f"wrote {len(files)} files to {out}")


@app.command(cls=HriCommand)
def obstacles(
    scenario: ScenarioArg,
    out: OutOpt,
    figures: FiguresOpt = True,
    fmt: FormatOpt = Format.png,
    quiet: QuietOpt = False,
) -> None:
    """Obstacle avoidance with operator path updates (chapter 3, Algorithm 2).

    Writes metrics.json, timeseries.json and the figures: route, the stages of Fig. 3.2,
    the sensor reading and the mode against time, the inputs.
    """
    from hri_formal.auv.studies import run_obstacles, write_obstacles

    with reported_errors():
        check_out_dir(out)  # before the work: a bad --out fails at once
        scn = _load("obstacles", scenario)
        Progress(quiet)("computing the chapter-3 Riccati set and running Algorithm 2")
        res = run_obstacles(scn)
        boxes = [o.box() for o in scn.obstacles]
        with staged_folder(out) as stage:  # moved into OUT only when complete
            files = write_obstacles(res, stage, boxes, scn.control.sensor_range_m)
            if figures:
                files += _draw(stage, fmt)
        files = [out / f.relative_to(stage) for f in files]
        m = res.metrics()
        _report(
            files,
            m,
            (
                "waypoints_reached",
                "waypoints_total",
                "finished",
                "collided",
                "min_clearance_m",
                "mission_time_s",
            ),
        )
        for r in res.metrics_requests():
            typer.echo(
                f"request at {r['position']} {r['distance_m']} m from obstacle {r['obstacle']}"
            )


@app.command(cls=HriCommand)
def figure8(
    scenario: ScenarioArg,
    out: OutOpt,
    figures: FiguresOpt = True,
    fmt: FormatOpt = Format.png,
) -> None:
    """Autonomous LQR through a 3-D figure eight (Figs. 2.2-2.3)."""
    from hri_formal.auv.studies import run_figure8, write_figure8

    with reported_errors():
        check_out_dir(out)  # before the work: a bad --out fails at once
        scn = _load("figure8", scenario)
        res = run_figure8(scn)
        with staged_folder(out) as stage:  # moved into OUT only when complete
            files = write_figure8(res, stage)
            if figures:
                files += _draw(stage, fmt)
        files = [out / f.relative_to(stage) for f in files]
        _report(
            files,
            res.metrics(),
            (
                "mode",
                "waypoints_reached",
                "waypoints_total",
                "mission_time_s",
                "closest_approach_m",
            ),
        )


@app.command(cls=HriCommand)
def calibrate(
    scenario: ScenarioArg,
    out: OutOpt,
    gamma_weight: Annotated[
        list[float] | None,
        typer.Option(
            "--gamma-weight",
            "-g",
            parser=finite_float(0.0),
            metavar="Q",
            help="A q_gamma to try (repeat the option; default 0 10 30 100 300 1000).",
        ),
    ] = None,
    engagement_weight: Annotated[
        list[float] | None,
        typer.Option(
            "--engagement-weight",
            "-w",
            parser=finite_float(0.0),
            metavar="Q",
            help="A q_e to try (repeat the option; default 0 0.01 0.03 0.1 0.3 1).",
        ),
    ] = None,
    tolerance: Annotated[
        float,
        typer.Option(
            "--tolerance",
            parser=finite_float(0.0),
            metavar="T",
            help="The rule's deviation bound: at most (1 + T) x the manual mode's.",
        ),
    ] = 0.1,
    scheduler: SchedulerOpt = None,
    workers: WorkersOpt = 2,
    no_cache: NoCacheOpt = False,
    cache_dir: CacheDirOpt = None,
    figures: FiguresOpt = True,
    fmt: FormatOpt = Format.png,
    quiet: QuietOpt = False,
) -> None:
    """Calibrate the manual mode's costs: operator share vs deviation, and the default.

    Sweeps the per-sample utilization weight q_gamma and engagement cost q_e, runs the
    collaborative cross-current mission for each, draws the Pareto front and picks the
    default by the stated rule (--tolerance); the thesis's point is drawn beside it.
    """
    from hri_formal.auv.calibrate import (
        DEFAULT_ENGAGEMENT_WEIGHTS,
        DEFAULT_GAMMA_WEIGHTS,
        CalibrationRule,
        run_calibration,
        write_calibration,
    )

    with reported_errors():
        check_out_dir(out)
        scn = _load("crosscurrent", scenario)
        rule = CalibrationRule(tolerance)
        with Progress(quiet).bar("calibration", 1) as update:
            res = run_calibration(
                scn,
                gamma_weight or DEFAULT_GAMMA_WEIGHTS,
                engagement_weight or DEFAULT_ENGAGEMENT_WEIGHTS,
                rule=rule,
                cache_dir=cache_dir,
                use_cache=not no_cache,
                scheduler=scheduler,
                workers=workers,
                progress=lambda done, total: update(done, total),
            )
        doc = res.as_json()
        with staged_folder(out) as stage:
            files = write_calibration(res, stage)
            if figures:
                files += _draw(stage, fmt)
        files = [out / f.relative_to(stage) for f in files]
        typer.echo(f"rule: {doc['rule']}")
        if doc["chosen"] is None:
            typer.echo("no run reached every waypoint: nothing to choose")
        else:
            c = doc["chosen"]
            typer.echo(
                json.dumps(
                    {
                        "chosen_gamma_weight": c["gamma_weight"],
                        "chosen_engagement_weight": c["engagement_weight"],
                        "operator_share": c["operator_share"],
                        "deviation_m": c["deviation_m"],
                        "max_utilization": c["max_utilization"],
                        "meets_target": doc["chosen_meets_target"],
                        "manual_deviation_m": doc["references"]["manual"]["deviation_m"],
                        "front_size": len(doc["front"]),
                    }
                )
            )
        typer.echo(f"wrote {len(files)} files to {out}")
