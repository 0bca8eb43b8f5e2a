"""A rich progress bar (with the time left) on stderr for the benchmark scripts' loops."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import TypeVar

T = TypeVar("T")


def track(items: Sequence[T], description: str) -> Iterator[T]:
    """Yield ``items`` while a progress bar on stderr shows how many are done and the ETA.

    The bar is removed when the loop ends, so the printed tables stay as they were.
    """
    from hri_formal.cli.common import rich_progress

    with rich_progress(transient=True) as bar:
        yield from bar.track(items, total=len(items), description=description)


__all__ = ["track"]
