"""Generation of NuSMV models from transition systems and LTL specifications.

The text comes from the Jinja2 templates in ``smv_templates/``:

- ``ltl.smv.j2``: the general encoding, ``LTLSPEC !(spec)``;
- ``shortest.smv.j2``: the shortest-plan encoding of a reach / avoid / final-goal
  specification (a visited flag per goal, ``INVAR`` for the invariants, ``INVARSPEC``);
- ``optimal.smv.j2``: the product of the system with a Büchi automaton of the
  specification, searched for the cheapest lasso;
- ``_system.smv.j2``: the transition system, shared by both. A full grid is encoded with two
  integer variables ``x``, ``y`` and arithmetic moves; any other system with one enumerated
  ``state`` variable and a ``case`` transition relation (the "plain" encoding).

Only the labels a specification uses are defined, each as a ``DEFINE`` over the state
variables with a comment naming its cells.
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any, cast

import jinja2

from hri_formal.core.reservations import Reservations
from hri_formal.core.transition import GridInfo, TransitionSystem
from hri_formal.core.workspace import Cell, parse_cell_prop
from hri_formal.errors import SpecError
from hri_formal.ltl.ast import (
    And,
    Const,
    Formula,
    Iff,
    Implies,
    Not,
    Or,
    Prop,
    conj,
    rename,
)
from hri_formal.ltl.buchi import BuchiAutomaton
from hri_formal.ltl.patterns import ReachAvoid, reach_avoid_parts

__all__ = [
    "SmvModel",
    "ltl_model",
    "optimal_model",
    "shortest_model",
    "grid_model",
    "satisfying_states",
    "check_propositions",
    "template_dir",
    "render",
    "state_name",
    "comment_text",
    "TeamModel",
    "team_model",
]

#: Name of the DEFINE whose reachability the shortest encoding searches.
TARGET = "hri_done"
#: Name of the DEFINE of the accepting automaton states in the cheapest-lasso encoding.
ACCEPTING = "hri_accepting"


@dataclass(frozen=True)
class SmvModel:
    """A generated NuSMV model.

    Attributes
    ----------
    text : str
        The model.
    encoding : str
        ``"ltl"``, ``"shortest"``, ``"timed"`` or ``"optimal"``.
    state_kind : str
        ``"grid"`` (variables ``x``, ``y``) or ``"enum"`` (variable ``state``).
    state_names : dict
        For ``"enum"``: the SMV value of each state of the system, to map traces back
        (empty for ``"grid"``).
    target : str, optional
        For ``"shortest"``: the DEFINE to reach; for ``"optimal"``: the DEFINE of the
        accepting automaton states.
    fixed : dict of str to str
        Variables with a single possible value (``y : 0..0`` on a one-row grid) and that
        value: NuSMV stores them as constants, so traces do not list them.
    """

    text: str
    encoding: str
    state_kind: str
    state_names: dict[str, Hashable]
    target: str | None = None
    fixed: Mapping[str, str] = field(default_factory=dict)

    @property
    def interleave(self) -> tuple[tuple[str, ...], ...]:
        """Variables whose BDD bits the checker should interleave (the cell's x and y)."""
        return (("x", "y"),) if self.state_kind == "grid" else ()

    def decode(self, values: dict[str, str]) -> Hashable:
        """Return the transition-system state of one trace state."""
        values = {**self.fixed, **values}
        if self.state_kind == "grid":
            return (int(values["x"]), int(values["y"]))
        return self.state_names[values["state"]]


def _fixed_values(
    sys_ctx: Mapping[str, Any], names: Mapping[Hashable, str], prefix: str = ""
) -> dict[str, str]:
    """Return the single-valued state variables of a system context (see ``SmvModel.fixed``)."""
    out = {}
    if sys_ctx["kind"] == "grid":
        for v in ("x", "y"):
            if sys_ctx[f"{v}_min"] == sys_ctx[f"{v}_max"]:
                out[f"{prefix}{v}"] = str(sys_ctx[f"{v}_min"])
    elif len(names) == 1:
        out[f"{prefix}state"] = next(iter(names.values()))
    return out


def template_dir() -> Path:
    """Return the folder of the SMV templates (in the package when installed from a wheel)."""
    here = Path(__file__).resolve().parent
    for candidate in (here.parent / "smv_templates", here.parent.parent / "smv_templates"):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError("smv_templates/ not found next to the hri_formal package")


#: Longest text put in one comment of a model.
COMMENT_CHARS = 300


def comment_text(value: object) -> str:
    """Return ``value`` as text that is safe inside a one-line SMV comment (``-- ...``).

    Every text a template puts after ``--`` goes through this function (the ``comment``
    filter): line breaks and other control or non-printable characters become visible
    escapes (``\\n``, ``\\x1b``), so no user text (a scenario name, say) can end the comment
    and turn into model text; the text is cut to :data:`COMMENT_CHARS` characters.

    Examples
    --------
    >>> comment_text("demo\\nMODULE evil")
    'demo\\\\nMODULE evil'
    """
    text = str(value)
    if not text.isprintable():
        text = "".join(ch if ch.isprintable() else ascii(ch)[1:-1] for ch in text)
    if len(text) > COMMENT_CHARS:
        text = text[: COMMENT_CHARS - 3] + "..."
    return text


@lru_cache(maxsize=1)
def _env() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(template_dir())),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        autoescape=False,
    )
    env.filters["comment"] = comment_text
    return env


