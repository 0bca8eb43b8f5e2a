"""Contracts over LTL: the assertion theory of LTL formulas decided by NuSMV.

Examples
--------
>>> from hri_formal.contracts import Contract
>>> c1 = Contract("G !region5_other", "F region4 & G !region5")
>>> c2 = Contract("G !region5_other & G !x0y0", "F region4")
>>> bool(c1 <= c2)
True
>>> r = c2 <= c1
>>> r.holds, r.counterexample is not None
(False, True)
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from hri_formal.checker import nusmv
from hri_formal.contracts import ltl_backend
from hri_formal.contracts.algebra import AGContract, AssertionTheory, Question
from hri_formal.contracts.result import CheckResult
from hri_formal.ltl.ast import FALSE, TRUE, Const, Formula, Implies, Not, conj, disj
from hri_formal.ltl.parser import parse

__all__ = ["LtlTheory", "LTL", "Contract"]


class LtlTheory(AssertionTheory[Formula]):
    """LTL formulas (:mod:`hri_formal.ltl.ast`) with NuSMV validity and satisfiability.

    The connectives simplify only syntactically (``true``/``false`` operands, ``!!a``,
    flattening, and ``a -> (a -> b)`` kept as ``a -> b`` so saturation is idempotent).
    """

    @property
    def top(self) -> Formula:
        """``true``."""
        return TRUE

    def coerce(self, value: Any) -> Formula:
        """Return ``value`` as a formula: a Formula, LTL text (parsed) or a bool.

        Raises
        ------
        SpecSyntaxError
            For text that does not parse.
        TypeError
            For any other type.
        """
        if isinstance(value, Formula):
            return value
        if isinstance(value, bool):
            return TRUE if value else FALSE
        if isinstance(value, str):
            return parse(value)
        raise TypeError(f"an LTL assertion is a Formula or LTL text, got {type(value).__name__}")

    def conj(self, parts: Sequence[Formula]) -> Formula:
        """Return the flattened conjunction."""
        return conj(parts)

    def disj(self, parts: Sequence[Formula]) -> Formula:
        """Return the flattened disjunction."""
        return disj(parts)

    def neg(self, a: Formula) -> Formula:
        """Return ``!a`` (``!!b`` becomes ``b``, constants flip)."""
        if isinstance(a, Not):
            return a.arg
        if isinstance(a, Const):
            return FALSE if a.value else TRUE
        return Not(a)

    def implies(self, a: Formula, b: Formula) -> Formula:
        """Return ``a -> b``, simplified for constants and repeated antecedents."""
        if a == TRUE:
            return b
        if a == FALSE or b == TRUE:
            return TRUE
        if isinstance(b, Implies) and b.left == a:
            return b
        return Implies(a, b)

    def decide(
        self, questions: Sequence[Question[Formula]], timeout: float | None = nusmv.DEFAULT_TIMEOUT
    ) -> list[CheckResult]:
        """Answer the questions with one NuSMV call, see :func:`ltl_backend.check`."""
        queries = [ltl_backend.Query(q.assertion, q.kind, q.text) for q in questions]
        return ltl_backend.check(queries, timeout)


#: The LTL theory instance shared by every :class:`Contract`.
LTL = LtlTheory()


class Contract(AGContract[Formula]):
    """An assume-guarantee contract over LTL formulas.

    Parameters
    ----------
    assumptions : Formula or str
        :math:`A`, as a formula or LTL text (see :func:`hri_formal.ltl.parse`).
    guarantees : Formula or str
        :math:`G`.

    See Also
    --------
    hri_formal.contracts.algebra : the operations and their definitions.

    Examples
    --------
    >>> c = Contract("G !b", "F a")
    >>> str(c.saturated)
    'G !b -> F a'
    >>> str((c * Contract("true", "G !b")).guarantees)
    '(G !b -> F a) & G !b'
    """

    theory = LTL
