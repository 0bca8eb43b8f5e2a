import pytest
from _support import formulas
from hypothesis import given

from hri_formal.errors import SpecSyntaxError
from hri_formal.ltl import (
    FALSE,
    TRUE,
    And,
    Finally,
    Globally,
    Iff,
    Implies,
    Next,
    Not,
    Or,
    Prop,
    Until,
    parse,
)

a, b, c, d = Prop("a"), Prop("b"), Prop("c"), Prop("d")


@pytest.mark.parametrize(
    "text, expected",
    [
        ("a", a),
        ("true", TRUE),
        ("FALSE", FALSE),
        ("!a", Not(a)),
        ("a & b | c", Or((And((a, b)), c))),
        ("a | b & c", Or((a, And((b, c))))),
        ("a -> b -> c", Implies(a, Implies(b, c))),
        ("a <-> b -> c", Iff(a, Implies(b, c))),
        ("a U b U c", Until(a, Until(b, c))),
        ("a U b & c", And((Until(a, b), c))),
        ("F G a", Finally(Globally(a))),
        ("X !a U b", Until(Next(Not(a)), b)),
        ("G (c & d -> !a)", Globally(Implies(And((c, d)), Not(a)))),
        ("a && b || c", Or((And((a, b)), c))),
        ("(a & b) & c", And((a, b, c))),
        ("x3y4 & goal_a", And((Prop("x3y4"), Prop("goal_a")))),
        ("Fa", Prop("Fa")),
    ],
)
def test_parse_known(text, expected):
    assert parse(text) == expected


@given(formulas())
def test_print_parse_round_trip(f):
    assert parse(str(f)) == _flatten(f)


def _flatten(f):
    # The parser flattens nested conjunctions/disjunctions; normalise the same way.

    kids = tuple(_flatten(k) for k in f.children())
    if isinstance(f, And):
        out = []
        for k in kids:
            out.extend(k.args if isinstance(k, And) else (k,))
        return And(tuple(out)) if len(out) > 1 else out[0]
    if isinstance(f, Or):
        out = []
        for k in kids:
            out.extend(k.args if isinstance(k, Or) else (k,))
        return Or(tuple(out)) if len(out) > 1 else out[0]
    if not kids:
        return f
    if len(kids) == 1:
        return type(f)(kids[0])
    return type(f)(*kids)


@pytest.mark.parametrize(
    "text, line, column, fragment",
    [
        ("F (a & b", 1, 9, "expected ')' to close the '(' at line 1, column 3"),
        ("a & ", 1, 5, "expected a proposition"),
        ("a b", 1, 3, "expected an operator"),
        (")", 1, 1, "expected a proposition"),
        ("a $ b", 1, 3, "unexpected character '$'"),
        ("", 1, 1, "empty formula"),
        ("G (a U)", 1, 7, "found ')'"),
        ("F a &\n  (b | )", 2, 8, "found ')'"),
        ("a)", 1, 2, "unmatched ')'"),
        ("U a", 1, 1, "before 'U'"),
    ],
)
def test_syntax_errors_say_where(text, line, column, fragment):
    with pytest.raises(SpecSyntaxError) as info:
        parse(text)
    err = info.value
    assert (err.line, err.column) == (line, column)
    assert fragment in str(err)
    # The caret sits under the fault.
    src, caret = str(err).splitlines()[1:3]
    assert caret.index("^") - 2 == column - 1
    assert src[2:] == text.split("\n")[line - 1]


def test_syntax_error_is_value_error():
    with pytest.raises(ValueError):
        parse("a &")


def test_smv_text_is_fully_parenthesised():
    f = parse("a U b & !(c | d) -> X a")
    assert f.to_smv() == "((a U b) & !(c | d) -> X a)".replace(
        "(a U b) & !(c | d)", "((a U b) & !(c | d))"
    )


def test_invalid_proposition_name():
    with pytest.raises(ValueError):
        Prop("G")
    with pytest.raises(ValueError):
        Prop("1a")


def _rebuilt(f):
    """Return an equal formula made of new objects only (every hash computed afresh)."""
    import dataclasses

    def fresh(v):
        if isinstance(v, tuple):
            return tuple(fresh(x) for x in v)
        return _rebuilt(v) if dataclasses.is_dataclass(v) else v

    args = {x.name: fresh(getattr(f, x.name)) for x in dataclasses.fields(f) if x.init}
    return type(f)(**args)


@given(formulas())
def test_hash_and_equality_agree_with_structure(f):
    """The cached hash is the hash of an equal formula built afresh (and of a renamed copy)."""
    from hri_formal.ltl import parse, rename

    g = _rebuilt(f)
    assert g is not f and g == f and hash(g) == hash(f)
    parsed = parse(str(f))  # equal unless f nests a conjunction the parser flattens
    if parsed == f:
        assert hash(parsed) == hash(f)
    assert {g: 1}[f] == 1
    assert rename(f, {}) is f  # nothing to rename: the same formula
    renamed = rename(f, {p: p + "_x" for p in f.propositions()})
    assert renamed.propositions() == {p + "_x" for p in f.propositions()}
    assert (renamed == f) == (not f.propositions())


def test_formula_pickled_in_another_process_hashes_here():
    """String hashes differ between processes: a pickled formula recomputes its hash."""
    import os
    import pickle
    import subprocess
    import sys

    from hri_formal.ltl import parse

    text = "G (request -> F grant) & !(a U b)"
    code = (
        "import pickle, sys; from hri_formal.ltl import parse; "
        f"sys.stdout.buffer.write(pickle.dumps(parse({text!r})))"
    )
    for seed in ("1", "2"):
        env = {"PYTHONHASHSEED": seed, "PYTHONPATH": os.pathsep.join(sys.path)}
        data = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, env=env, check=True
        )
        f = pickle.loads(data.stdout)
        here = parse(text)
        assert f == here and hash(f) == hash(here)
        assert f in {here} and here in {f}
