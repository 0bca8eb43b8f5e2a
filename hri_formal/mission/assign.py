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
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np
from scipy.optimize import linear_sum_assignment

from hri_formal.scenario.model import Goal

__all__ = ["trust_shares", "trust_assignment"]

_UNREACHABLE = 1e6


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
