"""Space-time reservations: the cells other robots will occupy, step by step.

When robots exchange plans (the communication proposition of thesis section 4.3.1), a
robot can plan around the others *in time*: wait in a side cell while another passes
through a door, instead of avoiding that door for ever. The other robots' plans become
reservations, which :func:`hri_formal.planning.single.plan` turns into constraints of the model
(:func:`hri_formal.checker.smv.timed_model`):

- ``cells``: cell ``c`` is taken at step ``k`` (steps count from the start of the new plan,
  0 being now);
- ``moves``: some robot moves from ``b`` to ``a`` between steps ``k`` and ``k + 1``, so the
  planning robot must not move from ``a`` to ``b`` then (a swap);
- ``parked``: cell ``c`` is taken from step ``k`` on, for ever (a robot whose plan ends
  there).

This module holds the data and an independent checker; it knows nothing of NuSMV.
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property

__all__ = ["Reservations", "from_paths", "violations"]


@dataclass(frozen=True)
class Reservations:
    """Cells and moves that other robots have claimed.

    Attributes
    ----------
    cells : frozenset of (state, int)
        ``(c, k)``: another robot is in ``c`` at step ``k``.
    moves : frozenset of (state, state, int)
        ``(a, b, k)``: the planning robot may not go from ``a`` to ``b`` between steps
        ``k`` and ``k + 1`` (another robot goes from ``b`` to ``a`` then).
    parked : mapping of state to int
        ``c -> k``: another robot is in ``c`` at every step from ``k`` on.
    """

    cells: frozenset[tuple[Hashable, int]] = frozenset()
    moves: frozenset[tuple[Hashable, Hashable, int]] = frozenset()
    parked: Mapping[Hashable, int] = field(default_factory=dict)

    @property
    def horizon(self) -> int:
        """The first step after which only parked cells are taken (at least 1)."""
        last = [k + 1 for _c, k in self.cells] + [k + 1 for _a, _b, k in self.moves]
        return max([1, *last, *self.parked.values()])

    def __bool__(self) -> bool:
        return bool(self.cells or self.moves or self.parked)

    def taken(self, cell: Hashable, k: int) -> bool:
        """Return True when ``cell`` is taken at step ``k``."""
        start = self.parked.get(cell)
        return (cell, k) in self.cells or (start is not None and k >= start)

    @cached_property
    def last_steps(self) -> dict[Hashable, int]:
        """The last step at which each cell of ``cells`` is taken (parking aside)."""
        last: dict[Hashable, int] = {}
        for c, k in self.cells:
            last[c] = max(k, last.get(c, k))
        return last

    def free_from(self, cell: Hashable) -> float:
        """Return the first step from which ``cell`` stays free for ever (inf if parked)."""
        if cell in self.parked:
            return float("inf")
        return self.last_steps[cell] + 1 if cell in self.last_steps else 0

    def restricted(self, states: Iterable[Hashable]) -> Reservations:
        """Return the reservations that concern ``states`` only."""
        keep = set(states)
        return Reservations(
            frozenset(ck for ck in self.cells if ck[0] in keep),
            frozenset(m for m in self.moves if m[0] in keep and m[1] in keep),
            {c: k for c, k in self.parked.items() if c in keep},
        )


def from_paths(
    paths: Iterable[Sequence[Hashable]],
    parked: bool | Sequence[bool] = True,
    arriving: Mapping[Hashable, int] | None = None,
) -> Reservations:
    """Return the reservations of other robots' timed paths.

    Parameters
    ----------
    paths : iterable of sequences of states
        Each path starts with the robot's state now (step 0) and has one state per coming
        step (a repeated state is a wait).
    parked : bool or sequence of bool
        Whether each robot stays in its last state for ever after its path (the default),
        or only for the path's length.
    arriving : mapping of state to int, optional
        States where robots that have no plan yet will stay for ever, from the step given
        (e.g. their goal, from the earliest step they can reach it).

    Returns
    -------
    Reservations
        Step 0 is not reserved (the planning robot is somewhere else now).
    """
    paths = [list(p) for p in paths]
    flags = [parked] * len(paths) if isinstance(parked, bool) else list(parked)
    if len(flags) != len(paths):
        raise ValueError("parked needs one flag per path")
    cells: set[tuple[Hashable, int]] = set()
    moves: set[tuple[Hashable, Hashable, int]] = set()
    park: dict[Hashable, int] = {}
    for path, stays in zip(paths, flags, strict=True):
        if not path:
            continue
        for k in range(1, len(path)):
            cells.add((path[k], k))
            if path[k] != path[k - 1]:
                moves.add((path[k], path[k - 1], k - 1))
        if stays:
            end = len(path) - 1
            # A path ending in a wait: park from where the robot last arrives.
            while end > 0 and path[end - 1] == path[-1]:
                end -= 1
            park[path[-1]] = min(park.get(path[-1], end), max(end, 1))
    for c, k in (arriving or {}).items():
        park[c] = min(park.get(c, k), max(k, 1))
    # Cells of parked robots need no step-by-step entry from their parking step on.
    cells = {(c, k) for c, k in cells if not (c in park and k >= park[c])}
    return Reservations(frozenset(cells), frozenset(moves), park)


def violations(path: Sequence[Hashable], res: Reservations, stays: bool = True) -> list[str]:
    """Return how a timed path breaks reservations (empty when it keeps them all).

    Parameters
    ----------
    path : sequence of states
        The planning robot's state at steps 0, 1, ...
    res : Reservations
    stays : bool
        Whether the robot stays in its last state for ever afterwards (then that state must
        be free from the last step on).
    """
    out = []
    for k, c in enumerate(path):
        if k > 0 and res.taken(c, k):
            out.append(f"in {c} at step {k}, taken by another robot")
        if k + 1 < len(path) and path[k + 1] != c and (c, path[k + 1], k) in res.moves:
            out.append(f"swaps cells with another robot from {c} to {path[k + 1]} at step {k}")
    if stays and path:
        end, last = len(path) - 1, path[-1]
        later = res.last_steps.get(last, -1) > end or (
            last in res.parked and res.parked[last] > end
        )
        if later:
            out.append(f"stays in {last}, which another robot enters later")
    return out