def render(template: str, **context: Any) -> str:
    """Render one template of ``smv_templates/`` (undefined variables are errors).

    Parameters
    ----------
    template : str
        File name, e.g. ``"ltl.smv.j2"``.
    **context
        Template variables.
    """
    return _env().get_template(template).render(**context)


def state_name(state: Hashable) -> str:
    """Return the SMV symbolic value of a state (cells ``(3, 4)`` become ``c3_4``)."""
    if isinstance(state, tuple) and len(state) == 2 and all(isinstance(v, int) for v in state):
        return f"c{state[0]}_{state[1]}"
    text = "".join(ch if ch.isalnum() or ch == "_" else "_" for ch in str(state))
    return f"s_{text}"


# -- propositions ---------------------------------------------------------------------------


def check_propositions(ts: TransitionSystem, formula: Formula) -> None:
    """Raise SpecError when ``formula`` uses a proposition the system does not label.

    Parameters
    ----------
    ts : TransitionSystem
    formula : Formula
    """
    unknown = sorted(p for p in formula.propositions() if not _known(ts, p))
    if unknown:
        regions = sorted(ts.workspace.regions) if ts.workspace is not None else []
        hint = "cells x<column>y<row> on the grid, obstacle, risky"
        if regions:
            hint += ", regions " + ", ".join(regions)
        names = ", ".join(repr(u) for u in unknown)
        raise SpecError(f"unknown proposition(s) {names} in {formula}; known labels are {hint}")


def _known(ts: TransitionSystem, name: str) -> bool:
    if ts.workspace is not None:
        return ts.workspace.known_label(name)
    return name in ts.propositions


def _label_states(ts: TransitionSystem, name: str) -> frozenset[Hashable]:
    nodes = ts.graph.nodes
    if ts.workspace is not None:
        return frozenset(c for c in ts.workspace.label_cells(name) if c in nodes)
    return frozenset(s for s in nodes if name in ts.labels(s))


def satisfying_states(ts: TransitionSystem, formula: Formula) -> frozenset[Hashable]:
    """Return the states of ``ts`` where a propositional ``formula`` holds.

    Raises
    ------
    ValueError
        If ``formula`` has a temporal operator.
    """
    everything = frozenset(ts.graph.nodes)

    def sat(f: Formula) -> frozenset[Hashable]:
        if isinstance(f, Const):
            return everything if f.value else frozenset()
        if isinstance(f, Prop):
            return _label_states(ts, f.name)
        if isinstance(f, Not):
            return everything - sat(f.arg)
        if isinstance(f, And):
            out = everything
            for a in f.args:
                out = out & sat(a)
            return out
        if isinstance(f, Or):
            acc: frozenset[Hashable] = frozenset()
            for a in f.args:
                acc = acc | sat(a)
            return acc
        if isinstance(f, Implies):
            return (everything - sat(f.left)) | sat(f.right)
        if isinstance(f, Iff):
            left, right = sat(f.left), sat(f.right)
            return (left & right) | (everything - left - right)
        raise ValueError(f"not a propositional formula: {f}")

    return sat(formula)


