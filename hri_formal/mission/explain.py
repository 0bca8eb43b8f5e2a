"""What happened and what went wrong in a mission run, as sentences a user reads.

:func:`event_sentence` says what one recorded event means (``"r2 follows the operator's
path through the gap to [4, 9]"``): the one wording of events for the snapshots' captions
(:mod:`hri_formal.viz.mission`), the console's event feed (:mod:`hri_formal.console.view`)
and the report's timeline.

:func:`failure_sentences` takes a ``run.json`` document and its scenario and says, for every
part of the ``result`` that failed, which robot, which conjunct of the specification and at
which step: ``"r2 entered cell [4, 6], blocked by an obstacle, at decision step 31
(simulation step 310), breaking G !(obstacle & !risky)"``. It works from the recorded
traces alone, like :func:`~hri_formal.mission.report.check_log`, so a report can explain a
run written earlier.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from itertools import combinations
from typing import Any

import numpy as np

from hri_formal.core.workspace import OBSTACLE, RISKY, Cell
from hri_formal.ltl.ast import TRUE, And, Finally, Formula, Globally, Prop
from hri_formal.ltl.evaluator import Lasso, holds
from hri_formal.mission.sensing import obstacles_of, touching
from hri_formal.scenario.model import Scenario

__all__ = ["failure_sentences", "event_sentence"]

_MAX_PER_KIND = 3


def _names(robots: Any, default: str) -> str:
    return " and ".join(str(r) for r in robots or ()) or default


def event_sentence(e: Mapping[str, Any]) -> str:
    """Return what a mission event means, as one sentence in the present tense.

    Parameters
    ----------
    e : mapping
        An event of ``run.json`` (``type``, ``robot`` and its details).

    Returns
    -------
    str
        For example ``"r1 reaches goal [4, 5]"``; an event type without its own wording
        reads ``"r1: goal visited"``.

    Examples
    --------
    >>> event_sentence({"type": "wait", "robot": "r2", "others": ["r1"], "conflict": "blocked"})
    'r2 waits for r1 (blocked)'
    >>> event_sentence({"type": "human_plan_release", "robot": "r1", "reason": "blocked",
    ...                 "others": ["r2"]})
    "r1 gives the operator's path up, blocked by r2"
    """
    rid = e.get("robot") or "the team"
    kind = str(e.get("type"))
    if kind == "obstacle_detected":
        return f"{rid} detects an obstacle at {e.get('cell')}"
    if kind == "replan":
        moves = e.get("moves")
        return f"{rid} replans ({e.get('reason', '')})" + (
            f": {moves} moves" if moves is not None else ""
        )
    if kind == "no_plan":
        return f"{rid} finds no plan"
    if kind == "wait":
        return f"{rid} waits for {_names(e.get('others'), 'another robot')} " + (
            f"({e.get('conflict', 'conflict')})"
        )
    if kind == "give_way":
        return f"{rid} gives way to {e.get('to')}, moving aside to {e.get('cell')}"
    if kind == "goal_reached":
        return f"{rid} reaches goal {e.get('goal')}"
    if kind == "goal_visited":
        return f"{rid} passes over goal {e.get('goal')}, assigned to {e.get('assigned_to')}"
    if kind == "human_plan_start":
        return f"{rid} follows the operator's path through the gap to {e.get('goal')}"
    if kind == "human_plan_end":
        return f"{rid} reaches the end of the operator's path"
    if kind == "human_plan_release" and e.get("reason") == "blocked":
        return (
            f"{rid} gives the operator's path up, blocked by {_names(e.get('others'), 'a robot')}"
        )
    if kind == "human_plan_release":
        near = e.get("distance")
        return f"{rid} drops the operator's path near an obstacle" + (
            f" ({near} m)" if near is not None else ""
        )
    if kind == "return_end":
        return f"{rid} stops going back, blocked by {_names(e.get('others'), 'a robot')}"
    if kind == "fault":
        return f"{rid} comes too close to an obstacle: fault, the human plan is released"
    if kind == "reassignment":
        return f"goals re-assigned ({e.get('reason', 'trust changed')})"
    if kind == "assignment_rejected":
        return f"assignment '{e.get('candidate')}' rejected: its obligations fail"
    if kind == "supervisor":
        return f"the supervisor plans {_names(e.get('robots'), 'the robots')} round each other"
    return f"{rid}: {kind.replace('_', ' ')}"


def _decision_cells(doc: Mapping[str, Any], rid: str) -> list[tuple[int, Cell]]:
    per = int(doc["steps_per_move"])
    return [(s, (x, y)) for s, x, y in doc["robots"][rid]["cells"] if s % per == 0]


def _first_failure(body: Formula, labels: Sequence[frozenset[str]]) -> int | None:
    """Return the first position of a stay-at-the-end lasso where ``body`` fails."""
    n = len(labels)
    for i in range(n):
        if not holds(body, Lasso(tuple(labels[i:]), n - 1 - i)):
            return i
    return None


def _conjuncts(f: Formula) -> list[Formula]:
    if isinstance(f, And):
        return [g for a in f.args for g in _conjuncts(a)]
    return [f]


def _more(items: list[str], total: int, what: str) -> list[str]:
    if total > len(items):
        items.append(f"... and {total - len(items)} more {what}")
    return items


def _goal_sentences(doc: Mapping[str, Any], sc: Scenario) -> list[str]:
    missing = {repr(g) for g in doc["result"].get("missing_goals", [])}
    out = []
    for r in sc.robots:
        for g in r.goals:
            if repr(g.to_json()) in missing:
                out.append(f"{r.id} never reached its goal {g.to_json()}")
        for g in r.final_goals:
            if repr(g.to_json()) in missing:
                out.append(f"{r.id} did not end at its final goal {g.to_json()}")
    for g in sc.goals:
        if repr(g.to_json()) in missing:
            out.append(f"no robot reached the team goal {g.to_json()}")
    for g in sc.final_goals:
        if repr(g.to_json()) in missing:
            out.append(f"no robot ended at the team's final goal {g.to_json()}")
    return out


def _spec_sentences(doc: Mapping[str, Any], sc: Scenario) -> list[str]:
    ws = sc.workspace
    out = []
    for r in sc.robots:
        track = _decision_cells(doc, r.id)
        labels = [ws.labels(c) for _, c in track]
        if not labels:
            continue
        for k, (step, cell) in enumerate(track):
            if OBSTACLE in labels[k] and RISKY not in labels[k]:
                out.append(
                    f"{r.id} entered cell {list(cell)}, blocked by an obstacle, at decision "
                    f"step {k} (simulation step {step}), breaking G !(obstacle & !risky)"
                )
                break
        rows = doc["result"].get("tasks", {}).get(r.id)  # run.json's judgement, if any
        own = _conjuncts(r.spec)
        for part in own + _conjuncts(sc.spec):
            if part == TRUE:
                continue
            whose = "its task" if part in own else "the scenario's spec"
            detail = ""
            if rows is not None:
                row = next((x for x in rows if x["conjunct"] == str(part)), None)
                if row is None or row["verdict"] != "violated":
                    continue
                detail = row["detail"]
            elif holds(part, Lasso(tuple(labels), len(labels) - 1)):
                continue
            if isinstance(part, Globally) and part.arg.is_propositional():
                at = _first_failure(part.arg, labels)
                if at is not None:
                    step, cell = track[at]
                    out.append(
                        f"{r.id} breaks the conjunct {part} of {whose} at decision "
                        f"step {at} (simulation step {step}, cell {list(cell)})"
                    )
                    continue
            if isinstance(part, Finally) and isinstance(part.arg, Prop):
                out.append(
                    f"{r.id} breaks the conjunct {part} of {whose}: "
                    f"{part.arg} never holds on its run"
                )
                continue
            out.append(f"{r.id} breaks the conjunct {part} of {whose}: {detail}".rstrip(": "))
    return out


def _collision_sentences(doc: Mapping[str, Any], sc: Scenario) -> list[str]:
    ids = [r.id for r in sc.robots]
    tracks = {rid: _decision_cells(doc, rid) for rid in ids}
    n = min((len(t) for t in tracks.values()), default=0)
    vertex: list[str] = []
    swaps: list[str] = []
    n_vertex = n_swaps = 0
    for k in range(n):
        for a, b in combinations(ids, 2):
            (sa, ca), (_, cb) = tracks[a][k], tracks[b][k]
            if ca == cb:
                n_vertex += 1
                if len(vertex) < _MAX_PER_KIND:
                    vertex.append(
                        f"{a} and {b} were both in cell {list(ca)} at decision step {k} "
                        f"(simulation step {sa})"
                    )
            if k + 1 < n:
                na, nb = tracks[a][k + 1][1], tracks[b][k + 1][1]
                if ca != na and na == cb and nb == ca:
                    n_swaps += 1
                    if len(swaps) < _MAX_PER_KIND:
                        swaps.append(
                            f"{a} and {b} swapped cells {list(ca)} and {list(cb)} between "
                            f"decision steps {k} and {k + 1}"
                        )
    out = _more(vertex, n_vertex, "shared cells") + _more(swaps, n_swaps, "swaps")
    sep = sc.protocol.min_separation
    traj = {rid: np.array(doc["robots"][rid]["trajectory"], dtype=float) for rid in ids}
    for a, b in combinations(ids, 2):
        m = min(len(traj[a]), len(traj[b]))
        if m == 0:
            continue
        d = np.linalg.norm(traj[a][:m, 1:3] - traj[b][:m, 1:3], axis=1)
        close = np.flatnonzero(d < sep - 1e-9)
        if len(close):
            i = int(close[0])
            out.append(
                f"{a} and {b} came within {d[i]:.2f} m of each other (the minimum separation "
                f"is {sep} m) at simulation step {i}"
                + (f", and at {len(close) - 1} more steps" if len(close) > 1 else "")
            )
    return out


def _contact_sentences(doc: Mapping[str, Any], sc: Scenario) -> list[str]:
    truth = obstacles_of(sc.workspace)
    out = []
    for r in sc.robots:
        traj = np.array(doc["robots"][r.id]["trajectory"], dtype=float)
        if not len(traj):
            continue
        hit = np.flatnonzero(touching(truth, traj[:, 1], traj[:, 2]))
        if len(hit):
            i = int(hit[0])
            out.append(
                f"{r.id} touched an obstacle at ({traj[i, 1]:.2f}, {traj[i, 2]:.2f}) m at "
                f"simulation step {i}"
                + (f", and at {len(hit) - 1} more steps" if len(hit) > 1 else "")
            )
    return out


def failure_sentences(doc: Mapping[str, Any], scenario: Scenario) -> list[str]:
    """Return one sentence per failed part of a run's ``result`` (empty when it passed).

    Parameters
    ----------
    doc : mapping
        A ``run.json`` document (its ``robots`` traces, ``steps_per_move`` and ``result``).
    scenario : Scenario
        The scenario that was run.

    Returns
    -------
    list of str
        Missing goals (which robot, which goal), specification conjuncts broken (which
        robot, which conjunct, the first decision step where it fails), robots that shared
        a cell, swapped cells or came too close (which robots, at which step), and contacts
        with obstacles (which robot, where, at which step).
    """
    result = doc["result"]
    if result.get("spec_satisfied"):
        return []
    out = _goal_sentences(doc, scenario) + _spec_sentences(doc, scenario)
    if result.get("collisions"):
        out += _collision_sentences(doc, scenario)
    if result.get("obstacle_contacts"):
        out += _contact_sentences(doc, scenario)
    if not out:
        out.append(f"the independent check failed: {result.get('violations') or result}")
    return out
