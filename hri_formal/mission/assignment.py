"""Trust-based goal assignment (section 4.3) and its verification by contracts.

Rule: the robots share the remaining team goals in proportion to trust. With :math:`n`
goals and trust :math:`T_i`, robot :math:`i`'s share is :math:`n T_i / \\sum_j T_j`,
rounded by the largest-remainder method (ties: higher trust, then priority, then the
order of the scenario); equal trust gives equal shares (to within one goal). Which goals
each robot gets is then the assignment of goals to the robots' slots of least total
distance (obstacle-free path length on the map the team knows; unreachable goals cost a
large penalty), solved exactly as a linear assignment problem. Final goals are shared the
same way, separately. A robot whose trust is 0 gets no goal while another robot is
trusted.

In a mission, goals are assigned at the start (the scenario's ``assignment`` when it has
one) and after every fault, from each robot's planning cell on the map the team knows;
each candidate assignment is checked with the contract obligations of
:mod:`hri_formal.contracts.decomposition` on that map, and only one whose obligations all
hold is used (:func:`assign`; a failing candidate is an ``assignment_rejected`` event and
the next is tried); it is recorded in ``assignments`` (a ``reassignment`` event after the
start).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np
from scipy.optimize import linear_sum_assignment

from hri_formal.contracts.decomposition import check_obligations, decompose
from hri_formal.core.workspace import Workspace
from hri_formal.errors import CheckTimeout
from hri_formal.mission.goals import planning_cell, remaining
from hri_formal.mission.knowledge import known_of
from hri_formal.mission.state import MissionState
from hri_formal.scenario.model import Goal

__all__ = [
    "trust_shares",
    "trust_assignment",
    "candidates",
    "assign",
    "verify_assignment",
    "UNKNOWN_RETRIES",
]

_UNREACHABLE = 1e6

UNKNOWN_RETRIES = 1
"""How many more rounds of the candidates :func:`assign` tries when none was verified and
a verdict was unknown (a check that ran out of time, e.g. on a loaded machine): an unknown
verdict proves nothing either way, so it is asked again rather than leaving the goals
unassigned for good."""


def trust_shares(
    trust: Mapping[str, float], n: int, order: Sequence[str] | None = None
) -> dict[str, int]:
    """Split ``n`` goals among robots in proportion to trust (largest remainder).

    Parameters
    ----------
    trust : mapping of robot id to float
        Non-negative trust values.
    n : int
        Number of goals.
    order : sequence of str, optional
        Robot ids in the order that breaks the last ties (default: ``trust``'s order).

    Returns
    -------
    dict of robot id to int
        Shares summing to ``n``.

    Examples
    --------
    >>> trust_shares({"r1": 0.5, "r2": 0.5, "r3": 0.5}, 6)
    {'r1': 2, 'r2': 2, 'r3': 2}
    >>> trust_shares({"r1": 0.8, "r2": 0.2}, 5)
    {'r1': 4, 'r2': 1}
    """
    ids = list(order) if order is not None else list(trust)
    if not ids:
        return {}
    total = sum(max(0.0, trust[i]) for i in ids)
    weights = {i: (max(0.0, trust[i]) / total if total > 0 else 1.0 / len(ids)) for i in ids}
    exact = {i: n * weights[i] for i in ids}
    shares = {i: int(math.floor(exact[i] + 1e-9)) for i in ids}
    left = n - sum(shares.values())
    rank = sorted(ids, key=lambda i: (-(exact[i] - shares[i]), -trust[i], ids.index(i)))
    for i in rank[:left]:
        shares[i] += 1
    return shares


def trust_assignment(
    goals: Sequence[Goal],
    final_goals: Sequence[Goal],
    trust: Mapping[str, float],
    cost: Callable[[str, Goal], float],
    order: Sequence[str] | None = None,
) -> dict[str, tuple[Goal, ...]]:
    """Assign team goals to robots: shares by trust, goals by least total distance.

    Parameters
    ----------
    goals, final_goals : sequences of Goal
        Remaining team goals and final goals.
    trust : mapping of robot id to float
    cost : callable
        ``cost(robot, goal)``: distance of the goal for the robot (``inf`` if unreachable).
    order : sequence of str, optional
        Robot order for ties.

    Returns
    -------
    dict of robot id to tuple of Goal
        Reach goals first, then final goals, each in the order of the input.
    """
    ids = list(order) if order is not None else list(trust)
    out: dict[str, list[Goal]] = {i: [] for i in ids}
    for group in (list(goals), list(final_goals)):
        if not group:
            continue
        shares = trust_shares(trust, len(group), ids)
        slots = [i for i in ids for _ in range(shares[i])]
        matrix = np.array(
            [[min(cost(r, g), _UNREACHABLE) for g in group] for r in slots], dtype=float
        )
        rows, cols = linear_sum_assignment(matrix)
        chosen = {c: slots[r] for r, c in zip(rows, cols, strict=True)}
        for k, g in enumerate(group):
            out[chosen[k]].append(g)
    return {i: tuple(v) for i, v in out.items()}


def _split(
    given: Mapping[str, Sequence[Goal]], finals: Sequence[Goal]
) -> tuple[dict[str, tuple[Goal, ...]], dict[str, tuple[Goal, ...]]]:
    final_props = {g.prop for g in finals}
    reach = {rid: tuple(g for g in gs if g.prop not in final_props) for rid, gs in given.items()}
    final = {rid: tuple(g for g in gs if g.prop in final_props) for rid, gs in given.items()}
    return reach, final


Candidate = tuple[str, dict[str, tuple[Goal, ...]], dict[str, tuple[Goal, ...]]]
"""A candidate assignment: its name, the reach goals and the final goals per robot."""


def _trust_candidate(
    m: MissionState, name: str, trust: Mapping[str, float], goals: list[Goal], finals: list[Goal]
) -> Candidate:
    known = known_of(m)
    both = trust_assignment(
        goals,
        finals,
        trust,
        lambda rid, g: m.maps.distance(known, planning_cell(m.robots[rid]), g),
        m.order,
    )
    asg, fin = _split(both, finals)
    return name, asg, fin


def candidates(m: MissionState) -> list[Candidate]:
    """Return the assignments to try, best first.

    At the start: the scenario's ``assignment`` when it has one. Then the trust-proportional
    split (``trust``), the equal split (``balanced``: the next best when trust makes the
    first one fail) and, after the start, the current assignment (``current``: every robot
    keeps its goals left).
    """
    goals = [g for g in m.scenario.goals if g.prop not in m.reached]
    finals = list(m.scenario.final_goals)
    out: list[Candidate] = []
    if m.k == 0 and m.scenario.assignment is not None:
        given = {rid: tuple(m.scenario.assignment.get(rid, ())) for rid in m.order}
        out.append(("scenario", *_split(given, finals)))
    trust = {rid: m.trust.trust(rid) for rid in m.order}
    out.append(_trust_candidate(m, "trust", trust, goals, finals))
    out.append(_trust_candidate(m, "balanced", dict.fromkeys(m.order, 1.0), goals, finals))
    if m.k > 0:
        cur = {
            rid: tuple(g for g in m.robots[rid].goals.team_goals if g.prop not in m.reached)
            for rid in m.order
        }
        finals_now = {rid: tuple(m.robots[rid].goals.team_finals) for rid in m.order}
        out.append(("current", cur, finals_now))
    seen: set[str] = set()
    unique = []
    for name, asg, fin in out:
        key = repr(
            sorted((rid, [g.prop for g in asg.get(rid, ()) + fin.get(rid, ())]) for rid in m.order)
        )
        if key not in seen:
            seen.add(key)
            unique.append((name, asg, fin))
    return unique


def assign(m: MissionState, reason: str) -> None:
    """Assign the team goals left (see the module documentation) and record it.

    The candidates of :func:`candidates` are checked in turn; the first whose obligations
    all hold is used. Each one that fails is recorded as an ``assignment_rejected`` event
    with its failing obligations (and the ``attempt``: when no candidate holds and a
    verdict was unknown, a time-out, the candidates are checked again, at most
    :data:`UNKNOWN_RETRIES` more times). When none holds, nothing unverified is used: after the
    start the robots keep their goals (``kept``), at the start the team goals stay
    unassigned (and the run fails its check).

    Parameters
    ----------
    m : MissionState
    reason : str
        ``start`` or what caused the re-assignment (e.g. ``fault of r1``).
    """
    ws = m.maps.workspace(known_of(m))
    chosen: Candidate | None = None
    detail = ""
    for attempt in range(1 + UNKNOWN_RETRIES):
        unknown = False
        for name, asg, fin in candidates(m):
            verified, detail = verify_assignment(m, ws, asg, fin)
            if verified:
                chosen = (name, asg, fin)
                break
            unknown |= "unknown" in detail
            m.event(
                None,
                "assignment_rejected",
                reason=reason,
                candidate=name,
                goals={
                    rid: [g.to_json() for g in asg.get(rid, ()) + fin.get(rid, ())]
                    for rid in m.order
                },
                failed=detail,
                attempt=attempt + 1,
            )
        if chosen is not None or not unknown:
            break
    if chosen is None:
        if m.k > 0:
            used = "kept"
            asg = {rid: tuple(m.robots[rid].goals.team_goals) for rid in m.order}
            fin = {rid: tuple(m.robots[rid].goals.team_finals) for rid in m.order}
        else:
            used = "none"
            asg = {rid: () for rid in m.order}
            fin = {rid: () for rid in m.order}
        verified = False
        detail = f"no candidate holds; last: {detail}"
    else:
        used, asg, fin = chosen
        verified = True
    changed = False
    for rid, rb in m.robots.items():
        new_goals, new_finals = list(asg.get(rid, ())), list(fin.get(rid, ()))
        if [g.prop for g in new_goals] != [g.prop for g in rb.goals.team_goals] or [
            g.prop for g in new_finals
        ] != [g.prop for g in rb.goals.team_finals]:
            changed = True
            rb.plan.needs_plan = True
        rb.goals.team_goals, rb.goals.team_finals = new_goals, new_finals
    goals_json = {
        rid: [g.to_json() for g in asg.get(rid, ()) + fin.get(rid, ())] for rid in m.order
    }
    m.log.assignments.append(
        {
            "step": m.step,
            "reason": reason,
            "candidate": used,
            "goals": goals_json,
            "verified": verified,
            "obligations": detail,
        }
    )
    if m.k > 0 or reason != "start":
        m.event(
            None,
            "reassignment",
            reason=reason,
            goals=goals_json,
            changed=changed,
            verified=verified,
        )


def verify_assignment(
    m: MissionState,
    ws: Workspace,
    asg: Mapping[str, tuple[Goal, ...]],
    fin: Mapping[str, tuple[Goal, ...]],
) -> tuple[bool, str]:
    """Check the contract obligations of an assignment on the map the team knows.

    With no team goal there is nothing to assign (each robot has only its own goals, as
    in a plain path-finding problem) and no check is made.

    Returns
    -------
    (bool, str)
        Whether every obligation holds, and which failed (or why it is unknown).
    """
    sc = m.scenario
    if not sc.goals and not sc.final_goals:
        return True, "no team goal to assign"

    robots = tuple(
        dataclasses.replace(
            rb.spec,
            start=planning_cell(rb),
            goals=tuple(remaining(m, rb.spec.goals)),
        )
        for rb in (m.robots[rid] for rid in m.order)
    )
    goals = tuple(g for g in sc.goals if g.prop not in m.reached)
    team = {rid: asg.get(rid, ()) + fin.get(rid, ()) for rid in m.order}
    sub = dataclasses.replace(sc, workspace=ws, robots=robots, goals=goals, assignment=team)
    try:
        verification = check_obligations(decompose(sub, team), m.timeout)
    except CheckTimeout as exc:
        return False, f"unknown: {exc}"
    failed = [f"{o.name}: {o.detail}" for o in verification.failed()]
    failed += [f"{o.name}: {o.detail}" for o in verification.obligations if o.holds is None]
    return verification.all_hold, "; ".join(failed) if failed else "all obligations hold"