# -- state-set expressions ------------------------------------------------------------------


def _runs(values: list[int]) -> list[tuple[int, int]]:
    runs: list[tuple[int, int]] = []
    for v in sorted(values):
        if runs and v == runs[-1][1] + 1:
            runs[-1] = (runs[-1][0], v)
        else:
            runs.append((v, v))
    return runs


def _range_expr(var: str, lo: int, hi: int) -> str:
    if lo == hi:
        return f"{var} = {lo}"
    return f"({var} >= {lo} & {var} <= {hi})"


def _grid_set_expr(
    cells: Iterable[Cell], ts: TransitionSystem, xvar: str = "x", yvar: str = "y"
) -> str:
    cells = set(cells)
    total = ts.graph.number_of_nodes()
    if not cells:
        return "FALSE"
    if len(cells) == total:
        return "TRUE"
    by_row: dict[int, list[int]] = {}
    for x, y in cells:
        by_row.setdefault(y, []).append(x)
    # Rows with the same columns are grouped: y in {...} & (columns).
    groups: dict[tuple[tuple[int, int], ...], list[int]] = {}
    g = ts.grid
    assert g is not None
    full_row = ((g.x_min, g.x_max),)
    for y, xs in by_row.items():
        groups.setdefault(tuple(_runs(xs)), []).append(y)
    terms = []
    for runs, ys in sorted(groups.items(), key=lambda kv: min(kv[1])):
        y_runs = _runs(ys)
        y_part = " | ".join(_range_expr(yvar, lo, hi) for lo, hi in y_runs)
        if len(y_runs) > 1:
            y_part = f"({y_part})"
        if runs == full_row:
            terms.append(y_part)
            continue
        x_part = " | ".join(_range_expr(xvar, lo, hi) for lo, hi in runs)
        if len(runs) > 1:
            x_part = f"({x_part})"
        terms.append(f"({y_part} & {x_part})")
    return " | ".join(terms)


def _cells_comment(states: Iterable[Hashable], limit: int = 12) -> str:
    items = sorted(states, key=str)
    shown = ", ".join(str(list(s)) if isinstance(s, tuple) else str(s) for s in items[:limit])
    more = f" and {len(items) - limit} more" if len(items) > limit else ""
    return f"{len(items)} state(s): {shown}{more}" if items else "no state"


def _system_context(ts: TransitionSystem, names: dict[Hashable, str]) -> dict[str, Any]:
    if ts.is_full_grid():
        g = ts.grid
        assert g is not None
        x0, y0 = cast(Cell, ts.initial)
        return {
            "kind": "grid",
            "cols": g.x_max - g.x_min + 1,
            "rows": g.y_max - g.y_min + 1,
            "x_min": g.x_min,
            "x_max": g.x_max,
            "y_min": g.y_min,
            "y_max": g.y_max,
            "connectivity": g.connectivity,
            "x0": x0,
            "y0": y0,
        }
    transitions = []
    for s in ts.graph.nodes:
        succ = [names[t] for t in ts.graph.successors(s)]
        comment = f"from {list(s) if isinstance(s, tuple) else s}"
        if not succ:
            succ = [names[s]]
            comment += " (no successor in the system: kept put so paths stay infinite)"
        transitions.append({"name": names[s], "successors": succ, "comment": comment})
    init = ts.initial
    return {
        "kind": "enum",
        "states": [names[s] for s in ts.graph.nodes],
        "initial": names[init],
        "initial_comment": str(list(init)) if isinstance(init, tuple) else str(init),
        "transitions": transitions,
    }


