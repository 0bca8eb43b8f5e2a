"""``hri auv``: the AUV studies of chapters 2 and 3 from the command line.

Commands (each driven by a scenario YAML, by default ``scenarios/auv_<command>.yaml``)::

    hri auv crosscurrent [--mode auto|manual|collaborative] --out DIR [--scenario FILE]
    hri auv sweep --out DIR [--scheduler ADDRESS] [--workers N] [--scenario FILE]
    hri auv obstacles --out DIR [--scenario FILE]
    hri auv figure8 --out DIR [--scenario FILE]

Each writes ``metrics.json`` and figures into ``DIR``. Errors print one line on stderr and
exit with the code of :func:`hri_formal.errors.exit_code` (2 for bad input).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from enum import Enum
from pathlib import Path
from typing import Annotated

import typer

from hri_formal.cli.common import check_out_dir, reported_errors, whole_number
from hri_formal.core.files import staged_folder

__all__ = ["app"]

app = typer.Typer(
    name="auv",
    help="AUV studies: LQR waypoint following, switched-LQR human-robot collaboration.",
    no_args_is_help=True,
    add_completion=False,
)


class ModeChoice(str, Enum):
    """Control modes of the cross-current study."""

    auto = "auto"
    manual = "manual"
    collaborative = "collaborative"


OutOpt = Annotated[Path, typer.Option("--out", help="Output directory.")]
ScnOpt = Annotated[
    Path | None, typer.Option("--scenario", help="Scenario YAML (default: scenarios/auv_*.yaml).")
]


def _load(kind: str, scenario: Path | None):  # noqa: ANN202 - a scenario model
    from hri_formal.auv.scenario import default_scenario_path, load_scenario

    return load_scenario(scenario or default_scenario_path(kind), kind=kind)


def _report(
    files: list[Path], metrics: dict, keys: tuple[str, ...], echo: Callable = typer.echo
) -> None:
    echo(json.dumps({k: metrics[k] for k in keys if k in metrics}))
    echo(f"wrote {len(files)} files to {files[0].parent}")


@app.command()
def crosscurrent(
    out: OutOpt,
    mode: Annotated[
        ModeChoice | None, typer.Option("--mode", help="Override the scenario's mode.")
    ] = None,
    scenario: ScnOpt = None,
) -> None:
    """Cross-current study (section 2.4) in one mode."""
    from hri_formal.auv.studies import run_crosscurrent, write_crosscurrent

    with reported_errors():
        check_out_dir(out)  # before the work: a bad --out fails at once
        scn = _load("crosscurrent", scenario)
        res = run_crosscurrent(scn, mode.value if mode else None)
        with staged_folder(out) as stage:  # moved into OUT only when complete
            files = write_crosscurrent(res, stage, scn.current.field() if scn.current else None)
        files = [out / f.relative_to(stage) for f in files]
        _report(
            files,
            res.metrics(),
            (
                "mode",
                "waypoints_reached",
                "waypoints_total",
                "mission_time_s",
                "operator_time_s",
                "max_utilization",
                "final_utilization",
            ),
        )


@app.command()
def sweep(
    out: OutOpt,
    scheduler: Annotated[
        str | None, typer.Option("--scheduler", help="Dask scheduler address.")
    ] = None,
    workers: Annotated[
        int, typer.Option("--workers", parser=whole_number(1), help="Local Dask workers.")
    ] = 2,
    scenario: ScnOpt = None,
) -> None:
    """Robustness sweep (Table 2.2) over 27 band currents, in parallel on Dask."""
    from hri_formal.auv.studies import run_sweep, write_sweep

    with reported_errors():
        check_out_dir(out)  # before the work: a bad --out fails at once
        scn = _load("sweep", scenario)
        res = run_sweep(scn, scheduler=scheduler, workers=workers)
        with staged_folder(out) as stage:  # moved into OUT only when complete
            files = write_sweep(res, stage)
        files = [out / f.relative_to(stage) for f in files]
        typer.echo(json.dumps(res.summary))
        typer.echo(f"wrote {len(files)} files to {out}")


@app.command()
def obstacles(out: OutOpt, scenario: ScnOpt = None) -> None:
    """Obstacle avoidance with operator path updates (chapter 3, Algorithm 2)."""
    from hri_formal.auv.studies import run_obstacles, write_obstacles

    with reported_errors():
        check_out_dir(out)  # before the work: a bad --out fails at once
        scn = _load("obstacles", scenario)
        res = run_obstacles(scn)
        with staged_folder(out) as stage:  # moved into OUT only when complete
            files = write_obstacles(res, scn, stage)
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
def figure8(out: OutOpt, scenario: ScnOpt = None) -> None:
    """Autonomous LQR through a 3-D figure eight (Figs. 2.2-2.3)."""
    from hri_formal.auv.studies import run_figure8, write_figure8

    with reported_errors():
        check_out_dir(out)  # before the work: a bad --out fails at once
        scn = _load("figure8", scenario)
        res = run_figure8(scn)
        with staged_folder(out) as stage:  # moved into OUT only when complete
            files = write_figure8(res, stage)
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
