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

The parser is iterative (operator precedence with explicit stacks), so no input makes it
recurse. Operators may nest at most :data:`MAX_DEPTH` deep (``X X ... X a`` with 100
``X``; parentheses alone do not count): a deeper formula is a syntax error at the operator
that goes past the limit, so every later use of a parsed formula (printing, evaluation,
model generation) stays far from Python's recursion limit.
"""

from __future__ import annotations

import re
from collections.abc import Iterator, Mapping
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

__all__ = ["parse", "MAX_DEPTH"]

#: Deepest nesting of operators in a parsed formula.
MAX_DEPTH = 100

_TOKEN = re.compile(r"(?P<ws>\s+)|(?P<op><->|->|&&|\|\||[!~&|()])|(?P<word>[A-Za-z_][A-Za-z0-9_]*)")
_SYNONYM = {"&&": "&", "||": "|", "~": "!", "TRUE": "true", "FALSE": "false"}
_START = "a proposition, 'true', 'false', '(', '!', 'X', 'F' or 'G'"
_OPERATOR = "an operator ('&', '|', '->', '<->', 'U') or end of input"
#: Binary operators: binding strength (larger binds tighter) and right associativity.
_BINARY = {"<->": (1, False), "->": (2, True), "|": (3, False), "&": (4, False), "U": (5, True)}
_UNARY = {"!": Not, "X": Next, "F": Finally, "G": Globally}


@dataclass(frozen=True)
class _Tok:
    kind: str  # "op", "word" or "end"
    text: str
    pos: int


def _tokenize(text: str) -> Iterator[_Tok]:
    """Yield the tokens of ``text`` one by one (read lazily: an error stops the reading)."""
    pos = 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None:
            raise SpecSyntaxError(f"unexpected character {text[pos]!r}", text, pos)
        if m.lastgroup != "ws":
            value = _SYNONYM.get(m.group(), m.group())
            yield _Tok(m.lastgroup or "", value, pos)
        pos = m.end()
    while True:
        yield _Tok("end", "", len(text))


@dataclass
class _Operand:
    """A parsed operand; a conjunction or disjunction stays open (a list) while it grows."""

    formula: Formula | None
    depth: int
    kind: str = ""  # "&" or "|" while open
    parts: list[Formula] | None = None
    part_depth: int = 0

    def close(self) -> Formula:
        if self.formula is None:
            assert self.parts is not None
            node = And if self.kind == "&" else Or
            self.formula = node(tuple(self.parts))
            self.kind, self.parts = "", None
        return self.formula


class _Parser:
    def __init__(self, text: str):
        self.text = text
        self.tokens = _tokenize(text)
        self.tok = next(self.tokens)
        self.nesting = 0  # operators on the stack that each add a level (not '&', '|')
        self.operands: list[_Operand] = []
        self.ops: list[_Tok] = []  # unary and binary operators, and '(' markers

    def advance(self) -> None:
        self.tok = next(self.tokens)

    def is_op(self, tok: _Tok, table: Mapping[str, object]) -> bool:
        return tok.kind in ("op", "word") and tok.text in table

    def fail(self, expected: str) -> SpecSyntaxError:
        found = "end of input" if self.tok.kind == "end" else repr(self.tok.text)
        return SpecSyntaxError(f"expected {expected}, found {found}", self.text, self.tok.pos)

    # -- reductions -----------------------------------------------------------------------
    def push(self, formula: Formula) -> None:
        self.operands.append(_Operand(formula, 0))

    def check_depth(self, depth: int, op: _Tok) -> None:
        if depth > MAX_DEPTH:
            raise SpecSyntaxError(
                f"the formula nests operators more than {MAX_DEPTH} deep (this {op.text!r} "
                f"is level {depth})",
                self.text,
                op.pos,
            )

    def push_op(self, tok: _Tok) -> None:
        """Put an operator or '(' on the stack.

        Every operator on the stack other than '&', '|' (which may flatten) and '(' will
        be one level of the formula around the operand still to come, so more than
        :data:`MAX_DEPTH` of them is an error at once, without reading further.
        """
        self.ops.append(tok)
        if tok.text not in ("(", "&", "|"):
            self.nesting += 1
            if self.nesting > MAX_DEPTH:
                raise SpecSyntaxError(
                    f"the formula nests operators more than {MAX_DEPTH} deep (this "
                    f"{tok.text!r} is operator {self.nesting} around what follows)",
                    self.text,
                    tok.pos,
                )

    def reduce(self) -> None:
        op = self.ops.pop()
        if op.text not in ("&", "|"):
            self.nesting -= 1
        if op.text in _UNARY:
            arg = self.operands.pop()
            depth = arg.depth + 1
            self.check_depth(depth, op)
            self.operands.append(_Operand(_UNARY[op.text](arg.close()), depth))
            return
        right = self.operands.pop()
        left = self.operands.pop()
        if op.text in ("&", "|"):
            sides: tuple[_Operand, ...]
            if left.kind == op.text and left.parts is not None:
                parts, part_depth, sides = left.parts, left.part_depth, (right,)
            else:
                parts, part_depth, sides = [], 0, (left, right)
            for side in sides:
                if side.kind == op.text and side.parts is not None:
                    parts.extend(side.parts)
                    part_depth = max(part_depth, side.part_depth)
                    continue
                f = side.close()
                if isinstance(f, And if op.text == "&" else Or):
                    parts.extend(f.args)
                    part_depth = max(part_depth, side.depth - 1)
                else:
                    parts.append(f)
                    part_depth = max(part_depth, side.depth)
            self.check_depth(part_depth + 1, op)
            self.operands.append(_Operand(None, part_depth + 1, op.text, parts, part_depth))
            return
        depth = max(left.depth, right.depth) + 1
        self.check_depth(depth, op)
        node = {"<->": Iff, "->": Implies, "U": Until}[op.text]
        self.operands.append(_Operand(node(left.close(), right.close()), depth))

    def reduce_for(self, text: str) -> None:
        """Reduce the operators on the stack that bind at least as tightly as ``text``."""
        prec, right_assoc = _BINARY[text]
        while self.ops and self.ops[-1].text != "(":
            top = self.ops[-1].text
            if top in _UNARY:
                self.reduce()
                continue
            top_prec = _BINARY[top][0]
            if top_prec > prec or (top_prec == prec and not right_assoc):
                self.reduce()
            else:
                break

    def open_paren(self) -> _Tok | None:
        return next((t for t in reversed(self.ops) if t.text == "(" and t.kind == "op"), None)

    # -- the loop -------------------------------------------------------------------------
    def parse(self) -> Formula:
        if self.tok.kind == "end":
            raise SpecSyntaxError(f"empty formula: expected {_START}", self.text, 0)
        want_operand = True
        while True:
            tok = self.tok
            if want_operand:
                if self.is_op(tok, _UNARY) or (tok.kind == "op" and tok.text == "("):
                    self.push_op(tok)
                elif tok.kind == "word" and tok.text in ("true", "false"):
                    self.push(TRUE if tok.text == "true" else FALSE)
                    want_operand = False
                elif tok.kind == "word" and tok.text == "U":
                    raise self.fail(f"{_START} before 'U'")
                elif tok.kind == "word":
                    self.push(Prop(tok.text))
                    want_operand = False
                else:
                    raise self.fail(_START)
                self.advance()
                continue
            if self.is_op(tok, _BINARY):
                self.reduce_for(tok.text)
                self.push_op(tok)
                want_operand = True
                self.advance()
                continue
            if tok.kind == "op" and tok.text == ")":
                if self.open_paren() is None:
                    raise SpecSyntaxError("unmatched ')'", self.text, tok.pos)
                while self.ops[-1].text != "(":
                    self.reduce()
                self.ops.pop()  # the '(' (not counted in the nesting)
                self.advance()
                continue
            paren = self.open_paren()
            if paren is not None:
                raise self.fail(f"')' to close the '(' at {_line_col(self.text, paren.pos)}")
            if tok.kind != "end":
                raise self.fail(_OPERATOR)
            while self.ops:
                self.reduce()
            return self.operands.pop().close()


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
        When the text is not a formula, or nests operators deeper than :data:`MAX_DEPTH`;
        the message gives line, column and a caret.

    Examples
    --------
    >>> str(parse("F G (a | b) -> !c U d"))
    'F G (a | b) -> !c U d'
    """
    if not isinstance(text, str):
        raise TypeError(f"expected LTL text, got {type(text).__name__}")
    return _Parser(text).parse()