def _labels_context(
    ts: TransitionSystem,
    props: Iterable[str],
    kind: str,
    names: dict[Hashable, str],
    prefix: str = "",
) -> list[dict[str, str]]:
    out = []
    # Team models name robot r's variables r#x, r#y ('#' cannot occur in a label name).
    xvar, yvar = (f"{prefix[:-1]}#x", f"{prefix[:-1]}#y") if prefix else ("x", "y")
    for p in sorted(props):
        states = _label_states(ts, p)
        expr = _state_set_expr(states, ts, names, kind == "grid", xvar, yvar)
        cell = parse_cell_prop(p)
        if cell is not None:
            comment = f"label {p}: the cell [{cell[0]}, {cell[1]}]"
        else:
            comment = f"label {p}: {_cells_comment(states)}"
        out.append({"name": prefix + p, "expr": expr, "comment": comment})
    return out


def _names(ts: TransitionSystem) -> dict[Hashable, str]:
    """Return the SMV value of each state (none for a full grid: it uses x and y)."""
    if ts.is_full_grid():
        return {}
    names = {s: state_name(s) for s in ts.graph.nodes}
    if len(set(names.values())) != len(names):
        names = {s: f"s{i}" for i, s in enumerate(ts.graph.nodes)}
    return names


def _common(ts: TransitionSystem, formula: Formula, title: str) -> dict[str, Any]:
    check_propositions(ts, formula)
    names = _names(ts)
    system = _system_context(ts, names)
    return {
        "title": title,
        "sys": system,
        "labels": _labels_context(ts, formula.propositions(), system["kind"], names),
        "spec_text": str(formula),
        "_names": names,
    }


def ltl_model(ts: TransitionSystem, spec: Formula, title: str = "plan") -> SmvModel:
    """Return the general LTL model: the system and ``LTLSPEC !(spec)``.

    Parameters
    ----------
    ts : TransitionSystem
    spec : Formula
        The specification a plan must satisfy.
    title : str
        Shown in the model's header comment.

    Returns
    -------
    SmvModel
    """
    ctx = _common(ts, spec, title)
    ctx["spec_smv"] = spec.to_smv()
    text = render("ltl.smv.j2", **ctx)
    names = ctx["_names"]
    fixed = _fixed_values(ctx["sys"], names)
    return SmvModel(text, "ltl", ctx["sys"]["kind"], {v: k for k, v in names.items()}, None, fixed)


def optimal_model(
    ts: TransitionSystem,
    spec: Formula,
    automaton: BuchiAutomaton,
    weight: float = 1.0,
    title: str = "plan",
    initial: Iterable[str] | None = None,
) -> SmvModel:
    """Return the cheapest-lasso model: the system times a Büchi automaton of ``spec``.

    Parameters
    ----------
    ts : TransitionSystem
    spec : Formula
        The specification (for the labels and the header comment).
    automaton : BuchiAutomaton
        An automaton of ``spec`` (:func:`hri_formal.ltl.buchi.buchi_automaton`) with at
        least one state.
    weight : float
        Weight of a loop move against a prefix move (for the header comment).
    title : str
        Shown in the model's header comment.
    initial : iterable of str, optional
        Automaton states to start in instead of its initial states: those a run may be
        in after the cells a robot has already been through
        (:func:`hri_formal.ltl.buchi.run_states`), so a plan from the robot's cell carries
        on with the task part-way done (a sequence does not restart).

    Returns
    -------
    SmvModel
        With ``target`` naming the DEFINE of the accepting automaton states
        (``hri_accepting``); the automaton's state is the variable ``hri_q``.
    """
    if initial is not None:
        automaton = automaton.with_initial(initial)
    if not automaton.states:
        raise ValueError("the automaton has no state (the specification is unsatisfiable)")
    ctx = _common(ts, spec, title)
    if not all(automaton.successors[q] for q in automaton.states):
        raise ValueError("every automaton state needs a successor")

    def row(q: str) -> dict[str, Any]:
        lits: list[Formula] = [Prop(p) for p in sorted(automaton.positive[q])]
        lits += [Not(Prop(p)) for p in sorted(automaton.negative[q])]
        return {
            "name": q,
            "successors": sorted(automaton.successors[q]),
            "literals": conj(lits).to_smv(),
            "next_literals": " & ".join(f"next({lit.to_smv()})" for lit in lits) or "TRUE",
        }

    ctx["aut"] = {
        "states": list(automaton.states),
        "accepting": sorted(automaton.accepting) or ["FALSE"],
        "rows": [row(q) for q in automaton.states],
        "initial_rows": [row(q) for q in sorted(automaton.initial)],
    }
    ctx["weight"] = f"{weight:g}"
    text = render("optimal.smv.j2", **ctx)
    if not automaton.accepting:
        text = text.replace("hri_q in { FALSE }", "FALSE")
    names = ctx["_names"]
    fixed = _fixed_values(ctx["sys"], names)
    states = {v: k for k, v in names.items()}
    return SmvModel(text, "optimal", ctx["sys"]["kind"], states, ACCEPTING, fixed)


