"""The assume-guarantee contract algebra, written once over an abstract assertion type.

A contract :math:`C = (A, G)` states what a component guarantees (:math:`G`) provided its
environment satisfies the assumptions (:math:`A`). Its *saturated* guarantee is
:math:`G' = A \\rightarrow G`; contracts with the same assumptions and equivalent
saturated guarantees have the same implementations. Every operation below works on
saturated guarantees (Benveniste et al., *Contracts for System Design*, 2018, sec. 4):

.. math::

    C_1 \\otimes C_2 &= \\big((A_1 \\wedge A_2) \\vee \\neg(G_1' \\wedge G_2'),\\;
        G_1' \\wedge G_2'\\big)                                   & \\text{composition} \\\\
    C_1 \\wedge C_2 &= (A_1 \\vee A_2,\\; G_1' \\wedge G_2')   & \\text{conjunction (meet)} \\\\
    C_1 \\bullet C_2 &= (A_1 \\wedge A_2,\\; G_1' \\wedge G_2') & \\text{merge of viewpoints} \\\\
    C / C_2 &= \\big(A \\wedge G_2',\\; (A_2 \\wedge G') \\vee \\neg(A \\wedge G_2')\\big)
                                                              & \\text{quotient}

and the relations, each reduced to validity or satisfiability of assertions:

- refinement :math:`C_1 \\preceq C_2` iff :math:`A_2 \\rightarrow A_1` and
  :math:`G_1' \\rightarrow G_2'` are valid (:math:`C_1` can replace :math:`C_2`);
- consistency: :math:`A \\wedge G'` is satisfiable (some behaviour meets the assumptions
  and the promise);
- compatibility: :math:`A` is satisfiable (some environment meets the assumptions).

The quotient is the largest contract :math:`C_q` with :math:`C_2 \\otimes C_q \\preceq C`
(Incer et al., *The quotient in preorder theories*, 2020).

The assertion language plugs in below through :class:`AssertionTheory`: Boolean
connectives and a decision procedure for validity and satisfiability. A concrete contract
class sets the class attribute ``theory``; :class:`hri_formal.contracts.Contract` is the
one over LTL, decided by NuSMV.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, Generic, Literal, TypeVar

from hri_formal.contracts.result import CheckResult, combine

__all__ = [
    "AssertionTheory",
    "Question",
    "AGContract",
    "compose",
    "conjoin",
    "merge",
    "quotient",
    "refines",
    "equivalent",
    "is_consistent",
    "is_compatible",
    "DEFAULT_CHECK_TIMEOUT",
]

T = TypeVar("T")
C = TypeVar("C", bound="AGContract[Any]")

#: Time limit of one decision-procedure call made by an operator (``<=``), seconds.
DEFAULT_CHECK_TIMEOUT = 60.0


@dataclass(frozen=True)
class Question(Generic[T]):
    """A question for a decision procedure: is ``assertion`` valid (or satisfiable).

    Attributes
    ----------
    kind : {"validity", "satisfiability"}
    assertion : T
    text : str
        How the verdict names the question.
    """

    kind: Literal["validity", "satisfiability"]
    assertion: T
    text: str


class AssertionTheory(ABC, Generic[T]):
    """An assertion language with a decision procedure (the layer under the algebra)."""

    @property
    @abstractmethod
    def top(self) -> T:
        """The assertion that always holds."""

    @abstractmethod
    def coerce(self, value: Any) -> T:
        """Return ``value`` as an assertion (e.g. parse text); raise for anything else."""

    @abstractmethod
    def conj(self, parts: Sequence[T]) -> T:
        """Return the conjunction of ``parts``."""

    @abstractmethod
    def disj(self, parts: Sequence[T]) -> T:
        """Return the disjunction of ``parts``."""

    @abstractmethod
    def neg(self, a: T) -> T:
        """Return the negation of ``a``."""

    def implies(self, a: T, b: T) -> T:
        """Return ``a -> b`` (default: ``!a | b``)."""
        return self.disj([self.neg(a), b])

    @abstractmethod
    def decide(self, questions: Sequence[Question[T]], timeout: float | None) -> list[CheckResult]:
        """Answer every question, in order (a batch may share one solver call)."""

    def show(self, a: T) -> str:
        """Return the text of an assertion, for messages."""
        return str(a)


@dataclass(frozen=True, eq=False, init=False)
class AGContract(Generic[T]):
    """An assume-guarantee contract over the assertions of ``theory``.

    Subclasses set the class attribute ``theory``. Construction coerces both arguments
    through the theory (e.g. LTL text is parsed).

    Parameters
    ----------
    assumptions : T
        What the environment must satisfy, :math:`A`.
    guarantees : T
        What the component promises when :math:`A` holds, :math:`G` (kept as given; the
        operations use :attr:`saturated`, :math:`A \\rightarrow G`).

    Notes
    -----
    ``==`` compares the assumptions and saturated guarantees syntactically; use
    :func:`equivalent` for the semantic comparison (mutual refinement).
    """

    theory: ClassVar[AssertionTheory[Any]]
    assumptions: T
    guarantees: T

    def __init__(self, assumptions: Any, guarantees: Any):
        th = type(self).theory
        object.__setattr__(self, "assumptions", th.coerce(assumptions))
        object.__setattr__(self, "guarantees", th.coerce(guarantees))

    @property
    def saturated(self) -> T:
        """The saturated guarantee :math:`G' = A \\rightarrow G`."""
        return type(self).theory.implies(self.assumptions, self.guarantees)

    def saturate(self: C) -> C:
        """Return the contract ``(A, A -> G)``, which has the same implementations."""
        return type(self)(self.assumptions, self.saturated)

    # -- structural identity -------------------------------------------------------------
    def __eq__(self, other: object) -> bool:
        if not isinstance(other, AGContract) or type(other).theory is not type(self).theory:
            return NotImplemented
        return (self.assumptions, self.saturated) == (other.assumptions, other.saturated)

    def __hash__(self) -> int:
        return hash((type(self).__name__, self.assumptions, self.saturated))

    def __repr__(self) -> str:
        th = type(self).theory
        return (
            f"{type(self).__name__}(assumptions={th.show(self.assumptions)!r}, "
            f"guarantees={th.show(self.guarantees)!r})"
        )

    # -- operators ---------------------------------------------------------------------
    def __mul__(self: C, other: object) -> C:
        if not isinstance(other, type(self)):
            return NotImplemented
        return compose(self, other)

    def __and__(self: C, other: object) -> C:
        if not isinstance(other, type(self)):
            return NotImplemented
        return conjoin(self, other)

    def __truediv__(self: C, other: object) -> C:
        if not isinstance(other, type(self)):
            return NotImplemented
        return quotient(self, other)

    def __le__(self, other: object) -> CheckResult:
        if not isinstance(other, type(self)):
            return NotImplemented
        return refines(self, other)

    def __ge__(self, other: object) -> CheckResult:
        if not isinstance(other, type(self)):
            return NotImplemented
        return refines(other, self)

    # -- methods, for readers who prefer names ----------------------------------------
    def compose(self: C, other: C) -> C:
        """Return ``self * other``, see :func:`compose`."""
        return compose(self, other)

    def merge(self: C, other: C) -> C:
        """Return the merge of two viewpoints, see :func:`merge`."""
        return merge(self, other)

    def quotient(self: C, other: C) -> C:
        """Return ``self / other``, see :func:`quotient`."""
        return quotient(self, other)

    def refines(
        self, other: AGContract[T], timeout: float | None = DEFAULT_CHECK_TIMEOUT
    ) -> CheckResult:
        """Return whether ``self`` refines ``other``, see :func:`refines`."""
        return refines(self, other, timeout)

    def is_consistent(self, timeout: float | None = DEFAULT_CHECK_TIMEOUT) -> CheckResult:
        """Return whether ``A & G'`` is satisfiable, see :func:`is_consistent`."""
        return is_consistent(self, timeout)

    def is_compatible(self, timeout: float | None = DEFAULT_CHECK_TIMEOUT) -> CheckResult:
        """Return whether ``A`` is satisfiable, see :func:`is_compatible`."""
        return is_compatible(self, timeout)


