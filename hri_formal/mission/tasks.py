"""Robots' own LTL tasks in the mission: progress, loops, horizons and what is refused.

A robot's task is its ``spec`` conjoined with the scenario's (:func:`task_parts`): the
invariants ``G p`` (``p`` propositional) are kept afresh by every plan, as the goals'
``G !obstacle`` is; the rest (a patrol ``G F a & G F b``, a sequence
``F (a & F (b & F c))``, ``!b U a``, a response ``G (a -> F b)``, ...) is *tracked*:

- along the cells the robot has been through at every decision step, the mission keeps
  the states of the task's Büchi automaton that may read its current cell
  (:func:`advance_task`, with :func:`hri_formal.ltl.buchi.advance`);
- every plan carries the task on from there (:func:`task_progress`,
  :class:`~hri_formal.planning.single.TaskProgress`): replanning after an obstacle, a
  conflict or a human path keeps the task's progress, so a sequence does not restart;
  and a replan first tries to head for the region the old plan was heading for
  (:func:`heading`), so a patrol keeps its order (which ``G F a & G F b`` leaves open);
- the robot follows its plan's lasso (:func:`follow_lasso`): the prefix, then the loop
  again and again; each time it comes round to the loop's first cell it has completed
  one repetition (``loop_completed``), and after ``horizon`` repetitions (the scenario
  key, or ``hri run --horizon``) its task is done (``task_done``) and it stays where it
  is; without a horizon it goes on until ``max_steps``. A plan whose loop is a stay (the
  task is done for good, or kept by staying) ends the task once its prefix is done.
- a robot entering a cell where a proposition of its task holds is a ``task_visit``
  (counted, as a goal reached is, in the trust model's :math:`N_G`); the human planning
  switch treats the next such cell on its plan as its next goal.

:func:`check_tasks` refuses up front, as bad input, a task the mission cannot carry
out: one that counts steps with ``X`` (the collision protocol and the operator may hold
a robot still at any step), one over ``obstacle`` or ``risky`` other than in an
invariant (obstacles are known only once sensed), one no infinite run satisfies, and one
no path of the robot's grid satisfies on the map it starts with.
"""

from __future__ import annotations

from collections.abc import Hashable
from typing import cast

from hri_formal.core.transition import grid_transition_system
from hri_formal.core.workspace import OBSTACLE, RISKY, Cell
from hri_formal.errors import CheckTimeout, NoPlanError, ScenarioError
from hri_formal.ltl.ast import TRUE, And, Formula, Globally, Next, Not, Prop, Until, conj, disj
from hri_formal.ltl.buchi import advance
from hri_formal.mission.state import MissionState, RobotState, TaskState
from hri_formal.planning.single import TaskProgress, plan, task_automaton
from hri_formal.scenario.model import Goal, Robot, Scenario

__all__ = [
    "conjuncts",
    "task_parts",
    "check_tasks",
    "start_task",
    "advance_task",
    "task_progress",
    "follow_lasso",
    "popped",
    "task_done",
    "task_target",
    "heading",
    "task_cells",
]


def conjuncts(formula: Formula) -> list[Formula]:
    """Return the top-level conjuncts of ``formula`` (``true`` has none)."""
    if formula == TRUE:
        return []
    if isinstance(formula, And):
        return [c for a in formula.args for c in conjuncts(a)]
    return [formula]


def task_parts(scenario: Scenario, robot: Robot) -> tuple[Formula, Formula]:
    """Return a robot's (invariants, tracked task) from its ``spec`` and the scenario's.

    The invariants are the conjuncts ``G p`` with ``p`` propositional; the task is the
    conjunction of the others (``true`` when there is none).
    """
    keep: list[Formula] = []
    track: list[Formula] = []
    for part in conjuncts(robot.spec) + conjuncts(scenario.spec):
        invariant = isinstance(part, Globally) and part.arg.is_propositional()
        (keep if invariant else track).append(part)
    return conj(keep), conj(track)


def _key(scenario: Scenario, robot: Robot, part: Formula) -> str:
    i = [r.id for r in scenario.robots].index(robot.id)
    mine = set(conjuncts(robot.spec))
    return f"robots[{i}].spec" if any(c in mine for c in conjuncts(part)) else "spec"