def shortest_model(
    ts: TransitionSystem,
    spec: Formula,
    parts: ReachAvoid,
    title: str = "plan",
    reservations: Reservations | None = None,
) -> SmvModel:
    """Return the shortest-plan model of a reach / avoid / final-goal specification.

    Parameters
    ----------
    ts : TransitionSystem
        Must have a self-loop on every state (staying put), as grid systems do.
    spec : Formula
        The whole specification (for the header comment and the labels).
    parts : ReachAvoid
        ``spec`` split by :func:`hri_formal.ltl.reach_avoid_parts`.
    title : str
        Shown in the model's header comment.
    reservations : Reservations, optional
        Cells and moves other robots have claimed (:mod:`hri_formal.core.reservations`). Then
        the model counts steps in a variable ``t`` and the plan keeps out of them: never in
        a taken cell, never swapping with another robot, and it ends only in a cell no other
        robot enters later. The counterexample is then the plan that reaches its goals
        earliest, waits included (encoding ``"timed"``).

    Returns
    -------
    SmvModel
        With ``target`` naming the DEFINE to reach.
    """
    ctx = _common(ts, spec, title)
    grid = ctx["sys"]["kind"] == "grid"
    timed = None
    if reservations is not None:
        timed = _timed_context(ts, reservations, ctx["_names"], grid)
    goals = []
    for i, r in enumerate(parts.reach, start=1):
        goals.append(
            {"define": f"hri_goal_{i}", "flag": f"visited_{i}", "expr": _expr(r), "text": str(r)}
        )
    allowed = conj(parts.invariants)
    final = conj(parts.final)
    ctx.update(
        goals=goals,
        allowed_expr=_expr(allowed),
        allowed_text=str(allowed) if parts.invariants else "",
        final_expr=_expr(final),
        final_text=str(final) if parts.final else "",
        done_expr=" & ".join(
            [*(g["flag"] for g in goals), "hri_final", *(["hri_clear"] if timed else [])]
        ),
        timed=timed,
        initial_expr=_expr(parts.initial),
        initial_text=str(parts.initial) if parts.initial != Const(True) else "",
    )
    text = render("shortest.smv.j2", **ctx)
    names = ctx["_names"]
    encoding = "shortest" if timed is None else "timed"
    fixed = _fixed_values(ctx["sys"], names)
    states = {v: k for k, v in names.items()}
    return SmvModel(text, encoding, ctx["sys"]["kind"], states, TARGET, fixed)