def _same_theory(*contracts: AGContract[Any]) -> AssertionTheory[Any]:
    kinds = {type(c) for c in contracts}
    if len(kinds) != 1:
        names = ", ".join(sorted(k.__name__ for k in kinds))
        raise TypeError(f"contracts over different assertion theories cannot be combined: {names}")
    return type(contracts[0]).theory


def compose(c1: C, c2: C) -> C:
    """Return the composition :math:`C_1 \\otimes C_2` of two contracts.

    .. math::

        A = (A_1 \\wedge A_2) \\vee \\neg(G_1' \\wedge G_2'), \\qquad G = G_1' \\wedge G_2'

    The composite promises both saturated guarantees; its environment must meet both
    assumptions unless the components' own guarantees already fail.

    Parameters
    ----------
    c1, c2 : AGContract
        Contracts over the same theory.

    Returns
    -------
    AGContract
        Of the type of ``c1``.
    """
    th = _same_theory(c1, c2)
    g = th.conj([c1.saturated, c2.saturated])
    a = th.disj([th.conj([c1.assumptions, c2.assumptions]), th.neg(g)])
    return type(c1)(a, g)


def conjoin(c1: C, c2: C) -> C:
    """Return the conjunction (greatest lower bound) :math:`C_1 \\wedge C_2`.

    .. math::

        A = A_1 \\vee A_2, \\qquad G = G_1' \\wedge G_2'

    A component meeting the conjunction implements both contracts.
    """
    th = _same_theory(c1, c2)
    return type(c1)(
        th.disj([c1.assumptions, c2.assumptions]), th.conj([c1.saturated, c2.saturated])
    )


