import networkx as nx
import pytest
from _support import PROPS, formulas
from hypothesis import given, settings
from hypothesis import strategies as st

from hri_formal.checker import nusmv
from hri_formal.checker.smv import ltl_model
from hri_formal.core.transition import TransitionSystem
from hri_formal.ltl import Lasso, evaluate, holds, parse


def word(*sets, loop=0):
    return Lasso(tuple(frozenset(s) for s in sets), loop)


@pytest.mark.parametrize(
    "text, lasso, expected",
    [
        ("a", word("a"), True),
        ("a", word("", "a"), False),
        ("X a", word("", "a"), True),
        ("X X a", word("", "a", loop=1), True),
        ("F a", word("", "", "a", loop=2), True),
        ("F a", word("a", "", loop=1), True),
        ("G F a", word("a", "", loop=1), False),
        ("G F a", word("", "a", "", loop=1), True),
        ("F G a", word("", "a", loop=1), True),
        ("F G a", word("", "a", "", loop=1), False),
        ("a U b", word("a", "a", "b", loop=2), True),
        ("a U b", word("a", "", "b", loop=2), False),
        ("a U b", word("a", loop=0), False),  # strong until: b never comes
        ("G (a -> F b)", word("a", "", "b", "a", "", loop=3), False),
        ("G (a -> F b)", word("a", "", "b", "a", "b", loop=3), True),
        ("G (a <-> X b)", word("a", "b", loop=0), True),
        ("G (a <-> X b)", word("a", "b", loop=1), False),
        ("G (a <-> X b)", word("a", "ab", loop=1), True),
        ("true U a", word("", "", "a"), True),
        ("true U a", word("", "a", "", loop=2), True),
        ("!a U a", word("", "b", loop=1), False),
        ("false", word("a"), False),
    ],
)
def test_known_answers(text, lasso, expected):
    assert holds(parse(text), lasso) is expected


def test_values_at_every_position():
    lasso = word("a", "", "b", loop=1)
    assert evaluate(parse("F b"), lasso) == [True, True, True]
    assert evaluate(parse("X b"), lasso) == [False, True, False]
    assert evaluate(parse("G !a"), lasso) == [False, True, True]


def test_lasso_checks_its_loop():
    with pytest.raises(ValueError):
        Lasso((frozenset(),), 1)
    with pytest.raises(ValueError):
        Lasso((), 0)


lassos = st.integers(1, 6).flatmap(
    lambda n: st.tuples(
        st.lists(st.frozensets(st.sampled_from(PROPS)), min_size=n, max_size=n),
        st.integers(0, n - 1),
    )
)


def _lasso_system(states, loop):
    graph = nx.DiGraph()
    graph.add_nodes_from(range(len(states)))
    for i in range(len(states)):
        graph.add_edge(i, i + 1 if i + 1 < len(states) else loop)
    return TransitionSystem(graph, 0, lambda s: states[s], frozenset(PROPS))


@settings(max_examples=80)
@given(formulas(max_leaves=6), lassos)
def test_agrees_with_nusmv(f, lasso_data):
    """The evaluator and NuSMV agree on random formulas over random lassos.

    The lasso becomes a deterministic transition system (one path); NuSMV checks
    LTLSPEC !f on it, which holds exactly when the path violates f.
    """
    states, loop = lasso_data
    ts = _lasso_system(states, loop)
    model = ltl_model(ts, f, title="evaluator cross-check")
    (result,) = nusmv.check_ltl(model.text, timeout=60)
    assert holds(f, Lasso(tuple(states), loop)) is (not result.holds)