def grid_model(grid: GridInfo, title: str = "grid") -> SmvModel:
    """Return the bare grid model of a rectangle of cells (``grid.smv.j2``).

    Its states are the cells (variables ``x``, ``y``) and its transitions the grid's
    moves; every other constraint (start, obstacles, goals, reservations) is given as data
    to :func:`hri_formal.checker.nusmv.grid_path`. Any initial state: the query names it.

    Parameters
    ----------
    grid : GridInfo
    title : str
        Shown in the model's header comment.

    Returns
    -------
    SmvModel
        Encoding ``"grid"``, state kind ``"grid"``.
    """
    sys_ctx = {
        "kind": "grid",
        "cols": grid.x_max - grid.x_min + 1,
        "rows": grid.y_max - grid.y_min + 1,
        "x_min": grid.x_min,
        "x_max": grid.x_max,
        "y_min": grid.y_min,
        "y_max": grid.y_max,
        "connectivity": grid.connectivity,
    }
    text = render("grid.smv.j2", title=title, sys=sys_ctx)
    return SmvModel(text, "grid", "grid", {}, None, _fixed_values(sys_ctx, {}))


def _state_set_expr(
    states: Iterable[Hashable],
    ts: TransitionSystem,
    names: dict[Hashable, str],
    grid: bool,
    xvar: str = "x",
    yvar: str = "y",
) -> str:
    """Return an SMV expression that holds exactly in ``states`` of ``ts``.

    ``grid`` says whether ``ts`` has the x / y encoding of a full grid (variables ``xvar``,
    ``yvar``), else the enumerated one (``state``, values from ``names``).
    """
    states = set(states)
    if grid:
        return _grid_set_expr(cast("set[Cell]", states), ts, xvar, yvar)
    if not states:
        return "FALSE"
    return "state in {" + ", ".join(sorted(names[s] for s in states)) + "}"


def _state_eq(state: Hashable, names: dict[Hashable, str], grid: bool, nxt: bool = False) -> str:
    wrap = (lambda v: f"next({v})") if nxt else (lambda v: v)
    if grid:
        x, y = cast(Cell, state)
        return f"{wrap('x')} = {x} & {wrap('y')} = {y}"
    return f"{wrap('state')} = {names[state]}"


def _timed_context(
    ts: TransitionSystem, res: Reservations, names: dict[Hashable, str], grid: bool
) -> dict[str, Any]:
    """Return the template context of the space-time constraints of ``res`` on ``ts``.

    ``grid`` says whether ``ts`` is encoded with ``x``, ``y`` (else with ``state``).
    """
    res = res.restricted(ts.graph.nodes)
    horizon = res.horizon
    by_step: dict[int, set[Hashable]] = {}
    for c, k in res.cells:
        by_step.setdefault(k, set()).add(c)
    taken = [
        f"(t = {k} & ({_state_set_expr(cells, ts, names, grid)}))"
        for k, cells in sorted(by_step.items())
    ]
    by_start: dict[int, set[Hashable]] = {}
    for c, k in res.parked.items():
        by_start.setdefault(k, set()).add(c)
    taken += [
        f"(t >= {k} & ({_state_set_expr(cells, ts, names, grid)}))"
        for k, cells in sorted(by_start.items())
    ]
    # Where the robot may stop for good: not a parked cell, and past a cell's last step.
    by_last: dict[int, set[Hashable]] = {}
    for c, last in res.last_steps.items():
        if c not in res.parked:
            by_last.setdefault(last, set()).add(c)
    busy = [f"({_state_set_expr(res.parked, ts, names, grid)})"] if res.parked else []
    busy += [
        f"(t <= {k} & ({_state_set_expr(cells, ts, names, grid)}))"
        for k, cells in sorted(by_last.items())
    ]
    moves: dict[int, list[str]] = {}
    for a, b, k in sorted(res.moves, key=lambda m: (m[2], str(m[0]), str(m[1]))):
        moves.setdefault(k, []).append(
            f"({_state_eq(a, names, grid)} & {_state_eq(b, names, grid, nxt=True)})"
        )
    swaps = [f"(t = {k} & ({' | '.join(ms)}))" for k, ms in sorted(moves.items())]
    return {
        "horizon": horizon,
        "taken_expr": " | ".join(taken) if taken else "FALSE",
        "clear_expr": f"!({' | '.join(busy)})" if busy else "TRUE",
        "swap_expr": " | ".join(swaps),
    }


