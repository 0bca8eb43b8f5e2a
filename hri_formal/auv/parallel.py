"""Run independent AUV tasks in this process or on Dask, with a progress callback.

The sweep (Table 2.2) and the calibration run many independent missions; this is the one
place that starts a local Dask cluster (or connects to a running scheduler) for them.
Progress is reported through a plain callback, so the library has no progress library of
its own: the command line draws it with rich (:class:`hri_formal.cli.common.Progress`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, TypeVar

from hri_formal.errors import ScenarioError

__all__ = ["ProgressFn", "map_tasks"]

T = TypeVar("T")

#: ``progress(done, total)`` after each finished task.
ProgressFn = Callable[[int, int], None]


def map_tasks(
    fn: Callable[..., T],
    shared: Any,
    tasks: Sequence[tuple[Any, ...]],
    scheduler: str | None = None,
    workers: int = 1,
    progress: ProgressFn | None = None,
) -> tuple[list[T], int]:
    """Return ``[fn(shared, *task) for task in tasks]``, computed in parallel if asked.

    With ``workers == 1`` and no ``scheduler`` the tasks run one after the other in this
    process; otherwise on a local Dask cluster of ``workers`` processes (one thread each)
    or on the cluster at ``scheduler``, with ``shared`` scattered to every worker once.

    Parameters
    ----------
    fn : callable
        A module-level function (it is pickled to the workers).
    shared : Any
        The first argument of every call (e.g. a controller design).
    tasks : sequence of tuple
        The remaining arguments of each call.
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``).
    workers : int
        Worker processes of the local cluster (>= 1; ignored with ``scheduler``).
    progress : callable, optional
        Called as ``progress(done, total)`` after each finished task (and once with 0).

    Returns
    -------
    results : list
        In the order of ``tasks``.
    workers : int
        The number of workers that ran them (1 in process).

    Raises
    ------
    ScenarioError
        For ``workers < 1`` or a scheduler that cannot be reached.
    """
    if workers < 1:
        raise ScenarioError(f"workers must be >= 1, got {workers}", key="workers")
    total = len(tasks)
    if progress:
        progress(0, total)
    if scheduler is None and workers == 1:
        out = []
        for i, task in enumerate(tasks):
            out.append(fn(shared, *task))
            if progress:
                progress(i + 1, total)
        return out, 1
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    try:
        if scheduler:
            client = Client(scheduler)
        else:
            cluster = LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
            )
            client = Client(cluster)
    except OSError as exc:
        raise ScenarioError(f"cannot reach Dask scheduler: {exc}", key="scheduler") from exc
    try:
        n_workers = len(client.scheduler_info()["workers"])
        shared_future = client.scatter(shared, broadcast=True)
        futures = [client.submit(fn, shared_future, *task, pure=False) for task in tasks]
        index = {f.key: i for i, f in enumerate(futures)}
        results: list[Any] = [None] * total
        for done, fut in enumerate(as_completed(futures), start=1):
            results[index[fut.key]] = fut.result()
            if progress:
                progress(done, total)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return results, n_workers
