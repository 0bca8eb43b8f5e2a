"""The ``verify.json`` document and the text table of a verification."""

from __future__ import annotations

from typing import Any

from hri_formal.contracts.decomposition import Obligation, Verification
from hri_formal.contracts.result import CheckResult, lasso_json

__all__ = [
    "obligation_json",
    "verification_json",
    "verification_table",
    "contracts_text",
    "trace_text",
]


def obligation_json(o: Obligation) -> dict[str, Any]:
    """Return one obligation as JSON.

    Keys: ``name``, ``robot`` (None for team obligations), ``kind``, ``formula``,
    ``holds`` (true, false or null = unknown), ``verdict``, ``seconds``,
    ``counterexample`` (``{"loop_start": k, "steps": [{prop: bool}, ...]}`` with every
    proposition of the formula at every step, or null) and ``detail``.
    """
    r = o.result
    return {
        "name": o.name,
        "robot": o.robot,
        "kind": o.kind,
        "formula": o.formula,
        "holds": r.holds,
        "verdict": r.verdict,
        "seconds": round(r.seconds, 4),
        "engine": r.method or None,
        "counterexample": lasso_json(r.counterexample, r.propositions),
        "detail": o.detail,
    }


def verification_json(v: Verification) -> dict[str, Any]:
    """Return the ``verify.json`` document of a verification.

    Keys: ``scenario``, ``all_hold``, ``status`` (``hold``, ``fail`` or ``unknown``),
    ``team_spec``, ``assignment`` (robot id to team goals), ``contracts`` (robot id to
    ``assumptions`` and ``guarantees``), ``obligations`` (see :func:`obligation_json`) and
    ``scenario_data`` (the scenario as read, for ``hri report``).
    """
    dec = v.decomposition
    return {
        "scenario": dec.scenario.name,
        "all_hold": v.all_hold,
        "status": v.status,
        "team_spec": str(dec.team_spec),
        "assignment": {rid: [g.to_json() for g in gs] for rid, gs in dec.assignment.items()},
        "contracts": {
            rid: {
                "assumptions": str(rc.contract.assumptions),
                "guarantees": str(rc.contract.guarantees),
            }
            for rid, rc in dec.robots.items()
        },
        "obligations": [obligation_json(o) for o in v.obligations],
        "scenario_data": dict(dec.scenario.raw),
    }


def trace_text(r: CheckResult, indent: str = "    ") -> str:
    """Return a counterexample as text: the true propositions at each step, loop marked."""
    word = r.counterexample
    if word is None:
        return ""
    lines = []
    for k, s in enumerate(word.states):
        mark = "  <- loop starts" if k == word.loop_start else ""
        props = ", ".join(sorted(s)) or "(none)"
        lines.append(f"{indent}step {k}: {props}{mark}")
    lines.append(f"{indent}then back to step {word.loop_start}, for ever")
    return "\n".join(lines)


def contracts_text(v: Verification) -> str:
    """Return the team specification and each robot's contract, one per line."""
    dec = v.decomposition
    lines = [f"team specification: {dec.team_spec}"]
    for rid, rc in dec.robots.items():
        c = rc.contract
        lines.append(f"{rid}: assumes {c.assumptions}; guarantees {c.guarantees}")
    return "\n".join(lines)


def verification_table(v: Verification) -> str:
    """Return the contracts, the obligation table, then each failure and its counterexample.

    The table has one row per obligation: name, robot, verdict, seconds.
    """
    rows = [("obligation", "robot", "verdict", "seconds")]
    for o in v.obligations:
        rows.append((o.name, o.robot or "-", o.result.verdict, f"{o.result.seconds:.3f}"))
    widths = [max(len(r[i]) for r in rows) for i in range(4)]
    lines = [contracts_text(v), ""]
    for i, r in enumerate(rows):
        lines.append(
            f"{r[0]:<{widths[0]}}  {r[1]:<{widths[1]}}  {r[2]:<{widths[2]}}  {r[3]:>{widths[3]}}"
        )
        if i == 0:
            lines.append("  ".join("-" * w for w in widths))
    for o in v.obligations:
        if o.holds is not True:
            lines.append("")
            lines.append(f"{o.result.verdict.upper()}: {o.name}: {o.formula}")
            lines.append(f"  {o.detail}")
            text = trace_text(o.result)
            if text:
                lines.append("  counterexample:")
                lines.append(text)
    status = {
        "hold": "every obligation holds",
        "fail": "some obligation fails",
        "unknown": "some obligation is unknown (time-out)",
    }[v.status]
    lines.append("")
    lines.append(f"{v.decomposition.scenario.name}: {status}")
    return "\n".join(lines)
