"""The robots' LTL tasks judged on a mission's finite record, conjunct by conjunct.

A run is finite; an LTL task speaks of an infinite one. Each top-level conjunct of a
robot's task (its ``spec`` and the scenario's) is judged on the robot's cells at every
decision step, in this order, by the independent evaluator (:mod:`hri_formal.ltl.evaluator`;
nothing here asks the planner or its automata):

1. ``prefix``: the cells executed decide it, whatever would follow
   (:func:`~hri_formal.ltl.evaluator.evaluate_prefix`): a sequence completed, ``!b U a``
   with ``a`` reached first (``satisfied``), an avoided cell entered (``violated``);
2. ``safety``: a conjunct that only forbids (no ``F`` or ``U`` to fulfil) and that the
   cells executed do not violate is ``satisfied`` on them;
3. ``loops``: a robot that completed ``horizon`` repetitions of its plan's loop (the
   ``loop_completed`` events give the decision steps each spans; the spans must follow
   one another without overlapping, within the run) satisfies a recurrent conjunct such
   as ``G F a`` *for the executed part* when every repetition, repeated for ever,
   satisfies it (each visits ``a``); one that does not is ``violated``;
4. ``final cell``: on a run that ended because nothing was left to do (not cut off by
   ``max_steps``), the robot stays in its last cell for ever: the conjunct is judged on
   that lasso;
5. otherwise ``unknown``: a liveness conjunct on a truncated run (a patrol without a
   horizon, a sequence cut off by ``max_steps``).
"""

from __future__ import annotations

from typing import Any

from hri_formal.core.workspace import Cell
from hri_formal.ltl.ast import (
    And,
    Const,
    Finally,
    Formula,
    Globally,
    Iff,
    Implies,
    Next,
    Not,
    Or,
    Prop,
    Until,
)
from hri_formal.ltl.evaluator import Lasso, evaluate_prefix, holds
from hri_formal.mission.log import MissionLog
from hri_formal.mission.tasks import conjuncts, task_parts

__all__ = ["is_safety", "loop_spans", "judge_tasks", "JUDGED"]

JUDGED = ("prefix", "safety", "loops", "final cell", "undecided")
"""How a conjunct was judged (``result.tasks[robot][i].judged``)."""


def is_safety(formula: Formula, positive: bool = True) -> bool:
    """Return True when ``formula`` (under ``positive`` polarity) only forbids.

    Syntactically: in negation normal form it has no until and no eventually, so every
    violation shows on a finite prefix.
    """
    f = formula
    if isinstance(f, (Const, Prop)):
        return True
    if isinstance(f, Not):
        return is_safety(f.arg, not positive)
    if isinstance(f, (And, Or)):
        return all(is_safety(a, positive) for a in f.args)
    if isinstance(f, Next):
        return is_safety(f.arg, positive)
    if isinstance(f, Implies):
        return is_safety(f.left, not positive) and is_safety(f.right, positive)
    if isinstance(f, Iff):
        return all(is_safety(a, p) for a in (f.left, f.right) for p in (True, False))
    if isinstance(f, Globally):  # G is safe; !G f = F !f is not
        return positive and is_safety(f.arg, positive)
    if isinstance(f, Finally):  # !F f = G !f
        return not positive and is_safety(f.arg, positive)
    if isinstance(f, Until):  # !(a U b) = !a R !b
        return not positive and is_safety(f.left, positive) and is_safety(f.right, positive)
    return False


def loop_spans(log: MissionLog, rid: str) -> list[tuple[int, int]]:
    """Return the decision-step spans ``[start, end)`` of ``rid``'s completed loops."""
    return [
        (int(e["start"]), int(e["end"]))
        for e in log.events
        if e["type"] == "loop_completed" and e.get("robot") == rid
    ]


def _judge(
    part: Formula,
    word: list[frozenset[str]],
    spans: list[tuple[int, int]],
    horizon: int | None,
    truncated: bool,
) -> tuple[str, str, str]:
    """Return (verdict, judged, detail) of one conjunct (see the module documentation)."""
    if not word:
        return "unknown", "undecided", "no cell recorded"
    first = evaluate_prefix(part, word)[0]
    if first is True:
        return "satisfied", "prefix", "the cells executed satisfy it whatever follows"
    if first is False:
        return "violated", "prefix", "the cells executed violate it whatever follows"
    if is_safety(part):
        return "satisfied", "safety", "a safety conjunct the cells executed do not violate"
    if horizon is not None and len(spans) >= horizon:
        ends = [0] + [b for _, b in spans[:-1]]
        for j, ((a, b), before) in enumerate(zip(spans, ends, strict=True), 1):
            if not before <= a < b <= len(word):
                return (
                    "violated",
                    "loops",
                    f"loop {j} (decision steps {a} to {b}) overlaps another or lies outside "
                    "the run",
                )
            segment = word[a:b]
            if not segment or not holds(part, Lasso(tuple(segment), 0)):
                return (
                    "violated",
                    "loops",
                    f"loop {j} (decision steps {a} to {b}) repeated for ever violates it",
                )
        n = len(spans)
        return "satisfied", "loops", f"each of the {n} loops completed, repeated, satisfies it"
    if not truncated:
        verdict = "satisfied" if holds(part, Lasso(tuple(word), len(word) - 1)) else "violated"
        return verdict, "final cell", "judged with the robot staying in its last cell for ever"
    return (
        "unknown",
        "undecided",
        "a liveness conjunct on a run cut off by max_steps"
        + (f" after {len(spans)} of {horizon} loops" if horizon is not None else " (no horizon)"),
    )


def judge_tasks(
    log: MissionLog, tracks: dict[str, list[Cell]], truncated: bool
) -> dict[str, list[dict[str, Any]]]:
    """Judge every robot's task conjunct by conjunct (see the module documentation).

    Parameters
    ----------
    log : MissionLog
    tracks : dict of robot id to list of Cell
        Each robot's cell at every decision step.
    truncated : bool
        Whether ``max_steps`` cut the run off.

    Returns
    -------
    dict of robot id to list of dict
        Robots with a task only; per conjunct ``conjunct`` (text), ``verdict``
        (``satisfied``, ``violated`` or ``unknown``), ``judged`` (one of :data:`JUDGED`),
        ``loops`` (repetitions completed) and ``detail``.
    """
    sc = log.scenario
    out: dict[str, list[dict[str, Any]]] = {}
    for r in sc.robots:
        keep, task = task_parts(sc, r)
        parts = conjuncts(keep) + conjuncts(task)
        if not parts:
            continue
        word = [sc.workspace.labels(c) for c in tracks[r.id]]
        spans = loop_spans(log, r.id)
        rows = []
        for part in parts:
            verdict, judged, detail = _judge(part, word, spans, sc.horizon, truncated)
            rows.append(
                {
                    "conjunct": str(part),
                    "verdict": verdict,
                    "judged": judged,
                    "loops": len(spans),
                    "detail": detail,
                }
            )
        out[r.id] = rows
    return out
