"""Joint plans: several robots at once, no shared cells, no swaps, fewest steps.

The supervisor's centralized model (thesis section 4.3.1): the product of the robots'
transition systems in one NuSMV model (:func:`hri_formal.checker.smv.team_model`).
"""

from __future__ import annotations

import time
from collections.abc import Hashable, Mapping
from dataclasses import dataclass

from hri_formal.checker import nusmv
from hri_formal.checker.smv import SmvModel, TeamModel, team_model
from hri_formal.core.transition import TransitionSystem
from hri_formal.errors import NoPlanError, PlanVerificationError
from hri_formal.ltl.ast import Formula
from hri_formal.planning.single import Plan, plan, verify_plan

__all__ = ["JointPlan", "plan_joint"]


@dataclass(frozen=True)
class JointPlan:
    """A centralized plan of several robots (from :func:`plan_joint`).

    Attributes
    ----------
    paths : dict of robot id to tuple of states
        One path per robot, all of the same length; each robot stays put after its last
        state (the loop).
    seconds : float
    model : TeamModel
    """

    paths: Mapping[str, tuple[Hashable, ...]]
    seconds: float
    model: TeamModel

    @property
    def makespan(self) -> int:
        """Number of joint steps."""
        return len(next(iter(self.paths.values()))) - 1


def plan_joint(
    systems: dict[str, TransitionSystem],
    specs: dict[str, Formula],
    timeout: float | None = nusmv.DEFAULT_TIMEOUT,
    title: str = "team plan",
) -> JointPlan:
    """Plan for several robots at once: no two in one cell, no swaps, fewest steps.

    One centralized NuSMV model (the product of the robots' systems, see
    :func:`hri_formal.checker.smv.team_model`); the joint plan is verified: transitions, collision
    constraints, and each robot's specification on its own lasso by the evaluator.

    Raises
    ------
    NoPlanError
        When no joint plan exists.
    PlanVerificationError
        When the plan NuSMV returned breaks a constraint (a bug).
    """
    t0 = time.perf_counter()
    model = team_model(systems, specs, title)
    res = nusmv.shortest_path_to(model.text, model.target, timeout=timeout)
    if not res.found:
        reasons = []
        for rid, ts in systems.items():
            try:
                plan(ts, specs[rid], "shortest", timeout)
            except NoPlanError as exc:
                reasons.append(f"{rid}: {exc.reason}")
        detail = "; ".join(reasons) or "the robots cannot all reach their goals without meeting"
        raise NoPlanError(f"no joint plan: {detail}")
    steps = [model.decode(v) for v in res.states]
    paths = {rid: tuple(step[rid] for step in steps) for rid in model.robots}
    out = JointPlan(paths, time.perf_counter() - t0, model)
    _verify_joint(systems, specs, out)
    return out


def _verify_joint(
    systems: dict[str, TransitionSystem], specs: dict[str, Formula], jp: JointPlan
) -> None:
    ids = list(jp.paths)
    for rid in ids:
        path = jp.paths[rid]
        ts = systems[rid]
        p = Plan(path, len(path) - 1, "shortest", specs[rid], 0.0, SmvModel("", "", "", {}))
        verify_plan(ts, p)
    n = len(jp.paths[ids[0]])
    for k in range(n):
        cells = [jp.paths[r][k] for r in ids]
        if len(set(cells)) != len(cells):
            raise PlanVerificationError(f"joint plan puts two robots in one cell at step {k}")
        if k + 1 < n:
            for i, a in enumerate(ids):
                for b in ids[i + 1 :]:
                    pa, pb = jp.paths[a], jp.paths[b]
                    if pa[k + 1] == pb[k] and pb[k + 1] == pa[k] and pa[k] != pa[k + 1]:
                        raise PlanVerificationError(f"joint plan swaps {a} and {b} at step {k}")
