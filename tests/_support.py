"""Paths and hypothesis strategies shared by the top-level tests.

(Not in ``conftest.py``: the AUV tests have a ``conftest.py`` of their own, and a plain
``from conftest import ...`` could find theirs.)
"""

from __future__ import annotations

from pathlib import Path

from hypothesis import strategies as st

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
)

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"
GOLDEN = Path(__file__).resolve().parent / "golden"

PROPS = ("a", "b", "c")


def formulas(props: tuple[str, ...] = PROPS, max_leaves: int = 8) -> st.SearchStrategy:
    """Random LTL formulas over ``props`` with every operator."""
    leaves = st.one_of(st.sampled_from([Prop(p) for p in props]), st.sampled_from([TRUE, FALSE]))

    def extend(children: st.SearchStrategy) -> st.SearchStrategy:
        return st.one_of(
            children.map(Not),
            children.map(Next),
            children.map(Finally),
            children.map(Globally),
            st.tuples(children, children).map(lambda ab: Until(*ab)),
            st.tuples(children, children).map(lambda ab: Implies(*ab)),
            st.tuples(children, children).map(lambda ab: Iff(*ab)),
            st.lists(children, min_size=2, max_size=3).map(lambda xs: And(tuple(xs))),
            st.lists(children, min_size=2, max_size=3).map(lambda xs: Or(tuple(xs))),
        )

    return st.recursive(leaves, extend, max_leaves=max_leaves)


@st.composite
def grid_missions(draw, max_side: int = 6, max_goals: int = 3, obstacle_share: int = 3):
    """Random grid planning problems: (cols, rows, start, obstacles, goals, final, free).

    ``obstacles`` holds at most one cell in ``obstacle_share``, never the start; ``goals``
    (1 to ``max_goals``) and ``final`` (or None) lie in free cells (goals may be walled in).
    """
    cols = draw(st.integers(2, max_side))
    rows = draw(st.integers(2, max_side))
    cells = [(x, y) for x in range(cols) for y in range(rows)]
    start = draw(st.sampled_from(cells))
    others = [c for c in cells if c != start]
    obstacles = draw(
        st.lists(st.sampled_from(others), max_size=len(cells) // obstacle_share, unique=True)
    )
    free = [c for c in cells if c not in obstacles]
    goals = draw(st.lists(st.sampled_from(free), min_size=1, max_size=max_goals, unique=True))
    final = draw(st.one_of(st.none(), st.sampled_from(free)))
    return cols, rows, start, obstacles, goals, final, free


# -- every JSON output a test writes is checked against its published schema -------------

_OUTPUT_SCHEMAS = {
    "plan.json": "plan",
    "run.json": "run",
    "verify.json": "verify",
    "metrics.json": "metrics",
    "timeseries.json": "timeseries",
}


# What marks a file as written by hri (placeholders that tests put in an output folder to
# check it is left alone are not outputs): every plan/run/verify.json carries the scenario,
# every metrics.json its wall time, every timeseries.json its format.
_WRITTEN_BY_HRI = {"plan": "scenario_data", "run": "scenario_data", "verify": "scenario_data",
                   "metrics": "wall_time_s", "timeseries": "format"}


def validate_outputs(folder: Path) -> int:
    """Validate every plan/run/verify/metrics.json hri wrote under ``folder``; return how many."""
    import json

    import jsonschema

    from hri_formal.schemas import schema_of

    count = 0
    for name, kind in _OUTPUT_SCHEMAS.items():
        validator = jsonschema.Draft202012Validator(schema_of(kind))
        for path in sorted(folder.rglob(name)):
            try:
                doc = json.loads(path.read_text())
            except (OSError, ValueError):
                continue  # a placeholder or a broken file a test wrote on purpose
            if not isinstance(doc, dict) or _WRITTEN_BY_HRI[kind] not in doc:
                continue
            errors = sorted(validator.iter_errors(doc), key=str)
            assert not errors, f"{path} does not match the {kind} schema: {errors[0]}"
            count += 1
    return count
