"""Running a study on Dask, resumable, and writing its table.

Each finished case is written at once to ``OUT/cases/<case id>.json`` (atomically), so an
interrupted study loses only the cases that were running; run again with the same output
folder, it skips every case whose file is there (a case's id is a digest of its scenario,
so an edited study or base scenario makes new cases) and runs the rest. At the end the
table of every case of the study, in the study's order, goes to ``results.csv`` (and
``results.parquet`` when pyarrow is installed). The summary plots are
:func:`hri_formal.viz.study.summary_plots` (``hri sweep`` draws them).
"""

from __future__ import annotations

import contextlib
import csv
import json
import os
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hri_formal.errors import ScenarioError
from hri_formal.study.cases import run_case
from hri_formal.study.spec import Case, Study

__all__ = ["StudyRun", "run_study", "results_table", "write_results"]

#: Columns every row starts with; the ``vary`` keys and the metrics follow.
FIRST_COLUMNS = ("case", "case_id", "status", "error", "wall_s")


@dataclass(frozen=True)
class StudyRun:
    """What :func:`run_study` did.

    Attributes
    ----------
    rows : tuple of dict
        One row per case, in the study's order.
    ran : tuple of str
        Ids of the cases run now.
    skipped : tuple of str
        Ids of the cases already finished in the output folder (not run again).
    workers : int
        Dask workers that ran them (0 when nothing was left to run).
    wall_s : float
    files : tuple of Path
        The files written.
    """

    rows: tuple[dict[str, Any], ...]
    ran: tuple[str, ...]
    skipped: tuple[str, ...]
    workers: int
    wall_s: float
    files: tuple[Path, ...]


def _case_file(out: Path, case: Case) -> Path:
    return out / "cases" / f"{case.case_id}.json"


def _write_atomic(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _finished(out: Path, case: Case, retry_failed: bool) -> dict[str, Any] | None:
    path = _case_file(out, case)
    try:
        row = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None  # not run, or cut short while being written: run it
    if retry_failed and row.get("status") != "ok":
        return None
    return row


@contextlib.contextmanager
def _client(scheduler: str | None, workers: int) -> Iterator[Any]:
    from dask.distributed import Client, LocalCluster

    cluster = None
    try:
        if scheduler:
            client = Client(scheduler, timeout="10s")
        else:
            cluster = LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
            )
            client = Client(cluster)
    except (OSError, TimeoutError) as exc:
        if cluster is not None:
            cluster.close()
        raise ScenarioError(f"cannot reach the Dask scheduler: {exc}", scheduler) from None
    try:
        yield client
    finally:
        with contextlib.suppress(Exception):  # workers whose NuSMV process stops at once
            client.run(_stop_checker)
        client.close()
        if cluster is not None:
            cluster.close()


def _stop_checker() -> None:
    """Stop a Dask worker's NuSMV process (it starts again on the next check)."""
    from hri_formal.checker import nusmv

    nusmv.shutdown()


def run_study(
    study: Study,
    out: Path,
    scheduler: str | None = None,
    workers: int = 2,
    progress: bool = True,
    retry_failed: bool = False,
    on_case: Callable[[Case, dict[str, Any]], None] | None = None,
) -> StudyRun:
    """Run every case not finished yet on Dask and write the results.

    Parameters
    ----------
    study : Study
    out : Path
        Output folder (created); holds ``cases/`` and the results.
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``); default: a local
        cluster of ``workers`` processes, closed at the end.
    workers : int
        Processes of the local cluster.
    progress : bool
        Show a progress bar (rich, on stderr).
    retry_failed : bool
        Run again the cases whose earlier run ended in an error.
    on_case : callable, optional
        Called with each case and its row as it finishes (in the caller's process).

    Returns
    -------
    StudyRun
    """
    if workers < 1:
        raise ScenarioError(f"--workers must be at least 1, got {workers}")
    t0 = time.perf_counter()
    (out / "cases").mkdir(parents=True, exist_ok=True)
    rows: dict[str, dict[str, Any]] = {}
    todo: list[Case] = []
    for case in study.cases:
        row = _finished(out, case, retry_failed)
        if row is None:
            todo.append(case)
        else:
            rows[case.case_id] = row
    skipped = tuple(rows)
    n_workers = 0
    if todo:
        n_workers = _run_on_dask(study, out, todo, rows, scheduler, workers, progress, on_case)
    ordered = tuple(rows[c.case_id] for c in study.cases)
    files = write_results(study, ordered, out)
    return StudyRun(
        ordered,
        tuple(c.case_id for c in todo),
        skipped,
        n_workers,
        time.perf_counter() - t0,
        tuple(files),
    )


def _run_on_dask(
    study: Study,
    out: Path,
    todo: list[Case],
    rows: dict[str, dict[str, Any]],
    scheduler: str | None,
    workers: int,
    progress: bool,
    on_case: Callable[[Case, dict[str, Any]], None] | None,
) -> int:
    from dask.distributed import as_completed
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    done_before = len(study.cases) - len(todo)
    with _client(scheduler, workers) as client:
        n_workers = len(client.scheduler_info().get("workers", {}))
        futures = {
            client.submit(run_case, study.kind, case.scenario, study.timeout, pure=False): case
            for case in todo
        }
        bar = Progress(
            "[progress.description]{task.description}",
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            console=Console(stderr=True),
            disable=not progress,
        )
        with bar:
            task = bar.add_task(study.name, total=len(study.cases), completed=done_before)
            for fut in as_completed(futures):
                case = futures[fut]
                row = {
                    "case": case.index,
                    "case_id": case.case_id,
                    **case.params,
                    **fut.result(),
                }
                _write_atomic(_case_file(out, case), json.dumps(row, default=str) + "\n")
                rows[case.case_id] = row
                if on_case is not None:
                    on_case(case, row)
                bar.advance(task)
    return n_workers


def results_table(study: Study, rows: tuple[dict[str, Any], ...]) -> list[str]:
    """Return the table's columns: the first ones, the ``vary`` keys, then the metrics."""
    columns = [*FIRST_COLUMNS[:2], *study.vary_keys, *FIRST_COLUMNS[2:]]
    for row in rows:
        for key in row:
            if key not in columns:
                columns.append(key)
    return columns


def write_results(study: Study, rows: tuple[dict[str, Any], ...], out: Path) -> list[Path]:
    """Write ``results.csv`` and, when pyarrow is installed, ``results.parquet``."""
    columns = results_table(study, rows)
    files = []
    csv_path = out / "results.csv"
    fd, tmp = tempfile.mkstemp(dir=out, prefix=".results.csv.", suffix=".tmp")
    with os.fdopen(fd, "w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, columns, restval="")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: _cell(row.get(k)) for k in columns})
    os.replace(tmp, csv_path)
    files.append(csv_path)
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        pass
    else:
        table = pa.Table.from_pylist(
            [{k: _parquet_cell(row.get(k)) for k in columns} for row in rows]
        )
        pq.write_table(table, out / "results.parquet")
        files.append(out / "results.parquet")
    return files


def _cell(value: Any) -> Any:
    if value is None:
        return ""
    if isinstance(value, dict | list):
        return json.dumps(value)
    return value


def _parquet_cell(value: Any) -> Any:
    if isinstance(value, dict | list):
        return json.dumps(value)
    if isinstance(value, bool | int | float) or value is None:
        return float(value) if isinstance(value, int) and not isinstance(value, bool) else value
    return str(value)
