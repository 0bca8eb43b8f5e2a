"""Symbolic motion planning: plans from NuSMV counterexamples (thesis section 4.2.1).

Model checking a transition system against the negation of a specification returns, when
the negation fails, a counterexample path that satisfies the specification: the plan.

Engines:

- ``"ltl"``: any LTL specification; the counterexample to ``LTLSPEC !spec`` (prefix + loop).
- ``"shortest"``: reach / avoid / final-goal specifications (eq. 4.2 without the collision
  terms); breadth-first reachability with a visited flag per goal gives a plan with the
  fewest moves, which then stays put in its last cell.
- ``"optimal"``: any LTL specification; the product of the system with a Büchi automaton
  of the specification (:mod:`hri_formal.ltl.buchi`) searched breadth first for the lasso
  of least cost ``prefix moves + weight * loop moves`` whose loop passes through an
  accepting state (:func:`hri_formal.checker.nusmv.cheapest_lasso`).
- ``"auto"``: ``"shortest"`` when the specification fits its pattern (its plan, which then
  stays put, is also a cheapest lasso: every goal visited once stays visited, so a loop
  of one move is the cheapest), ``"optimal"`` otherwise.

Cost of a plan: ``prefix moves + weight * loop moves``, the loop counted with its move
back to its first state (a plan that stays put in its last cell has a loop of one move).

Every plan is checked before it is returned: each step is a transition of the system and the
lasso of labels satisfies the specification by the independent evaluator of
:mod:`hri_formal.ltl.evaluator`. A plan that fails is a bug and raises
:class:`~hri_formal.errors.PlanVerificationError`.
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Hashable
from dataclasses import dataclass
from fractions import Fraction

import networkx as nx

from hri_formal.checker import nusmv
from hri_formal.checker.smv import (
    SmvModel,
    check_propositions,
    ltl_model,
    optimal_model,
    satisfying_states,
    shortest_model,
)
from hri_formal.core.reservations import Reservations, violations
from hri_formal.core.transition import TransitionSystem
from hri_formal.errors import NoPlanError, PlanVerificationError, SpecError
from hri_formal.ltl.ast import TRUE, Formula, Not, Prop, conj
from hri_formal.ltl.buchi import (
    BuchiAutomaton,
    buchi_automaton,
    conjunction,
    first_round,
    run_states,
)
from hri_formal.ltl.evaluator import Lasso, holds
from hri_formal.ltl.patterns import ReachAvoid, reach_avoid_parts
from hri_formal.planning.engines import ENGINES
from hri_formal.planning.grid_data import data_parts, query_for, resident_model

__all__ = [
    "ENGINES",
    "Plan",
    "TaskProgress",
    "task_automaton",
    "plan",
    "build_model",
    "choose_engine",
    "move_costs",
    "verify_plan",
    "explain_no_plan",
]



@functools.lru_cache(maxsize=128)
def task_automaton(formula: Formula) -> BuchiAutomaton:
    """Return the Büchi automaton of a task (:func:`~hri_formal.ltl.buchi.buchi_automaton`, cached).

    The translation is deterministic, so the states a mission tracks along a robot's
    cells name the states of the automaton its plans are made with.
    """
    return buchi_automaton(formula)


@dataclass(frozen=True)
class TaskProgress:
    """An LTL task part-way done: the formula and the labels of the cells already visited.

    Attributes
    ----------
    formula : Formula
        The task, over the whole run (from the robot's first cell).
    history : tuple of frozenset of str
        The labels of the cells the robot has been through before its current cell, in
        order (the word read so far).
    states : frozenset of str, optional
        The states of :func:`task_automaton` that may read the current cell, as the caller
        tracked them; by default :func:`~hri_formal.ltl.buchi.run_states` of ``history``.
    """

    formula: Formula
    history: tuple[frozenset[str], ...] = ()
    states: frozenset[str] | None = None

    def automaton_states(self) -> frozenset[str]:
        """Return :attr:`states`, or the states after :attr:`history` when it is None."""
        if self.states is not None:
            return self.states
        return run_states(task_automaton(self.formula), self.history)


@dataclass(frozen=True)
class Plan:
    """A plan: a lasso-shaped path of the transition system that satisfies a specification.

    Attributes
    ----------
    path : tuple of states
        The lasso's states in order; after the last one the path continues at
        ``path[loop_start]`` and repeats for ever.
    loop_start : int
        Index where the repeated part begins.
    engine : str
        ``"ltl"``, ``"shortest"``, ``"timed"`` or ``"optimal"``.
    spec : Formula
        The specification the plan satisfies.
    seconds : float
        Wall time of model generation and checking.
    model : SmvModel
        The NuSMV model that produced the plan.
    weight : float
        Weight of a loop move in :attr:`cost`.
    task : TaskProgress or None
        The task part-way done the plan carries on (its history followed by the plan
        satisfies the task), when there is one.
    """

    path: tuple[Hashable, ...]
    loop_start: int
    engine: str
    spec: Formula
    seconds: float
    model: SmvModel
    weight: float = 1.0
    task: TaskProgress | None = None

    @property
    def moves(self) -> int:
        """Number of moves before the loop (the same as :attr:`prefix_moves`)."""
        return self.loop_start

    @property
    def prefix_moves(self) -> int:
        """Number of moves before the loop."""
        return self.loop_start

    @property
    def loop_moves(self) -> int:
        """Number of moves of the loop, including the one back to its first state."""
        return len(self.path) - self.loop_start

    @property
    def cost(self) -> float:
        """``prefix_moves + weight * loop_moves``."""
        return self.prefix_moves + self.weight * self.loop_moves

    def lasso(self, ts: TransitionSystem) -> Lasso:
        """Return the lasso of labels of the plan in ``ts``."""
        return Lasso(tuple(ts.labels(s) for s in self.path), self.loop_start)


def move_costs(weight: float) -> tuple[int, int]:
    """Return integer costs (loop move, prefix move) in the ratio ``weight : 1``.

    Parameters
    ----------
    weight : float
        Positive and finite; taken as the nearest fraction with a denominator of at most
        1000.

    Raises
    ------
    ValueError
        When ``weight`` is not a positive finite number.
    """
    if not isinstance(weight, (int, float)) or not math.isfinite(weight) or weight <= 0:
        raise ValueError(f"the loop weight must be a positive number, got {weight!r}")
    ratio = Fraction(weight).limit_denominator(1000)
    if ratio <= 0:
        raise ValueError(f"the loop weight {weight!r} is too small (at least 0.001)")
    return ratio.numerator, ratio.denominator


def choose_engine(ts: TransitionSystem, spec: Formula, engine: str = "auto") -> str:
    """Resolve ``engine`` (one of :data:`ENGINES`) for a system and specification.

    Raises
    ------
    SpecError
        When ``shortest`` is asked for a specification or system it cannot handle.
    """
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {', '.join(ENGINES)}, got {engine!r}")
    if engine in ("ltl", "optimal"):
        return engine
    fits = reach_avoid_parts(spec) is not None
    # A full grid lets every cell stay put; any other system is checked state by state.
    loops = ts.is_full_grid() or all(ts.graph.has_edge(s, s) for s in ts.graph.nodes)
    if engine == "shortest":
        if not fits:
            raise SpecError(
                f"the shortest engine needs a conjunction of propositional formulas, G p, F p "
                f"and F G p (p propositional); got {spec}. Use --engine ltl."
            )
        if not loops:
            raise SpecError("the shortest engine needs a self-loop (staying put) on every state")
        return "shortest"
    return "shortest" if fits and loops else "optimal"


def build_model(
    ts: TransitionSystem,
    spec: Formula,
    engine: str = "auto",
    title: str = "plan",
    reservations: Reservations | None = None,
    weight: float = 1.0,
    task: TaskProgress | None = None,
) -> SmvModel:
    """Return the NuSMV model that :func:`plan` would check.

    Parameters
    ----------
    ts : TransitionSystem
    spec : Formula
    engine : {"auto", "ltl", "shortest", "optimal"}
    title : str
        Shown in the model's header comment.
    reservations : Reservations, optional
        See :func:`plan`; needs the shortest engine.
    weight : float
        See :func:`plan`.
    task : TaskProgress, optional
        See :func:`plan`; needs the optimal engine.

    Raises
    ------
    NoPlanError
        For the optimal engine, when the specification is unsatisfiable (its automaton
        has no state).
    """
    check_propositions(ts, spec)
    move_costs(weight)
    if task is not None:
        return _task_model(ts, spec, task, engine, title, reservations, weight)
    chosen = choose_engine(ts, spec, "shortest" if reservations is not None else engine)
    if chosen == "shortest":
        parts = reach_avoid_parts(spec)
        assert parts is not None
        return shortest_model(ts, spec, parts, title, reservations)
    if chosen == "optimal":
        automaton = buchi_automaton(spec)
        if not automaton.states or not automaton.accepting:
            raise NoPlanError(f"{spec} is unsatisfiable: no infinite word satisfies it")
        return optimal_model(ts, spec, automaton, weight, title)
    return ltl_model(ts, spec, title)


def _task_model(
    ts: TransitionSystem,
    spec: Formula,
    task: TaskProgress,
    engine: str,
    title: str,
    reservations: Reservations | None,
    weight: float,
) -> SmvModel:
    """Return the optimal model of ``spec`` and of a task carried on from its progress."""
    if engine not in ("auto", "optimal") or reservations is not None:
        raise SpecError("a task part-way done needs the optimal engine, without reservations")
    check_propositions(ts, task.formula)
    states = task.automaton_states()
    resumed = task_automaton(task.formula).with_initial(states)
    if not resumed.states:
        raise NoPlanError(
            f"the cells visited so far violate {task.formula} for good: no continuation "
            "satisfies it"
        )
    automaton = first_round(conjunction(buchi_automaton(spec), resumed))
    if not automaton.states or not automaton.accepting:
        raise NoPlanError(f"{spec} and the rest of {task.formula} cannot both be satisfied")
    where = ", ".join(sorted(states)[:8]) + (", ..." if len(states) > 8 else "")
    note = (
        f"{title}; task {task.formula} carried on after {len(task.history)} cell(s), "
        f"from automaton state(s) {where}"
    )
    return optimal_model(ts, conj([spec, task.formula]), automaton, weight, note)


def plan(
    ts: TransitionSystem,
    spec: Formula,
    engine: str = "auto",
    timeout: float | None = nusmv.DEFAULT_TIMEOUT,
    title: str = "plan",
    model: SmvModel | None = None,
    reservations: Reservations | None = None,
    weight: float = 1.0,
    task: TaskProgress | None = None,
    as_data: bool = False,
) -> Plan:
    """Synthesize a plan for ``ts`` that satisfies ``spec`` by model checking.

    Parameters
    ----------
    ts : TransitionSystem
        The robot's transition system.
    spec : Formula
        The LTL specification over the system's labels.
    engine : {"auto", "ltl", "shortest", "optimal"}
        Encoding, see the module documentation.
    timeout : float or None
        Time limit of the NuSMV check, in seconds.
    title : str
        Shown in the model's header comment.
    model : SmvModel, optional
        The model of ``build_model(ts, spec, engine, title, reservations)`` when the caller
        has it already.
    reservations : Reservations, optional
        Cells and moves other robots have claimed, step by step
        (:mod:`hri_formal.core.reservations`). The plan keeps out of them, waiting where it must,
        and ends in a cell no other robot enters later; it is the plan that is done
        earliest. Needs a reach / avoid / final-goal specification (the timed shortest
        encoding). The path then has one state per step, waits included.
    weight : float
        Weight of a loop move against a prefix move in the plan's cost (LOMAP's weighting;
        positive, default 1). The optimal engine minimises ``prefix moves + weight * loop
        moves``.
    task : TaskProgress, optional
        An LTL task part-way done, conjoined to ``spec``: the plan is the cheapest lasso
        from the automaton states the task has reached (not from its start), which meets
        an accepting state before its loop (:func:`~hri_formal.ltl.buchi.first_round`:
        it completes the round it is in). The history followed by the plan satisfies the
        task (checked by the evaluator); ``spec`` is checked on the plan alone. Needs
        the optimal engine (``auto`` chooses it).
    as_data : bool
        For a full grid system and a specification without reach goals (``init & G inv
        & F G final``, :func:`hri_formal.planning.grid_data.data_parts`) with the
        ``auto`` or ``shortest`` engine: ask a resident NuSMV worker that keeps the bare
        grid model loaded, sending the start, the cells and the reservations as data
        (:func:`hri_formal.checker.nusmv.grid_path`) instead of writing and reading a
        model with them. The same earliest plan, checked the same way; ``Plan.model`` is
        then the bare grid model. Any other question (or a ``task``) takes the text
        encoding.

    Returns
    -------
    Plan
        Verified against ``spec`` by the independent evaluator (and against the
        reservations by :func:`hri_formal.core.reservations.violations`).

    Raises
    ------
    NoPlanError
        When no path of ``ts`` satisfies ``spec``; the message says why where it can tell.
    SpecError
        When ``spec`` uses unknown propositions or does not fit the engine.
    CheckTimeout, ModelCheckerError
        When NuSMV runs out of time or fails.
    PlanVerificationError
        When the plan returned does not satisfy ``spec`` (a bug).

    Examples
    --------
    >>> from hri_formal import Workspace, grid_transition_system, parse
    >>> ts = grid_transition_system(Workspace(3, 3, obstacle_cells={(1, 1)}), (0, 0))
    >>> p = plan(ts, parse("F x2y2 & G !obstacle"))
    >>> p.moves, p.engine
    (4, 'shortest')
    """
    t0 = time.perf_counter()
    if as_data and model is None and task is None and engine in ("auto", "shortest"):
        parts = data_parts(ts, spec)
        if parts is not None:
            return _plan_data(ts, spec, parts, timeout, reservations, weight, t0)
    if model is None:
        model = build_model(ts, spec, engine, title, reservations, weight, task)
    if model.encoding == "optimal":
        assert model.target is not None
        loop_cost, prefix_cost = move_costs(weight)
        lasso = nusmv.cheapest_lasso(model.text, model.target, loop_cost, prefix_cost, timeout)
        if not lasso.found:
            if task is None or not task.history:
                whole = spec if task is None else conj([spec, task.formula])
                raise NoPlanError(explain_no_plan(ts, whole))
            raise NoPlanError(
                f"no path of the transition system satisfies {spec} and carries on "
                f"{task.formula} after the {len(task.history)} cell(s) visited"
            )
        path = tuple(model.decode(s) for s in lasso.states)
        loop_start = lasso.loop_start
        claimed = lasso.cost
        if (loop_start * prefix_cost + (len(path) - loop_start) * loop_cost) != claimed:
            raise PlanVerificationError(
                f"the cheapest lasso's cost {claimed} does not match its path {list(path)}"
            )
    elif model.encoding in ("shortest", "timed"):
        assert model.target is not None
        res = nusmv.shortest_path_to(
            model.text, model.target, timeout=timeout, interleave=model.interleave
        )
        if not res.found:
            raise NoPlanError(explain_no_plan(ts, spec, reservations))
        path = tuple(model.decode(s) for s in res.states)
        loop_start = len(path) - 1
    else:
        (result,) = nusmv.check_ltl(model.text, timeout=timeout, reorder=False)
        if result.holds:
            raise NoPlanError(explain_no_plan(ts, spec))
        assert result.states is not None and result.loop_start is not None
        path = tuple(model.decode(s) for s in result.states)
        loop_start = result.loop_start
    seconds = time.perf_counter() - t0
    out = Plan(path, loop_start, model.encoding, spec, seconds, model, weight, task)
    verify_plan(ts, out)
    if reservations is not None:
        broken = violations(out.path, reservations)
        if broken:
            raise PlanVerificationError(f"timed plan {list(out.path)}: {'; '.join(broken)}")
    return out


def _plan_data(
    ts: TransitionSystem,
    spec: Formula,
    parts: ReachAvoid,
    timeout: float | None,
    reservations: Reservations | None,
    weight: float,
    t0: float,
) -> Plan:
    """Plan by the data path of :func:`plan` (see its ``as_data``)."""
    check_propositions(ts, spec)
    move_costs(weight)
    assert ts.grid is not None
    model = resident_model(ts.grid)
    res = nusmv.grid_path(model.text, query_for(ts, parts, reservations), timeout)
    if not res.found:
        raise NoPlanError(explain_no_plan(ts, spec, reservations))
    path = tuple(model.decode(s) for s in res.states)
    engine = "shortest" if reservations is None else "timed"
    out = Plan(path, len(path) - 1, engine, spec, time.perf_counter() - t0, model, weight)
    verify_plan(ts, out)
    if reservations is not None:
        broken = violations(out.path, reservations)
        if broken:
            raise PlanVerificationError(f"timed plan {list(out.path)}: {'; '.join(broken)}")
    return out


def verify_plan(ts: TransitionSystem, p: Plan) -> None:
    """Check a plan against its system and specification; raise if it fails.

    Checks that the path starts in the initial state, that every step (including the one
    from the last state back to ``path[loop_start]``) is a transition, and that the lasso
    of labels satisfies ``p.spec`` by :func:`hri_formal.ltl.holds` (and, for a plan that
    carries a task on, that the task's history followed by the plan satisfies the task).

    Raises
    ------
    PlanVerificationError
    """
    if not p.path:
        raise PlanVerificationError("empty plan")
    if p.path[0] != ts.initial:
        raise PlanVerificationError(f"plan starts in {p.path[0]}, not in {ts.initial}")
    steps = list(zip(p.path, p.path[1:], strict=False)) + [(p.path[-1], p.path[p.loop_start])]
    for a, b in steps:
        if not ts.graph.has_edge(a, b):
            raise PlanVerificationError(f"plan moves from {a} to {b}, not a transition")
    if not holds(p.spec, p.lasso(ts)):
        raise PlanVerificationError(
            f"plan {list(p.path)} (loop from {p.loop_start}) violates {p.spec}"
        )
    if p.task is not None:
        word = p.lasso(ts)
        whole = Lasso(p.task.history + word.states, len(p.task.history) + word.loop_start)
        if not holds(p.task.formula, whole):
            raise PlanVerificationError(
                f"plan {list(p.path)} (loop from {p.loop_start}) after {len(p.task.history)} "
                f"cell(s) of history violates the task {p.task.formula}"
            )


def _fmt(state: Hashable) -> str:
    return str(list(state)) if isinstance(state, tuple) else str(state)


def _fmt_set(states: frozenset[Hashable], limit: int = 4) -> str:
    items = sorted(states, key=str)
    text = ", ".join(_fmt(s) for s in items[:limit])
    return text + (f" and {len(items) - limit} more" if len(items) > limit else "")


def explain_no_plan(
    ts: TransitionSystem, spec: Formula, reservations: Reservations | None = None
) -> str:
    """Return why no plan satisfies ``spec``, as far as a cheap graph search can tell.

    For reach / avoid / final-goal specifications, searches the states allowed by the
    invariants from the initial state and names the first goal out of reach. When every
    goal is reachable there, the other robots' ``reservations`` (if any) are to blame.
    """
    parts = reach_avoid_parts(spec)
    if parts is None:
        return f"no path of the transition system satisfies {spec}"
    why = _explain_pattern(ts, spec, parts)
    if why is not None:
        return why
    if reservations:
        return "the cells and moves other robots have reserved leave no way to the goals"
    return f"no single path visits every goal of {spec} (the goals are reachable one by one)"


def _explain_pattern(ts: TransitionSystem, spec: Formula, parts: ReachAvoid) -> str | None:
    """Return the first reason the graph search finds, or None if it finds none."""
    check_propositions(ts, spec)
    allowed_f = conj(parts.invariants)
    allowed = satisfying_states(ts, allowed_f)
    s0 = ts.initial
    if parts.initial != TRUE and s0 not in satisfying_states(ts, parts.initial):
        return f"the initial state {_fmt(s0)} does not satisfy {parts.initial}"
    if s0 not in allowed:
        return f"the initial state {_fmt(s0)} violates G ({allowed_f})"
    reachable = nx.descendants(ts.graph.subgraph(allowed), s0) | {s0}
    only_obstacles = parts.invariants == (Not(Prop("obstacle")),)
    how = "without crossing an obstacle" if only_obstacles else f"while keeping G ({allowed_f})"
    for r in parts.reach:
        region = satisfying_states(ts, r)
        if not region:
            return f"goal F {r}: no state satisfies {r}"
        if not region & allowed:
            if only_obstacles:
                return f"goal {r} ({_fmt_set(region)}) lies in an obstacle"
            where = _fmt_set(region)
            return f"goal {r}: every state where it holds ({where}) violates G ({allowed_f})"
        if not region & reachable:
            return f"goal {r} ({_fmt_set(region)}) cannot be reached from {_fmt(s0)} {how}"
    if parts.final:
        final_f = conj(parts.final)
        region = satisfying_states(ts, final_f) & allowed
        if not region:
            return (
                f"no state satisfies every final goal and the invariants: "
                f"F G ({final_f}) is impossible"
            )
        if not region & reachable:
            where = _fmt_set(region)
            return f"final goal {final_f} ({where}) cannot be reached from {_fmt(s0)} {how}"
    return None
