"""Parser of LTL text into :mod:`hri_formal.ltl.ast` formulas.

Grammar, from the loosest to the tightest binding::

    iff     := implies ( '<->' implies )*          left associative
    implies := or ( '->' implies )?                right associative
    or      := and ( '|' and )*
    and     := until ( '&' until )*
    until   := unary ( 'U' until )?                right associative
    unary   := ( '!' | 'X' | 'F' | 'G' ) unary | atom
    atom    := 'true' | 'false' | PROPOSITION | '(' iff ')'

``TRUE``/``FALSE``, ``&&``, ``||`` and ``~`` are accepted as synonyms. A syntax error raises
:class:`~hri_formal.errors.SpecSyntaxError` with the line, the column, a caret under the
fault and what was expected there.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from hri_formal.errors import SpecSyntaxError
from hri_formal.ltl.ast import (
    FALSE,
    TRUE,
    And,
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

__all__ = ["parse"]

_TOKEN = re.compile(
    r"(?P<ws>\s+)|(?P<op><->|->|&&|\|\||[!~&|()])|(?P<word>[A-Za-z_][A-Za-z0-9_]*)"
)
_SYNONYM = {"&&": "&", "||": "|", "~": "!", "TRUE": "true", "FALSE": "false"}
_START = "a proposition, 'true', 'false', '(', '!', 'X', 'F' or 'G'"


@dataclass(frozen=True)
class _Tok:
    kind: str  # "op", "word" or "end"
    text: str
    pos: int


def _tokenize(text: str) -> list[_Tok]:
    tokens: list[_Tok] = []
    pos = 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None:
            raise SpecSyntaxError(f"unexpected character {text[pos]!r}", text, pos)
        if m.lastgroup != "ws":
            value = _SYNONYM.get(m.group(), m.group())
            tokens.append(_Tok(m.lastgroup or "", value, pos))
        pos = m.end()
    tokens.append(_Tok("end", "", len(text)))
    return tokens


class _Parser:
    def __init__(self, text: str):
        self.text = text
        self.tokens = _tokenize(text)
        self.i = 0

    # -- helpers --------------------------------------------------------------------------
    @property
    def tok(self) -> _Tok:
        return self.tokens[self.i]

    def at(self, text: str) -> bool:
        return self.tok.kind in ("op", "word") and self.tok.text == text

    def advance(self) -> _Tok:
        tok = self.tok
        self.i += 1
        return tok

    def fail(self, expected: str) -> SpecSyntaxError:
        found = "end of input" if self.tok.kind == "end" else repr(self.tok.text)
        return SpecSyntaxError(f"expected {expected}, found {found}", self.text, self.tok.pos)

    # -- grammar --------------------------------------------------------------------------
    def parse(self) -> Formula:
        if self.tok.kind == "end":
            raise SpecSyntaxError(f"empty formula: expected {_START}", self.text, 0)
        formula = self.iff()
        if self.tok.kind != "end":
            if self.at(")"):
                raise SpecSyntaxError("unmatched ')'", self.text, self.tok.pos)
            raise self.fail("an operator ('&', '|', '->', '<->', 'U') or end of input")
        return formula

    def iff(self) -> Formula:
        left = self.implies()
        while self.at("<->"):
            self.advance()
            left = Iff(left, self.implies())
        return left

    def implies(self) -> Formula:
        left = self.or_()
        if self.at("->"):
            self.advance()
            return Implies(left, self.implies())
        return left

    def or_(self) -> Formula:
        parts = [self.and_()]
        while self.at("|"):
            self.advance()
            parts.append(self.and_())
        return _flat(Or, parts)

    def and_(self) -> Formula:
        parts = [self.until()]
        while self.at("&"):
            self.advance()
            parts.append(self.until())
        return _flat(And, parts)

    def until(self) -> Formula:
        left = self.unary()
        if self.at("U"):
            self.advance()
            return Until(left, self.until())
        return left

    def unary(self) -> Formula:
        ops = {"!": Not, "X": Next, "F": Finally, "G": Globally}
        if self.tok.kind in ("op", "word") and self.tok.text in ops:
            node = ops[self.advance().text]
            return node(self.unary())
        return self.atom()

    def atom(self) -> Formula:
        tok = self.tok
        if self.at("("):
            self.advance()
            inner = self.iff()
            if not self.at(")"):
                line_col = _line_col(self.text, tok.pos)
                raise self.fail(f"')' to close the '(' at {line_col}")
            self.advance()
            return inner
        if tok.kind == "word":
            if tok.text in ("true", "false"):
                self.advance()
                return TRUE if tok.text == "true" else FALSE
            if tok.text == "U":
                raise self.fail(f"{_START} before 'U'")
            self.advance()
            return Prop(tok.text)
        raise self.fail(_START)


def _flat(node: type[And] | type[Or], parts: list[Formula]) -> Formula:
    """Join operands with ``node``, flattening nested ones of the same kind (no other change)."""
    if len(parts) == 1:
        return parts[0]
    flat: list[Formula] = []
    for p in parts:
        flat.extend(p.args if isinstance(p, node) else (p,))
    return node(tuple(flat))


def _line_col(text: str, pos: int) -> str:
    before = text[:pos]
    return f"line {before.count(chr(10)) + 1}, column {pos - (before.rfind(chr(10)) + 1) + 1}"


def parse(text: str) -> Formula:
    """Parse LTL text into a formula.

    Parameters
    ----------
    text : str
        The formula, e.g. ``"F goal & G !obstacle"``.

    Returns
    -------
    Formula
        The abstract syntax tree. Conjunctions and disjunctions are flattened.

    Raises
    ------
    SpecSyntaxError
        When the text is not a formula; the message gives line, column and a caret.

    Examples
    --------
    >>> str(parse("F G (a | b) -> !c U d"))
    'F G (a | b) -> !c U d'
    """
    if not isinstance(text, str):
        raise TypeError(f"expected LTL text, got {type(text).__name__}")
    return _Parser(text).parse()
