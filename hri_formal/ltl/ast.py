"""Abstract syntax of linear temporal logic (LTL).

Formulas are immutable, hashable values built from :class:`Prop`, :class:`Const` and the
operator nodes below. Python operators build them too: ``a & b``, ``a | b``, ``~a``, and
``a >> b`` for implication.

The text form (``str(formula)``) uses the syntax read by :func:`hri_formal.ltl.parse`:
``!``, ``&``, ``|``, ``->``, ``<->``, ``X``, ``F``, ``G``, ``U``, ``true``, ``false``.

Examples
--------
>>> from hri_formal.ltl import Prop, F, G
>>> phi = F(Prop("goal")) & G(~Prop("obstacle"))
>>> str(phi)
'F goal & G !obstacle'
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field

__all__ = [
    "Formula",
    "Const",
    "Prop",
    "Not",
    "And",
    "Or",
    "Implies",
    "Iff",
    "Next",
    "Finally",
    "Globally",
    "Until",
    "TRUE",
    "FALSE",
    "X",
    "F",
    "G",
    "U",
    "conj",
    "disj",
    "rename",
    "KEYWORDS",
    "IDENTIFIER",
]

#: Words that cannot be proposition names.
KEYWORDS = frozenset({"X", "F", "G", "U", "true", "false", "TRUE", "FALSE"})
#: Pattern of a proposition name.
IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")

# Binding strength used when printing: larger binds tighter.
_PREC = {"iff": 1, "implies": 2, "or": 3, "and": 4, "until": 5, "unary": 6, "atom": 7}


def _set_hash(f: Formula, fields: tuple[object, ...]) -> None:
    """Compute a formula's hash once, from its class and its children's (cached) hashes.

    Formulas are immutable, so the hash never changes; without the cache every hash (and
    so every set or dictionary of subformulas) walked the whole tree again. Pickling
    rebuilds a formula from its fields (``__reduce__``), so the hash is recomputed in the
    receiving process, whose string hashes may differ.
    """
    object.__setattr__(f, "_hash", hash((type(f).__name__, *fields)))


class Formula:
    """Base class of LTL formulas."""

    __slots__ = ()

    # -- construction helpers -------------------------------------------------------------
    def __and__(self, other: Formula) -> Formula:
        return conj([self, other])

    def __or__(self, other: Formula) -> Formula:
        return disj([self, other])

    def __invert__(self) -> Formula:
        return Not(self)

    def __rshift__(self, other: Formula) -> Formula:
        return Implies(self, other)

    # -- structure ------------------------------------------------------------------------
    def children(self) -> tuple[Formula, ...]:
        """Return the direct subformulas."""
        return ()

    def subformulas(self) -> Iterator[Formula]:
        """Yield every subformula, children before parents (post-order), without repeats."""
        seen: set[Formula] = set()
        stack: list[tuple[Formula, bool]] = [(self, False)]
        while stack:
            node, expanded = stack.pop()
            if expanded:
                if node not in seen:
                    seen.add(node)
                    yield node
                continue
            if node in seen:
                continue
            stack.append((node, True))
            for child in reversed(node.children()):
                stack.append((child, False))

    def propositions(self) -> frozenset[str]:
        """Return the names of the propositions that occur in the formula."""
        return frozenset(f.name for f in self.subformulas() if isinstance(f, Prop))

    def is_propositional(self) -> bool:
        """Return True when the formula has no temporal operator."""
        return not any(isinstance(f, (Next, Finally, Globally, Until)) for f in self.subformulas())

    # -- printing -------------------------------------------------------------------------
    def _prec(self) -> int:
        raise NotImplementedError

    def _text(self, smv: bool) -> str:
        raise NotImplementedError

    def _wrap(self, child: Formula, min_prec: int, smv: bool) -> str:
        text = child._text(smv)
        return f"({text})" if child._prec() < min_prec else text

    def __str__(self) -> str:
        return self._text(smv=False)

    def to_smv(self) -> str:
        """Return the formula in NuSMV's LTL syntax (binary operators fully parenthesized)."""
        return self._text(smv=True)


