"""``hri auv``: the AUV studies of chapters 2 and 3 from the command line.

Commands (the scenario YAML is the first argument; ``scenarios/auv_*.yaml`` are examples)::

    hri auv crosscurrent SCENARIO -o DIR [--mode auto|manual|collaborative|all] [--no-cache]
    hri auv sweep SCENARIO -o DIR [--scheduler ADDRESS] [--workers N] [--no-cache]
    hri auv obstacles SCENARIO -o DIR
    hri auv figure8 SCENARIO -o DIR
    hri auv epsilon-study SCENARIO -o DIR [-e 0.03 -e 0.1 ...] [--scaling none|diagonal]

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

from hri_formal.cli.common import ScenarioArg, check_out_dir, reported_errors, whole_number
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


OutOpt = Annotated[Path, typer.Option("--out", "-o", help="Output folder.")]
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
        "--cache-dir", help="Folder of the Riccati-set cache (default ~/.cache/hri-formal/auv)."
    ),
]


def _load(kind: str, scenario: Path) -> Any:
    from hri_formal.auv.scenario import load_scenario

    return load_scenario(scenario, kind=kind)


def _riccati(no_cache: bool, cache_dir: Path | None) -> Any:
    from hri_formal.auv.missions import riccati_cache

    return riccati_cache(cache_dir, use_cache=not no_cache)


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


@app.command()
def crosscurrent(
    scenario: ScenarioArg,
    out: OutOpt,
    mode: Annotated[
        ModeChoice | None,
        typer.Option("--mode", help="Override the scenario's mode; 'all' compares the three."),
    ] = None,
    no_cache: NoCacheOpt = False,
    cache_dir: CacheDirOpt = None,
) -> None:
    """Cross-current study (section 2.4) in one mode, or the three compared (Table 2.1)."""
    from hri_formal.auv.studies import (
        run_comparison,
        run_crosscurrent,
        write_comparison,
        write_crosscurrent,
    )
    from hri_formal.viz.auv import mission_figures, plot_comparison

    with reported_errors():
        check_out_dir(out)  # before the work: a bad --out fails at once
        scn = _load("crosscurrent", scenario)
        field = scn.current.field() if scn.current else None
        riccati = _riccati(no_cache, cache_dir)
        if mode == ModeChoice.all:
            results = run_comparison(scn, riccati=riccati)
            with staged_folder(out) as stage:  # moved into OUT only when complete
                files = write_comparison(results, stage)
                files.append(plot_comparison(results, stage / "comparison.png", field))
                for name, r in results.items():
                    files += mission_figures(r, stage / name, field)
            files = [out / f.relative_to(stage) for f in files]
            for r in results.values():
                typer.echo(json.dumps({k: r.metrics()[k] for k in _KEYS}))
            typer.echo(f"wrote {len(files)} files to {out}")
            return
        res = run_crosscurrent(scn, mode.value if mode else None, riccati=riccati)
        with staged_folder(out) as stage:
            files = write_crosscurrent(res, stage) + mission_figures(res, stage, field)
        files = [out / f.relative_to(stage) for f in files]
        _report(files, res.metrics(), _KEYS)


class ScalingChoice(str, Enum):
    """Coordinates of the redundancy test."""

    none = "none"
    diagonal = "diagonal"


@app.command("epsilon-study")
def epsilon_study(
    scenario: ScenarioArg,
    out: OutOpt,
    epsilon: Annotated[
        list[float] | None,
        typer.Option("--epsilon", "-e", help="An epsilon to try (repeat the option)."),
    ] = None,
    scaling: Annotated[
        ScalingChoice | None, typer.Option("--scaling", help="Default: the scenario's.")
    ] = None,
    steps: Annotated[
        int | None, typer.Option("--steps", min=1, help="Backward steps (default: the scenario's).")
    ] = None,
) -> None:
    """Switched Riccati sets for a list of epsilon values: size, SDPs, time, suboptimality."""
    from hri_formal.auv.studies import design_for, run_epsilon_study, write_epsilon_study
    from hri_formal.viz.auv import plot_epsilon_study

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
            progress=lambda m: typer.echo(m, err=True),
        )
        with staged_folder(out) as stage:
            files = write_epsilon_study(runs, stage)
            files.append(plot_epsilon_study(runs, stage / "epsilon_study.png"))
        for r in runs:
            row = r.row()
            row.pop("sizes")
            typer.echo(json.dumps(row))
        typer.echo(f"wrote {len(files)} files to {out}")


@app.command()
def sweep(
    scenario: ScenarioArg,
    out: OutOpt,
    scheduler: Annotated[
        str | None, typer.Option("--scheduler", help="Dask scheduler address.")
    ] = None,
    workers: Annotated[
        int, typer.Option("--workers", parser=whole_number(1), help="Local Dask workers.")
    ] = 2,
    no_cache: NoCacheOpt = False,
    cache_dir: CacheDirOpt = None,
) -> None:
    """Robustness sweep (Table 2.2) over a grid of band currents, in parallel on Dask."""
    from hri_formal.auv.studies import run_sweep, write_sweep

    with reported_errors():
        check_out_dir(out)  # before the work: a bad --out fails at once
        scn = _load("sweep", scenario)
        res = run_sweep(
            scn, scheduler=scheduler, workers=workers, riccati=_riccati(no_cache, cache_dir)
        )
        with staged_folder(out) as stage:  # moved into OUT only when complete
            files = write_sweep(res, stage)
        files = [out / f.relative_to(stage) for f in files]
        typer.echo(json.dumps(res.summary))
        typer.echo(f"wrote {len(files)} files to {out}")


@app.command()
def obstacles(scenario: ScenarioArg, out: OutOpt) -> None:
    """Obstacle avoidance with operator path updates (chapter 3, Algorithm 2)."""
    from hri_formal.auv.studies import run_obstacles, write_obstacles
    from hri_formal.viz.auv import plot_inputs, plot_obstacle_route

    with reported_errors():
        check_out_dir(out)  # before the work: a bad --out fails at once
        scn = _load("obstacles", scenario)
        res = run_obstacles(scn)
        boxes = [o.box() for o in scn.obstacles]
        with staged_folder(out) as stage:  # moved into OUT only when complete
            files = write_obstacles(res, stage)
            files += [
                plot_obstacle_route(res, boxes, stage / "route.png"),
                plot_inputs(res, stage / "inputs.png"),
            ]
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


@app.command()
def figure8(scenario: ScenarioArg, out: OutOpt) -> None:
    """Autonomous LQR through a 3-D figure eight (Figs. 2.2-2.3)."""
    from hri_formal.auv.studies import run_figure8, write_figure8
    from hri_formal.viz.auv import mission_figures

    with reported_errors():
        check_out_dir(out)  # before the work: a bad --out fails at once
        scn = _load("figure8", scenario)
        res = run_figure8(scn)
        with staged_folder(out) as stage:  # moved into OUT only when complete
            files = write_figure8(res, stage) + mission_figures(res, stage)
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