def _expr(f: Formula) -> str:
    """Return a propositional formula as an SMV expression over the DEFINEd labels."""
    return f.to_smv()


@dataclass(frozen=True)
class TeamModel:
    """A centralized model of several robots (see :func:`team_model`).

    Attributes
    ----------
    text : str
    robots : tuple of str
        Robot ids, in the model's order.
    target : str
        The DEFINE to reach.
    """

    text: str
    robots: tuple[str, ...]
    target: str = TARGET
    fixed: Mapping[str, str] = field(default_factory=dict)

    def decode(self, values: dict[str, str]) -> dict[str, Cell]:
        """Return every robot's cell in one trace state (``fixed`` as in :class:`SmvModel`)."""
        values = {**self.fixed, **values}
        return {r: (int(values[f"{r}#x"]), int(values[f"{r}#y"])) for r in self.robots}


def team_model(
    systems: Mapping[str, TransitionSystem],
    specs: Mapping[str, Formula],
    title: str = "team plan",
) -> TeamModel:
    """Return the centralized shortest-plan model of several robots.

    The product of the robots' grid systems, with the collision constraints (no two robots
    in one cell, no swap in one step) and one reach / avoid / final-goal specification per
    robot. A breadth-first reachability check gives a joint plan of the fewest steps.

    Parameters
    ----------
    systems : mapping of robot id to TransitionSystem
        Full grid systems (``is_full_grid()``), one per robot.
    specs : mapping of robot id to Formula
        Each robot's specification, of the reach / avoid / final-goal pattern.
    title : str

    Raises
    ------
    SpecError
        When a specification does not fit the pattern or names an unknown label.
    ValueError
        When a system is not a full grid.
    """
    robots: list[dict[str, Any]] = []
    for rid, ts in systems.items():
        if not rid.replace("_", "").isalnum():
            raise ValueError(f"robot id {rid!r} must be letters, digits or _")
        if not ts.is_full_grid():
            raise ValueError(f"robot {rid}: the team encoding needs a full grid system")
        spec = specs[rid]
        check_propositions(ts, spec)
        parts = reach_avoid_parts(spec)
        if parts is None:
            raise SpecError(f"robot {rid}: {spec} is not a reach / avoid / final-goal formula")
        prefix = f"{rid}_"
        mapping = {p: prefix + p for p in spec.propositions()}
        names = _names(ts)
        goals = [
            {
                "define": f"{prefix}goal_{i}",
                "flag": f"{rid}#visited_{i}",
                "expr": rename(r, mapping).to_smv(),
                "text": str(r),
            }
            for i, r in enumerate(parts.reach, start=1)
        ]
        robots.append(
            {
                "id": rid,
                "x": f"{rid}#x",
                "y": f"{rid}#y",
                "sys": _system_context(ts, names),
                "spec_text": str(spec),
                "labels": _labels_context(ts, spec.propositions(), "grid", names, prefix),
                "goals": goals,
                "allowed": f"{prefix}allowed",
                "allowed_expr": rename(conj(parts.invariants), mapping).to_smv(),
                "final": f"{prefix}final",
                "final_expr": rename(conj(parts.final), mapping).to_smv(),
                "initial_expr": rename(parts.initial, mapping).to_smv(),
            }
        )
    pairs = [(a, b) for i, a in enumerate(robots) for b in robots[i + 1 :]]
    done = [g["flag"] for r in robots for g in r["goals"]] + [r["final"] for r in robots]
    text = render(
        "team_shortest.smv.j2",
        title=title,
        robots=robots,
        pairs=pairs,
        done_expr=" & ".join(done) if done else "TRUE",
    )
    fixed: dict[str, str] = {}
    for r in robots:
        fixed.update(_fixed_values(r["sys"], {}, f"{r['id']}#"))
    return TeamModel(text, tuple(r["id"] for r in robots), TARGET, fixed)