def check_tasks(scenario: Scenario, timeout: float | None = 60.0) -> None:
    """Refuse a task the mission cannot carry out (see the module documentation).

    Raises
    ------
    ScenarioError
        Naming the scenario file, the key (``robots[i].spec`` or ``spec``) and what is
        not supported.
    """
    for robot in scenario.robots:
        keep, task = task_parts(scenario, robot)
        if task == TRUE:
            continue
        for part in conjuncts(task):
            key = _key(scenario, robot, part)
            if any(isinstance(f, Next) for f in part.subformulas()):
                raise ScenarioError(
                    f"robot {robot.id}'s task {part} uses X (next): the mission may hold a "
                    "robot still at any decision step (the collision protocol's waits, the "
                    "operator's answers), so it cannot keep a task that counts steps; "
                    "use F, G and U",
                    scenario.source,
                    key,
                )
            seen = sorted(part.propositions() & {OBSTACLE, RISKY})
            if seen:
                raise ScenarioError(
                    f"robot {robot.id}'s task {part} uses {', '.join(seen)} outside an "
                    "invariant G p: the mission knows obstacles only once they are sensed, "
                    "so a task may name them only as G p",
                    scenario.source,
                    key,
                )
        key = _key(scenario, robot, task)
        whole = conj([keep, task])
        if not task_automaton(whole).accepting:
            raise ScenarioError(
                f"robot {robot.id}'s task {whole} is unsatisfiable: no run satisfies it",
                scenario.source,
                key,
            )
        _check_start_map(scenario, robot, keep, task, key, timeout)


def _check_start_map(
    scenario: Scenario,
    robot: Robot,
    keep: Formula,
    task: Formula,
    key: str,
    timeout: float | None,
) -> None:
    ws = scenario.workspace
    if not scenario.obstacles_known:
        ws = ws.with_obstacles()
    ts = grid_transition_system(ws, robot.start, scenario.connectivity)
    try:
        plan(
            ts,
            conj([Globally(Not(Prop(OBSTACLE))), keep]),
            "auto",
            timeout,
            title=f"mission {scenario.name}, {robot.id}: can the task be carried out",
            task=TaskProgress(task),
        )
    except NoPlanError as exc:
        known = "all obstacles known" if scenario.obstacles_known else "no obstacle known yet"
        raise ScenarioError(
            f"robot {robot.id}'s task {conj([keep, task])} cannot be carried out: no path "
            "of its grid "
            f"from {list(robot.start)} satisfies it on the map it starts with ({known}): "
            f"{exc.reason}",
            scenario.source,
            key,
        ) from None
    except CheckTimeout:
        return  # undecided in time: the mission will find out


def start_task(m: MissionState, rb: RobotState) -> None:
    """Give ``rb`` its task state (none when its task is ``true``)."""
    _, task = task_parts(m.scenario, rb.spec)
    if task != TRUE:
        rb.task = TaskState(task, task_automaton(task).initial)


def _decision_cell(m: MissionState, rid: str, k: int) -> Cell:
    row = m.log.robots[rid].cells[k * m.scenario.protocol.steps_per_move]
    return (int(row[1]), int(row[2]))


def _props(task: TaskState) -> frozenset[str]:
    return task.formula.propositions() - {OBSTACLE, RISKY}


def _current(m: MissionState) -> int:
    """Return the index of the last decision cell recorded (the robots' current cells)."""
    return m.step // m.scenario.protocol.steps_per_move


def _catch_up(m: MissionState, task: TaskState, rid: str) -> None:
    """Read the decision cells before the current one that the task has not read yet."""
    aut = task_automaton(task.formula)
    while task.read < _current(m):
        cell = _decision_cell(m, rid, task.read)
        task.states = advance(aut, task.states, m.ws.labels(cell))
        task.read += 1


def advance_task(m: MissionState, rb: RobotState) -> None:
    """After a move: read the decision cells the task has not read, up to the current one.

    Also ends a loop repetition that the robot left (a human path, a joint plan), and
    records a ``task_visit`` when the robot entered a cell where one of the task's
    propositions holds that did not hold in the cell before.
    """
    task = rb.task
    if task is None:
        return
    ps = rb.plan
    if rb.motion.mode != "robot" or ps.group:
        ps.loop_left = ps.loop_since = None
    _catch_up(m, task, rb.id)
    k = _current(m)
    if k == 0:
        return
    here, before = _decision_cell(m, rb.id, k), _decision_cell(m, rb.id, k - 1)
    new = (m.ws.labels(here) - m.ws.labels(before)) & _props(task)
    if new:
        rb.counters.goals_reached += 1
        m.event(rb.id, "task_visit", props=sorted(new), cell=list(here), loop=task.loops + 1)


def task_progress(m: MissionState, rb: RobotState) -> TaskProgress:
    """Return the task carried on from ``rb``'s current cell (history and automaton states)."""
    task = rb.task
    assert task is not None
    _catch_up(m, task, rb.id)
    history = tuple(
        frozenset(m.ws.labels(_decision_cell(m, rb.id, j))) for j in range(task.read)
    )
    return TaskProgress(task.formula, history, task.states)