def merge(c1: C, c2: C) -> C:
    """Return the merge of two viewpoints on one component.

    .. math::

        A = A_1 \\wedge A_2, \\qquad G = G_1' \\wedge G_2'

    Both viewpoints' assumptions are required of the environment and both saturated
    guarantees are promised (unlike :func:`conjoin`, which asks only one assumption).
    """
    th = _same_theory(c1, c2)
    return type(c1)(
        th.conj([c1.assumptions, c2.assumptions]), th.conj([c1.saturated, c2.saturated])
    )


def quotient(c: C, c2: C) -> C:
    """Return the quotient :math:`C / C_2`: what is left to implement beside :math:`C_2`.

    .. math::

        A_q = A \\wedge G_2', \\qquad G_q = (A_2 \\wedge G') \\vee \\neg(A \\wedge G_2')

    It satisfies :math:`C_2 \\otimes (C / C_2) \\preceq C`, and is the largest contract that
    does (Incer et al. 2020).
    """
    th = _same_theory(c, c2)
    aq = th.conj([c.assumptions, c2.saturated])
    gq = th.disj([th.conj([c2.assumptions, c.saturated]), th.neg(aq)])
    return type(c)(aq, gq)


def _refinement_questions(
    c1: AGContract[Any], c2: AGContract[Any], tag: str
) -> list[Question[Any]]:
    th = _same_theory(c1, c2)
    return [
        Question(
            "validity", th.implies(c2.assumptions, c1.assumptions), f"{tag}assumptions: A2 -> A1"
        ),
        Question(
            "validity", th.implies(c1.saturated, c2.saturated), f"{tag}guarantees: G1' -> G2'"
        ),
    ]


def refines(
    c1: AGContract[T], c2: AGContract[T], timeout: float | None = DEFAULT_CHECK_TIMEOUT
) -> CheckResult:
    """Decide the refinement :math:`C_1 \\preceq C_2` (also written ``c1 <= c2``).

    Holds iff :math:`A_2 \\rightarrow A_1` and :math:`G_1' \\rightarrow G_2'` are both valid:
    ``c1`` assumes less and promises more. Both implications go to the decision procedure
    in one call.

    Parameters
    ----------
    c1, c2 : AGContract
    timeout : float or None
        Time limit of the call, seconds.

    Returns
    -------
    CheckResult
        ``parts`` has the two implications; a failure carries the counterexample of the
        first implication that fails. Unknown (None) on a time-out.
    """
    th = _same_theory(c1, c2)
    parts = th.decide(_refinement_questions(c1, c2, ""), timeout)
    return combine(f"{c1!r} <= {c2!r}", parts)


def equivalent(
    c1: AGContract[T], c2: AGContract[T], timeout: float | None = DEFAULT_CHECK_TIMEOUT
) -> CheckResult:
    """Decide whether each contract refines the other (four implications, one call)."""
    th = _same_theory(c1, c2)
    qs = _refinement_questions(c1, c2, "c1 <= c2, ") + _refinement_questions(c2, c1, "c2 <= c1, ")
    return combine(f"{c1!r} == {c2!r} (mutual refinement)", th.decide(qs, timeout))


def is_consistent(c: AGContract[T], timeout: float | None = DEFAULT_CHECK_TIMEOUT) -> CheckResult:
    """Decide consistency: :math:`A \\wedge G'` is satisfiable (witness on success)."""
    th = type(c).theory
    a = th.conj([c.assumptions, c.saturated])
    return th.decide([Question("satisfiability", a, f"consistent: A & G' of {c!r}")], timeout)[0]


def is_compatible(c: AGContract[T], timeout: float | None = DEFAULT_CHECK_TIMEOUT) -> CheckResult:
    """Decide compatibility: :math:`A` is satisfiable (witness on success)."""
    th = type(c).theory
    return th.decide(
        [Question("satisfiability", c.assumptions, f"compatible: A of {c!r}")], timeout
    )[0]
