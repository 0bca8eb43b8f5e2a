"""The robot collision avoidance protocol of section 4.3.1, as a pure function.

At every decision step each robot states its intent: the cell it is in and the cells it
will cross in the coming move (none if it stays). For robots :math:`i`, :math:`j` that
can communicate (:math:`\\pi^c_i`), the exchanged intents and plans show an imminent
collision (:math:`\\pi^o_i`) when

- ``head_on``: they are about to swap cells, or each one's coming cells (a short look-ahead
  of its plan) hold the other's cell and, step by step, the two look-aheads meet (one cell
  at one step, or a swap): their paths run opposite along the same cells. Plans made
  around each other in time (one waits in a side cell while the other passes) do not meet;
- ``crossing``: both are about to enter the same cell;
- ``blocked``: one is about to enter the cell of the other, which is not leaving it, or
  which follows a human path (it moves anywhere inside its cells, and may stay in its cell
  for much of the move), or one following a human path is about to enter the cell of
  another robot, leaving or not (it may get there before the other has left).

Then :math:`\\pi^u_i` is false for the robot that gives way: it waits (crossing, blocked)
or replans (head-on: the lower-priority robot). :math:`\\pi^o_i` is the observation of a
conflict *robot i must act on*: the robot with the right of way, which keeps its move, has
not observed one (it has nothing to avoid), so eq. 4.2's term
:math:`\\square(\\pi^c_i \\wedge \\pi^o_i \\rightarrow \\neg\\pi^u_i)` holds by the protocol and
is checked on the record (:func:`hri_formal.mission.report.check_log`). Priority policy:
the higher ``priority`` wins; ties go to the robot whose id sorts first. A robot that moves
into a cell whose occupant ends up waiting must wait too; this is repeated until nothing
changes, so no two robots end a move in one cell and none swap cells.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

from hri_formal.core.workspace import Cell

__all__ = ["Intent", "Decision", "resolve", "outranks", "meet"]


@dataclass(frozen=True)
class Intent:
    """What a robot means to do in the coming move.

    Attributes
    ----------
    robot : str
    cell : Cell
        Where it is.
    path : tuple of Cell
        The cells it will cross in this move, ending in its next cell; empty if it stays.
    ahead : tuple of Cell
        Its plan's next few cells after that, one per step (a repeated cell is a wait): the
        look-ahead for head-on encounters. Shorter than the others' when the plan ends
        there (the robot then stays).
    priority : int
    free : bool
        Whether it follows a human path (or returns along one): it moves anywhere inside the
        cells it crosses rather than between cell midpoints, so no robot may enter its cell
        during the move, and it may enter no cell another robot is in.
    """

    robot: str
    cell: Cell
    path: tuple[Cell, ...]
    ahead: tuple[Cell, ...]
    priority: int
    free: bool = False

    @property
    def moving(self) -> bool:
        """True when the robot means to leave its cell."""
        return bool(self.path)

    @property
    def target(self) -> Cell:
        """The cell it ends the move in."""
        return self.path[-1] if self.path else self.cell


@dataclass(frozen=True)
class Decision:
    """The protocol's verdict for one robot.

    Attributes
    ----------
    robot : str
    communication : bool
        :math:`\\pi^c`: another robot is within communication range.
    observation : bool
        :math:`\\pi^o`: an imminent collision is observed that this robot must avoid (it
        gives way); the robot with the right of way does not observe one.
    control : bool
        :math:`\\pi^u`: the nominal (LQR) motion goes ahead; False means wait or replan.
    action : str
        ``"go"``, ``"stay"`` (no move was intended), ``"wait"`` or ``"replan"``.
    conflict : str
        ``"none"``, ``"head_on"``, ``"crossing"`` or ``"blocked"``.
    others : tuple of str
        The robots it gives way to.
    """

    robot: str
    communication: bool
    observation: bool
    control: bool
    action: str
    conflict: str
    others: tuple[str, ...]


def meet(a: Intent, b: Intent) -> bool:
    """Return True when the look-aheads of ``a`` and ``b`` collide.

    They collide when they put both robots in one cell at one step, or swap them between
    two steps; each robot stays at the end of its look-ahead if that is the shorter one.
    """
    sa, sb = [a.target, *a.ahead], [b.target, *b.ahead]
    n = max(len(sa), len(sb))
    sa += [sa[-1]] * (n - len(sa))
    sb += [sb[-1]] * (n - len(sb))
    pa, pb = a.cell, b.cell
    for ca, cb in zip(sa, sb, strict=True):
        if ca == cb or (ca == pb and cb == pa and ca != pa):
            return True
        pa, pb = ca, cb
    return False


def outranks(a: Intent, b: Intent) -> bool:
    """Return True when ``a`` has the right of way over ``b`` (see the module doc)."""
    if a.priority != b.priority:
        return a.priority > b.priority
    return a.robot < b.robot


def _near(intents: Mapping[str, Intent], ids: Sequence[str]) -> dict[str, set[str]]:
    """Return, per robot, the robots whose cell, move or look-ahead cells meet its own."""
    where: dict[Cell, set[str]] = {}
    spans: dict[str, set[Cell]] = {}
    for i in ids:
        it = intents[i]
        spans[i] = {it.cell, *it.path, *it.ahead}
        for c in spans[i]:
            where.setdefault(c, set()).add(i)
    return {i: set().union(*(where[c] for c in spans[i])) - {i} for i in ids}


def resolve(
    intents: Mapping[str, Intent],
    in_range: Callable[[str, str], bool],
    groups: Sequence[frozenset[str]] = (),
) -> dict[str, Decision]:
    """Decide who moves, who waits and who replans.

    Parameters
    ----------
    intents : mapping of robot id to Intent
    in_range : callable
        ``in_range(i, j)`` tells whether robots ``i`` and ``j`` can communicate.
    groups : sequence of frozenset of str
        Robots following one joint plan of the supervisor: no conflict is looked for
        between members of a group (their plan is collision free), and if one member cannot
        move, the whole group waits so that the joint plan stays in step.

    Returns
    -------
    dict of robot id to Decision
    """
    ids = sorted(intents)
    comm = {i: any(in_range(i, j) for j in ids if j != i) for i in ids}
    action: dict[str, str] = {i: ("go" if intents[i].moving else "stay") for i in ids}
    conflict: dict[str, str] = {i: "none" for i in ids}
    others: dict[str, list[str]] = {i: [] for i in ids}
    observed: dict[str, bool] = {i: False for i in ids}

    def give_way(loser: str, winner: str, kind: str, what: str) -> None:
        observed[loser] = True  # the winner keeps its move: no conflict for it to act on
        if action[loser] in ("go", "stay") or (what == "replan" and action[loser] == "wait"):
            if intents[loser].moving or what == "replan":
                action[loser] = what
        if conflict[loser] == "none" or kind == "head_on":
            conflict[loser] = kind
        if winner not in others[loser]:
            others[loser].append(winner)

    # Every rule below needs one robot's cell, move or look-ahead to meet the other's:
    # only such pairs are looked at (in the same order as all pairs would be).
    near = _near(intents, ids)
    for n, i in enumerate(ids):
        for j in ids[n + 1 :]:
            if j not in near[i]:
                continue
            if not in_range(i, j) or any(i in g and j in g for g in groups):
                continue
            a, b = intents[i], intents[j]
            win, lose = (a, b) if outranks(a, b) else (b, a)
            swap = a.moving and b.moving and a.target == b.cell and b.target == a.cell
            a_next = set(a.path) | set(a.ahead)
            b_next = set(b.path) | set(b.ahead)
            opposite = (
                a.moving and b.moving and b.cell in a_next and a.cell in b_next and meet(a, b)
            )
            if swap or opposite:
                give_way(lose.robot, win.robot, "head_on", "replan")
                continue
            if a.moving and b.moving and set(a.path) & set(b.path):
                give_way(lose.robot, win.robot, "crossing", "wait")
                continue
            if a.moving and b.cell in a.path and (not b.moving or a.free or b.free):
                give_way(i, j, "blocked", "wait")
            if b.moving and a.cell in b.path and (not a.moving or a.free or b.free):
                give_way(j, i, "blocked", "wait")

    # A robot whose move crosses the cell of a robot that does not leave it must wait; a
    # group waits as one.
    changed = True
    while changed:
        changed = False
        for g in groups:
            if any(action[m] in ("wait", "replan") for m in g if m in action):
                for m in g:
                    if m in action and action[m] == "go":
                        action[m] = "wait"
                        observed[m] = True
                        conflict[m] = "blocked" if conflict[m] == "none" else conflict[m]
                        changed = True
        for i in ids:
            if action[i] != "go":
                continue
            for j in ids:
                if j == i or j not in near[i] or any(i in g and j in g for g in groups):
                    continue
                stays = action[j] != "go" or intents[i].free or intents[j].free
                hit = (stays and intents[j].cell in intents[i].path) or (
                    action[j] == "go" and set(intents[i].path) & set(intents[j].path)
                )
                if hit:
                    action[i] = "wait"
                    observed[i] = True
                    if conflict[i] == "none":
                        conflict[i] = "blocked"
                    if j not in others[i]:
                        others[i].append(j)
                    changed = True
                    break
    return {
        i: Decision(
            robot=i,
            communication=comm[i],
            observation=observed[i],
            control=action[i] in ("go", "stay"),
            action=action[i],
            conflict=conflict[i],
            others=tuple(others[i]),
        )
        for i in ids
    }