def follow_lasso(m: MissionState, rb: RobotState, path: list[Cell], loop_start: int) -> None:
    """Set ``rb``'s plan to a lasso from its cell (``path[0]``): the prefix, then the loop.

    ``cells`` holds the rest of the prefix and at least one repetition of the loop; the
    loop is appended again whenever the robot comes round (:func:`popped`). A loop of one
    move (staying in the last cell) parks the robot there.
    """
    ps = rb.plan
    task = rb.task
    assert task is not None
    horizon = m.scenario.horizon
    loop = list(path[loop_start:])
    done = horizon is not None and task.loops >= horizon
    if len(loop) == 1 or done:
        ps.cells = list(path[1 : loop_start + 1])
        ps.loop, ps.loop_left, ps.loop_since, ps.parked = [], None, None, True
        if not ps.cells:  # already where it stays
            m.event(rb.id, "task_done", how="parked", loops=task.loops, cell=list(path[0]))
        return
    ps.cells = list(path[1:]) + loop
    ps.loop, ps.parked = loop, False
    if loop_start == 0:  # it is at the loop's first cell now
        ps.loop_since, ps.loop_left = task.read, len(loop)
    else:
        ps.loop_since, ps.loop_left = None, loop_start


def popped(m: MissionState, rb: RobotState) -> None:
    """After ``rb`` moved on along its plan (a cell taken off ``cells``): count its loops.

    Arriving at the loop's first cell completes a repetition (``loop_completed``, with
    the decision steps ``start`` (included) to ``end`` (excluded) it spans); after
    ``horizon`` of them the task is done (``task_done``) and the robot stays.
    """
    task = rb.task
    ps = rb.plan
    if task is None:
        return
    if ps.parked and not ps.cells:
        m.event(rb.id, "task_done", how="parked", loops=task.loops, cell=list(rb.motion.cell))
        return
    if ps.loop_left is None:
        return
    ps.loop_left -= 1
    if ps.loop_left > 0:
        return
    if ps.loop_since is not None:
        task.loops += 1
        m.event(
            rb.id,
            "loop_completed",
            loop=task.loops,
            start=ps.loop_since,
            end=_current(m),
            moves=len(ps.loop),
        )
    ps.loop_since, ps.loop_left = _current(m), len(ps.loop)
    horizon = m.scenario.horizon
    if horizon is not None and task.loops >= horizon:
        ps.cells, ps.loop, ps.loop_left, ps.loop_since, ps.parked = [], [], None, None, True
        m.event(rb.id, "task_done", how="horizon", loops=task.loops, cell=list(rb.motion.cell))
        return
    if len(ps.cells) < len(ps.loop) + m.scenario.protocol.lookahead:
        ps.cells.extend(ps.loop)


def task_done(m: MissionState, rb: RobotState) -> bool:
    """Return True when ``rb`` has no task, or it is done (``horizon`` loops, or parked)."""
    task = rb.task
    if task is None:
        return True
    horizon = m.scenario.horizon
    if horizon is not None and task.loops >= horizon:
        return True
    ps = rb.plan
    return rb.motion.mode == "robot" and ps.parked and not ps.cells and not ps.needs_plan


def _goal_of(m: MissionState, prop: str) -> Goal:
    return Goal(prop, m.ws.label_cells(prop))


def task_target(m: MissionState, rb: RobotState) -> tuple[Goal, Cell, int] | None:
    """Return the next cell on ``rb``'s plan where its task advances, as a goal, and the moves.

    That is the first cell of the plan where one of the task's propositions holds that
    does not hold where the robot is (the human planning switch's next goal). The plan
    carries the task's progress on, so this is where it is heading next (the tracked
    automaton states cannot tell: the translation's runs may also count a visit later).
    """
    task = rb.task
    if task is None:
        return None
    props = _props(task)
    here = m.ws.labels(rb.motion.cell)
    for i, c in enumerate(rb.plan.cells):
        new = sorted((m.ws.labels(c) - here) & props)
        if new:
            return _goal_of(m, new[0]), c, i + 1
    return None


def heading(m: MissionState, rb: RobotState) -> Formula | None:
    """Return "the region it was heading for first", for a robot about to replan, or None.

    That is ``!(o1 | o2 | ...) U t``: the next cell of its plan where its task advances
    (:func:`task_target`) holds ``t``, and the robot enters no cell of its task's other
    propositions ``o1, o2, ...`` before it. A replan tries this first, so a patrol keeps
    its order (LTL's ``G F a & G F b`` leaves the order open, and from a point half way
    the cheapest plan may go back to the region just visited).
    """
    target = task_target(m, rb) if rb.plan.cells and not rb.plan.group else None
    if target is None:
        return None
    goal = target[0]
    assert rb.task is not None
    others = sorted(_props(rb.task) - {goal.prop})
    return Until(Not(disj([Prop(o) for o in others])), Prop(goal.prop))


def task_cells(m: MissionState, rb: RobotState) -> list[Cell]:
    """Return the cells where the propositions of ``rb``'s task hold (to plan around)."""
    task = rb.task
    if task is None:
        return []
    out: set[Hashable] = set()
    for p in _props(task):
        out |= _goal_of(m, p).cells
    return sorted(cast("set[Cell]", out))