@dataclass(frozen=True, slots=True)
class Const(Formula):
    """The constant ``true`` or ``false``."""

    value: bool
    _hash: int = field(default=0, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        _set_hash(self, (self.value,))

    def __reduce__(self) -> tuple[type, tuple[bool]]:
        return (type(self), (self.value,))

    def _prec(self) -> int:
        return _PREC["atom"]

    def _text(self, smv: bool) -> str:
        if smv:
            return "TRUE" if self.value else "FALSE"
        return "true" if self.value else "false"


TRUE = Const(True)
FALSE = Const(False)


@dataclass(frozen=True, slots=True)
class Prop(Formula):
    """An atomic proposition, e.g. a cell label ``x3y4`` or a region ``goal_a``."""

    name: str
    _hash: int = field(default=0, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not IDENTIFIER.fullmatch(self.name) or self.name in KEYWORDS:
            raise ValueError(f"invalid proposition name {self.name!r}")
        _set_hash(self, (self.name,))

    def __reduce__(self) -> tuple[type, tuple[str]]:
        return (type(self), (self.name,))

    def _prec(self) -> int:
        return _PREC["atom"]

    def _text(self, smv: bool) -> str:
        return self.name


@dataclass(frozen=True, slots=True)
class _Unary(Formula):
    arg: Formula
    _hash: int = field(default=0, init=False, repr=False, compare=False)
    _symbol = "?"

    def __post_init__(self) -> None:
        _set_hash(self, (self.arg,))

    def __reduce__(self) -> tuple[type, tuple[Formula]]:
        return (type(self), (self.arg,))

    def children(self) -> tuple[Formula, ...]:
        return (self.arg,)

    def _prec(self) -> int:
        return _PREC["unary"]

    def _text(self, smv: bool) -> str:
        if smv:
            inner = self.arg._text(smv)
            if self.arg._prec() < _PREC["atom"] and not inner.startswith("("):
                inner = f"({inner})"
            return f"{self._symbol}{inner}" if self._symbol == "!" else f"{self._symbol} {inner}"
        inner = self._wrap(self.arg, _PREC["unary"], smv)
        return f"{self._symbol}{inner}" if self._symbol == "!" else f"{self._symbol} {inner}"


@dataclass(frozen=True, slots=True)
class Not(_Unary):
    """Negation ``!a``."""

    _symbol = "!"


@dataclass(frozen=True, slots=True)
class Next(_Unary):
    """Next ``X a``: ``a`` holds at the next step."""

    _symbol = "X"


@dataclass(frozen=True, slots=True)
class Finally(_Unary):
    """Eventually ``F a``: ``a`` holds at some step from now on."""

    _symbol = "F"


@dataclass(frozen=True, slots=True)
class Globally(_Unary):
    """Always ``G a``: ``a`` holds at every step from now on."""

    _symbol = "G"


@dataclass(frozen=True, slots=True)
class _NAry(Formula):
    args: tuple[Formula, ...]
    _hash: int = field(default=0, init=False, repr=False, compare=False)
    _symbol = "?"
    _kind = "?"

    def __post_init__(self) -> None:
        if len(self.args) < 2:
            raise ValueError(f"{type(self).__name__} needs at least two operands")
        _set_hash(self, self.args)

    def __reduce__(self) -> tuple[type, tuple[tuple[Formula, ...]]]:
        return (type(self), (self.args,))

    def children(self) -> tuple[Formula, ...]:
        return self.args

    def _prec(self) -> int:
        return _PREC[self._kind]

    def _text(self, smv: bool) -> str:
        if smv:
            return "(" + f" {self._symbol} ".join(a._text(smv) for a in self.args) + ")"
        return f" {self._symbol} ".join(self._wrap(a, self._prec() + 1, smv) for a in self.args)


@dataclass(frozen=True, slots=True)
class And(_NAry):
    """Conjunction ``a & b & ...``."""

    _symbol = "&"
    _kind = "and"


@dataclass(frozen=True, slots=True)
class Or(_NAry):
    """Disjunction ``a | b | ...``."""

    _symbol = "|"
    _kind = "or"


@dataclass(frozen=True, slots=True)
class _Binary(Formula):
    left: Formula
    right: Formula
    _hash: int = field(default=0, init=False, repr=False, compare=False)
    _symbol = "?"
    _kind = "?"
    _right_assoc = True

    def __post_init__(self) -> None:
        _set_hash(self, (self.left, self.right))

    def __reduce__(self) -> tuple[type, tuple[Formula, Formula]]:
        return (type(self), (self.left, self.right))

    def children(self) -> tuple[Formula, ...]:
        return (self.left, self.right)

    def _prec(self) -> int:
        return _PREC[self._kind]

    def _text(self, smv: bool) -> str:
        if smv:
            return f"({self.left._text(smv)} {self._symbol} {self.right._text(smv)})"
        p = self._prec()
        left = self._wrap(self.left, p + 1 if self._right_assoc else p, smv)
        right = self._wrap(self.right, p if self._right_assoc else p + 1, smv)
        return f"{left} {self._symbol} {right}"


@dataclass(frozen=True, slots=True)
class Implies(_Binary):
    """Implication ``a -> b`` (right associative)."""

    _symbol = "->"
    _kind = "implies"


@dataclass(frozen=True, slots=True)
class Iff(_Binary):
    """Equivalence ``a <-> b``."""

    _symbol = "<->"
    _kind = "iff"
    _right_assoc = False


@dataclass(frozen=True, slots=True)
class Until(_Binary):
    """Strong until ``a U b``: ``b`` holds at some step and ``a`` at every step before it."""

    _symbol = "U"
    _kind = "until"


def _cached_hash(f: Formula) -> int:
    return f._hash  # type: ignore[attr-defined]


for _cls in (Const, Prop, Not, Next, Finally, Globally, And, Or, Implies, Iff, Until):
    _cls.__hash__ = _cached_hash  # type: ignore[assignment,method-assign]


def X(a: Formula) -> Formula:  # noqa: N802 - LTL operator name
    """Return ``X a``."""
    return Next(a)


def F(a: Formula) -> Formula:  # noqa: N802
    """Return ``F a``."""
    return Finally(a)


def G(a: Formula) -> Formula:  # noqa: N802
    """Return ``G a``."""
    return Globally(a)


def U(a: Formula, b: Formula) -> Formula:  # noqa: N802
    """Return ``a U b``."""
    return Until(a, b)


def conj(parts: Iterable[Formula]) -> Formula:
    """Return the conjunction of ``parts``, flattened; ``true`` when empty.

    Nested conjunctions are flattened, ``true`` operands dropped and repeats removed (order
    kept); a ``false`` operand makes the whole ``false``.
    """
    flat: list[Formula] = []
    for p in parts:
        items = p.args if isinstance(p, And) else (p,)
        for q in items:
            if q == FALSE:
                return FALSE
            if q != TRUE and q not in flat:
                flat.append(q)
    if not flat:
        return TRUE
    return flat[0] if len(flat) == 1 else And(tuple(flat))


def disj(parts: Iterable[Formula]) -> Formula:
    """Return the disjunction of ``parts``, flattened; ``false`` when empty."""
    flat: list[Formula] = []
    for p in parts:
        items = p.args if isinstance(p, Or) else (p,)
        for q in items:
            if q == TRUE:
                return TRUE
            if q != FALSE and q not in flat:
                flat.append(q)
    if not flat:
        return FALSE
    return flat[0] if len(flat) == 1 else Or(tuple(flat))


def rename(formula: Formula, mapping: Mapping[str, str]) -> Formula:
    """Return ``formula`` with its propositions renamed by ``mapping`` (others kept).

    Examples
    --------
    >>> str(rename(F(Prop("goal")) & Prop("home"), {"goal": "r1_goal"}))
    'F r1_goal & home'
    """
    if all(mapping.get(p, p) == p for p in formula.propositions()):
        return formula  # nothing to rename
    memo: dict[Formula, Formula] = {}
    for f in formula.subformulas():  # children first
        out: Formula
        if isinstance(f, Prop):
            out = Prop(mapping.get(f.name, f.name))
        elif isinstance(f, Const):
            out = f
        elif isinstance(f, _Unary):
            out = type(f)(memo[f.arg])
        elif isinstance(f, _NAry):
            out = type(f)(tuple(memo[a] for a in f.args))
        elif isinstance(f, _Binary):
            out = type(f)(memo[f.left], memo[f.right])
        else:  # pragma: no cover - every node type is handled above
            raise TypeError(f"unknown formula node {type(f).__name__}")
        memo[f] = out
    return memo[formula]
