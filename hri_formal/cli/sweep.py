"""``hri sweep``: every case of a study on Dask, resumable, in one table."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from hri_formal.cli.common import Progress, QuietOpt, prepare_out_dir, reported_errors

__all__ = ["sweep"]


def sweep(
    study: Annotated[Path, typer.Argument(help="Study YAML file.", show_default=False)],
    out: Annotated[Path, typer.Option("--out", "-o", help="Output folder.")],
    scheduler: Annotated[
        str | None,
        typer.Option("--scheduler", help="Address of a running Dask scheduler (tcp://host:8786)."),
    ] = None,
    workers: Annotated[
        int, typer.Option("--workers", min=1, help="Processes of the local Dask cluster.")
    ] = 2,
    retry_failed: Annotated[
        bool, typer.Option("--retry-failed", help="Run again the cases that ended in an error.")
    ] = False,
    quiet: QuietOpt = False,
) -> None:
    """Run every case of a study (a base scenario and what varies) on Dask.

    A local cluster by default, an existing scheduler with --scheduler. Finished cases are
    kept in OUT/cases/, so running again after an interruption skips them. Writes
    OUT/results.csv (and results.parquet when pyarrow is installed) and summary plots.
    """
    from hri_formal.study import load_study, run_study
    from hri_formal.viz.study import summary_plots

    progress = Progress(quiet)
    with reported_errors():
        st = load_study(study)
        out_dir = prepare_out_dir(out)
        progress(f"{st.name}: {len(st.cases)} case(s)")
        res = run_study(st, out_dir, scheduler, workers, not quiet, retry_failed)
        failed = sum(r.get("status") != "ok" for r in res.rows)
        progress(
            f"ran {len(res.ran)}, skipped {len(res.skipped)} already finished, "
            f"{failed} with an error; {res.wall_s:.1f} s on {res.workers} worker(s)"
        )
        for f in [*res.files, *summary_plots(st, res.rows, out_dir)]:
            progress(f"wrote {f}")
