"""Verdicts of contract checks: :class:`CheckResult` and its JSON form.

A verdict is three-valued. ``holds`` is True (proved), False (refuted, usually with a
counterexample) or None (unknown: the model checker ran out of time or resources). An
unknown verdict is never reported as holding: using it as a truth value raises
:class:`~hri_formal.errors.CheckTimeout`.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

from hri_formal.errors import CheckTimeout
from hri_formal.ltl.evaluator import Lasso

__all__ = ["CheckResult", "combine", "lasso_json", "lasso_table"]


@dataclass(frozen=True)
class CheckResult:
    """The verdict of one check (validity, satisfiability, refinement, an obligation).

    Attributes
    ----------
    question : str
        What was asked, e.g. ``"valid: G a -> F a"``.
    holds : bool or None
        True when the property was proved, False when refuted, None when unknown.
    seconds : float
        Wall time of the check (for a batch sharing one model-checker call: the call's
        time split evenly).
    propositions : tuple of str
        The propositions of the formula checked, sorted; the columns of the traces.
    counterexample : Lasso, optional
        When ``holds`` is False and a trace refutes the property (a validity check): an
        ultimately periodic word violating it, re-checked with the independent evaluator.
    witness : Lasso, optional
        When a satisfiability check holds: a word satisfying the formula, re-checked.
    message : str
        Why the verdict is unknown, or a note on how it was reached.
    parts : tuple of CheckResult
        Sub-checks of a composite check (e.g. the two implications of a refinement).
    method : str
        The engine that decided a single check: ``"bmc"`` (a trace found by bounded model
        checking; never a proof that something holds for all words), ``"bdd"`` (the
        complete check) or ``"subsumption"`` (an implication whose consequent is one of
        the antecedent's conjuncts); the engines of its parts joined by ``+`` for a query
        checked part by part; empty for composite verdicts.
    """

    question: str
    holds: bool | None
    seconds: float = 0.0
    propositions: tuple[str, ...] = ()
    counterexample: Lasso | None = None
    witness: Lasso | None = None
    message: str = ""
    parts: tuple[CheckResult, ...] = field(default=())
    method: str = ""

    @property
    def unknown(self) -> bool:
        """True when the verdict is unknown (time-out or resource limit)."""
        return self.holds is None

    @property
    def verdict(self) -> str:
        """``"holds"``, ``"fails"`` or ``"unknown"``."""
        if self.holds is None:
            return "unknown"
        return "holds" if self.holds else "fails"

    def __bool__(self) -> bool:
        if self.holds is None:
            raise CheckTimeout(
                f"the verdict of '{self.question}' is unknown ({self.message or 'no answer'}); "
                "an unknown verdict has no truth value"
            )
        return self.holds

    def trace(self) -> list[dict[str, bool]] | None:
        """Return the counterexample (or else the witness) as one row per step.

        Each row maps every proposition of the formula to its value at that step; the loop
        starts at ``(counterexample or witness).loop_start``.
        """
        word = self.counterexample if self.counterexample is not None else self.witness
        if word is None:
            return None
        return lasso_table(word, self.propositions)


def lasso_table(word: Lasso, propositions: Iterable[str]) -> list[dict[str, bool]]:
    """Return the rows of a lasso: every proposition at every step.

    Parameters
    ----------
    word : Lasso
    propositions : iterable of str
        The columns (propositions absent from a step are false there).
    """
    props = sorted(set(propositions))
    return [{p: p in s for p in props} for s in word.states]


def lasso_json(word: Lasso | None, propositions: Iterable[str]) -> dict[str, Any] | None:
    """Return a lasso as JSON: ``{"loop_start": k, "steps": [{prop: bool, ...}, ...]}``.

    After the last step the word continues at step ``loop_start`` and repeats for ever.
    """
    if word is None:
        return None
    return {"loop_start": word.loop_start, "steps": lasso_table(word, propositions)}


def combine(question: str, parts: Sequence[CheckResult]) -> CheckResult:
    """Return the conjunction of several verdicts.

    False when one part is False (its counterexample and engine are kept), else None when
    one part is unknown, else True. The seconds add up; the engine of a verdict that is not
    False is those of its parts (``"bdd"``, or ``"bdd+bmc"`` when they differ).
    """
    seconds = sum(p.seconds for p in parts)
    props = tuple(sorted({q for p in parts for q in p.propositions}))
    for p in parts:
        if p.holds is False:
            return CheckResult(
                question,
                False,
                seconds,
                p.propositions,
                p.counterexample,
                None,
                f"fails: {p.question}" + (f" ({p.message})" if p.message else ""),
                tuple(parts),
                p.method,
            )
    method = "+".join(sorted({p.method for p in parts if p.method}))
    unknown = [p for p in parts if p.holds is None]
    if unknown:
        msg = "; ".join(f"{p.question}: {p.message}" for p in unknown)
        return CheckResult(question, None, seconds, props, None, None, msg, tuple(parts), method)
    return CheckResult(question, True, seconds, props, None, None, "", tuple(parts), method)
