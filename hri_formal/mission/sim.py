"""The multi-robot ISR mission loop (thesis sections 4.2-4.5).

A team of robots, supervised and possibly assisted by one human operator, must reach a
set of goals in a workspace whose obstacles they discover as they go. Time advances in
*decision steps*; in each one:

1. **Sense.** Each robot senses the true obstacles within its ``sensor_range`` (each new
   one is an ``obstacle_detected`` event and counts for trust, eq. 4.4).
2. **Communicate.** Robots within ``comm_range`` of each other merge their obstacle maps
   and see each other's plans (:math:`\\pi^c`).
3. **Plan.** A robot in robot-planning mode (re)plans with the model checker when it has
   no plan for its remaining goals or when a known obstacle now lies on its plan (Lemma 1:
   every plan ends by reaching its goals or by discovering an obstacle). It plans over a
   local sub-space around its cell, its goals and the obstacles it knows (the full map
   when that fails), with :func:`hri_formal.planning.single.plan`.
4. **Human planning switch** (section 4.4). When the operator is free, a robot trusted
   at least ``operator.consent_threshold`` whose next goal the operator can reach in
   ``operator.min_gain`` fewer moves through a gap between obstacles (the path crosses a
   ``risky`` cell of the robot's map) asks for a human plan; the operator takes the most
   trusted such robot (``human_plan_start``). The path keeps a clearance
   ``operator.clearance * P_H`` from the obstacles the robots have reported. The operator plans
   once per request: obstacles sensed later do not change the path, which is what makes
   it risky.
5. **Collision avoidance** (section 4.3.1) by :func:`hri_formal.mission.protocol.resolve`:
   crossing robots wait for the one with the right of way; head-on, the lower-priority one
   replans around the other; a robot that waits or replans on the same conflict more than
   ``protocol.wait_bound`` / ``protocol.replan_bound`` times goes, with the robots it
   gives way to, to the human *supervisor*, who plans for them jointly
   (:func:`hri_formal.planning.single.plan_joint`, a centralized model of just those robots).
6. **Move.** ``protocol.steps_per_move`` simulation steps of :math:`\\dot x = u` (eq. 4.1)
   under the LQR law towards the midpoint of the next cell (robot mode) or the point one
   cell further along the human path (human mode). Every step checks the bisimulation
   property: a robot is only ever in its cell or the cell(s) its move names, else
   :class:`~hri_formal.errors.SimulationError`. Under a human plan, a robot that comes
   within ``operator.release_distance`` of a true obstacle stops, goes back to its
   previous cell and returns to robot planning: a ``fault`` (eq. 4.7), which lowers trust
   and triggers a re-assignment of the goals.
7. **Trust** (eqs. 4.3-4.7) of every robot and the operator's utilization are updated.

Goals are assigned by trust (:mod:`hri_formal.mission.assign`) at the start and after every
fault; each assignment is checked with the contract obligations of
:mod:`hri_formal.contracts` on the map the team knows before it is used.

The mission ends when every goal has been reached and every robot with final goals is in
them, or after ``max_steps`` simulation steps. Everything random is seeded by the
scenario's ``seed`` (the mission itself is deterministic).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Hashable
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np

from hri_formal.core.reservations import Reservations, from_paths, violations
from hri_formal.core.transition import (
    TransitionSystem,
    distances,
    grid_transition_system,
    local_subsystem,
)
from hri_formal.core.workspace import OBSTACLE, Cell, Workspace, cell_prop
from hri_formal.errors import CheckTimeout, NoPlanError, ScenarioError, SimulationError
from hri_formal.ltl.ast import Formula, Globally, Not, Prop, conj
from hri_formal.ltl.patterns import mission_spec, reach_avoid_parts
from hri_formal.mission.assign import trust_assignment
from hri_formal.mission.human import HumanPath, plan_human_path
from hri_formal.mission.kinematics import LqrLaw, lqr_law
from hri_formal.mission.protocol import Intent, resolve
from hri_formal.mission.sensing import (
    Obstacle,
    ObstacleIndex,
    known_workspace,
    obstacles_of,
    sensed,
)
from hri_formal.mission.trust import TrustModel, human_performance, utilization
from hri_formal.planning.joint import plan_joint
from hri_formal.planning.single import plan
from hri_formal.scenario.model import Goal, Robot, Scenario

__all__ = ["MissionLog", "RobotLog", "run_mission"]

_LOOKAHEAD = 3


@dataclass
class RobotLog:
    """What was recorded of one robot.

    Attributes
    ----------
    cells : list of [step, x, y]
        The cell the robot is in at every simulation step.
    trajectory : list of [time, x, y]
        Its position in metres at every simulation step.
    trust : list of [step, trust]
        Trust at every decision step.
    goals_reached : list of goal JSON values
        In the order reached.
    propositions : list of [step, c, o, u]
        :math:`\\pi^c`, :math:`\\pi^o`, :math:`\\pi^u` at every decision step.
    modes : list of [step, mode]
        ``robot``, ``human``, ``returning`` or ``done`` whenever it changes.
    """

    cells: list[list[int]] = field(default_factory=list)
    trajectory: list[list[float]] = field(default_factory=list)
    trust: list[list[float]] = field(default_factory=list)
    goals_reached: list[Any] = field(default_factory=list)
    propositions: list[list[Any]] = field(default_factory=list)
    modes: list[list[Any]] = field(default_factory=list)


@dataclass
class MissionLog:
    """The record of a mission run (turned into ``run.json`` by :mod:`.report`).

    Attributes
    ----------
    scenario : Scenario
    steps : int
        Simulation steps run.
    decisions : int
        Decision steps run.
    robots : dict of robot id to RobotLog
    events : list of dict
        ``{"step", "robot", "type", ...}``.
    assignments : list of dict
        ``{"step", "goals": {robot: [goal, ...]}, "verified": bool}``.
    utilization : list of [step, gamma]
    finished : bool
        Whether every goal was reached before ``max_steps``.
    seconds : float
        Wall time (not written to ``run.json``, which depends only on the inputs).
    seed : int
        The seed the run used.
    """

    scenario: Scenario
    steps: int = 0
    decisions: int = 0
    robots: dict[str, RobotLog] = field(default_factory=dict)
    events: list[dict[str, Any]] = field(default_factory=list)
    assignments: list[dict[str, Any]] = field(default_factory=list)
    utilization: list[list[float]] = field(default_factory=list)
    finished: bool = False
    seconds: float = 0.0
    seed: int = 0


@dataclass
class _Robot:
    spec: Robot
    pos: np.ndarray
    cell: Cell
    known: set[int] = field(default_factory=set)
    plan: list[Cell] = field(default_factory=list)
    mode: str = "robot"
    human: HumanPath | None = None
    human_s: float = 0.0
    return_cell: Cell | None = None
    return_s: float = 0.0
    team_goals: list[Goal] = field(default_factory=list)
    team_finals: list[Goal] = field(default_factory=list)
    obstacles_detected: int = 0
    goals_reached: int = 0
    faults: int = 0
    waits: int = 0
    replans_on_conflict: int = 0
    retry_at: int = 0
    group: frozenset[str] = frozenset()
    needs_plan: bool = True
    no_plan_reason: str | None = None
    human_tried: set[tuple[Any, ...]] = field(default_factory=set)
    around_others: bool = True
    given_up: set[str] = field(default_factory=set)

    @property
    def id(self) -> str:
        return self.spec.id


class _Mission:
    def __init__(self, scenario: Scenario, seed: int | None, timeout: float | None):
        if scenario.connectivity != 4:
            raise ScenarioError(
                "the mission loop moves robots through cell sides: use connectivity 4",
                scenario.source,
                "workspace.connectivity",
            )
        self.sc = scenario
        self.ws = scenario.workspace
        self.seed = scenario.seed if seed is None else seed
        self.timeout = timeout
        self.truth: tuple[Obstacle, ...] = obstacles_of(self.ws)
        self.index = ObstacleIndex(self.truth)
        self.law: LqrLaw = lqr_law(scenario.dt)
        self.robots: dict[str, _Robot] = {}
        for r in scenario.robots:
            rb = _Robot(r, np.array(self.ws.center(r.start), dtype=float), r.start)
            if scenario.obstacles_known:
                rb.known = {o.index for o in self.truth}
            self.robots[r.id] = rb
        self.order = [r.id for r in scenario.robots]
        self.by_priority = sorted(self.order, key=lambda r: (-self.robots[r].spec.priority, r))
        self.trust = TrustModel(scenario.trust, {r.id: r.initial_trust for r in scenario.robots})
        self.gamma = 0.0
        self.operator_with: str | None = None
        self.reached: dict[str, str] = {}  # goal prop -> robot that reached it
        self.log = MissionLog(scenario, robots={r: RobotLog() for r in self.order}, seed=self.seed)
        self.step = 0
        self.k = 0
        self.faulted: list[str] = []
        self._ws_cache: dict[frozenset[int], Workspace] = {}
        self._ts_cache: dict[int, TransitionSystem] = {}
        self._to_goal: dict[tuple[int, frozenset[Cell]], dict[Hashable, int]] = {}

    # -- bookkeeping ------------------------------------------------------------------------
    def event(self, robot: str | None, kind: str, **data: Any) -> None:
        entry: dict[str, Any] = {"step": self.step, "decision": self.k, "robot": robot}
        entry["type"] = kind
        entry.update(data)
        self.log.events.append(entry)

    def set_mode(self, rb: _Robot, mode: str) -> None:
        if rb.mode != mode or not self.log.robots[rb.id].modes:
            rb.mode = mode
            self.log.robots[rb.id].modes.append([self.step, mode])

    def known_ws(self, rb: _Robot | None = None) -> Workspace:
        ids = rb.known if rb is not None else set().union(*(r.known for r in self.robots.values()))
        key = frozenset(ids)
        ws = self._ws_cache.get(key)
        if ws is None:
            ws = known_workspace(self.ws, [self.truth[i] for i in sorted(ids)])
            self._ws_cache[key] = ws
        return ws

    def grid(self, ws: Workspace, start: Cell) -> TransitionSystem:
        """Return the grid system of a map (cached per map), starting in ``start``."""
        ts = self._ts_cache.get(id(ws))
        if ts is None:
            ts = grid_transition_system(ws, start)
            self._ts_cache[id(ws)] = ts
        return ts.with_initial(start)

    # -- goals --------------------------------------------------------------------------------
    def remaining(self, goals: list[Goal] | tuple[Goal, ...]) -> list[Goal]:
        return [g for g in goals if g.prop not in self.reached]

    def reach_goals(self, rb: _Robot) -> list[Goal]:
        goals = self.remaining(list(rb.spec.goals) + rb.team_goals)
        return [g for g in goals if g.prop not in rb.given_up]

    def final_goals(self, rb: _Robot) -> list[Goal]:
        goals = list(rb.spec.final_goals) + rb.team_finals
        return [g for g in goals if g.prop not in rb.given_up]

    def give_up_unreachable(self, rb: _Robot) -> bool:
        """Drop the goals ``rb`` cannot reach on its map; return True if it dropped any.

        A robot's map holds only obstacles that are really there, so a goal it cannot reach
        on it (walled in, or in another part of the workspace) it cannot reach at all. The
        robot then plans for the others (``goal_unreachable`` event); the goal stays
        unreached, and the mission ends when nothing else is left to do.
        """
        ws = self.known_ws(rb)
        dropped = False
        for g in self.reach_goals(rb) + self.final_goals(rb):
            if self.distance(ws, rb.cell, g) == math.inf:
                rb.given_up.add(g.prop)
                dropped = True
                self.event(
                    rb.id,
                    "goal_unreachable",
                    goal=g.to_json(),
                    reason=f"no path from {list(rb.cell)} on the obstacles it knows",
                )
        return dropped

    def settled(self, rb: _Robot) -> bool:
        if self.reach_goals(rb):
            return False
        return all(rb.cell in g.cells for g in self.final_goals(rb))

    def all_done(self) -> bool:
        """Return True when nothing is left to do.

        That is: every team goal reached or given up by the robot that has it, and every
        robot settled.
        """
        given_up = {
            g.prop for rb in self.robots.values() for g in rb.team_goals if g.prop in rb.given_up
        }
        team = [g.prop for g in self.sc.goals]
        return all(p in self.reached or p in given_up for p in team) and all(
            self.settled(rb) for rb in self.robots.values()
        )

    def all_reached(self) -> bool:
        """Return True when every goal has been reached and every final goal is held."""
        return self.all_done() and not any(rb.given_up for rb in self.robots.values())

    def check_goals(self, rb: _Robot) -> None:
        for g in list(rb.spec.goals) + rb.team_goals + list(self.sc.goals):
            if g.prop in self.reached or rb.cell not in g.cells:
                continue
            self.reached[g.prop] = rb.id
            rb.goals_reached += 1
            self.log.robots[rb.id].goals_reached.append(g.to_json())
            self.event(rb.id, "goal_reached", goal=g.to_json(), cell=list(rb.cell))

    # -- assignment ---------------------------------------------------------------------------
    def planning_cell(self, rb: _Robot) -> Cell:
        """Where ``rb`` will next plan from: its cell, or the end of its return or human path."""
        if rb.mode == "returning" and rb.return_cell is not None:
            return rb.return_cell
        if rb.mode == "human" and rb.human is not None:
            return rb.human.cells[-1]
        return rb.cell

    def distance(self, ws: Workspace, start: Cell, g: Goal) -> float:
        """Fewest moves from ``start`` to a cell of ``g`` over the free cells of ``ws``."""
        free = ws.free_cells
        if start not in free:  # e.g. a robot stopped in a cell it found blocked
            lengths = distances(self.grid(ws, start), [start], free | {start})
            return min((lengths.get(c, math.inf) for c in g.cells), default=math.inf)
        key = (id(ws), g.cells)
        to_goal = self._to_goal.get(key)
        if to_goal is None:  # moves are reversible: one search from the goal serves all
            to_goal = distances(self.grid(ws, start), g.cells, free)
            self._to_goal[key] = to_goal
        return float(to_goal.get(start, math.inf))

    def assign(self, reason: str) -> None:
        goals = [g for g in self.sc.goals if g.prop not in self.reached]
        finals = list(self.sc.final_goals)
        ws = self.known_ws()
        if self.k == 0 and self.sc.assignment is not None:
            given = {rid: tuple(self.sc.assignment.get(rid, ())) for rid in self.order}
            final_props = {g.prop for g in finals}
            asg = {
                rid: tuple(g for g in gs if g.prop not in final_props) for rid, gs in given.items()
            }
            fin = {rid: tuple(g for g in gs if g.prop in final_props) for rid, gs in given.items()}
        else:
            trust = {rid: self.trust.trust(rid) for rid in self.order}
            both = trust_assignment(
                goals,
                finals,
                trust,
                lambda rid, g: self.distance(ws, self.planning_cell(self.robots[rid]), g),
                self.order,
            )
            final_props = {g.prop for g in finals}
            asg = {
                rid: tuple(g for g in gs if g.prop not in final_props) for rid, gs in both.items()
            }
            fin = {rid: tuple(g for g in gs if g.prop in final_props) for rid, gs in both.items()}
        verified, detail = self.verify_assignment(ws, asg, fin)
        changed = False
        for rid, rb in self.robots.items():
            new_goals, new_finals = list(asg.get(rid, ())), list(fin.get(rid, ()))
            if [g.prop for g in new_goals] != [g.prop for g in rb.team_goals] or [
                g.prop for g in new_finals
            ] != [g.prop for g in rb.team_finals]:
                changed = True
                rb.needs_plan = True
            rb.team_goals, rb.team_finals = new_goals, new_finals
        goals_json = {
            rid: [g.to_json() for g in asg.get(rid, ()) + fin.get(rid, ())] for rid in self.order
        }
        self.log.assignments.append(
            {
                "step": self.step,
                "reason": reason,
                "goals": goals_json,
                "verified": verified,
                "obligations": detail,
            }
        )
        if self.k > 0 or reason != "start":
            self.event(
                None,
                "reassignment",
                reason=reason,
                goals=goals_json,
                changed=changed,
                verified=verified,
            )

    def verify_assignment(
        self,
        ws: Workspace,
        asg: dict[str, tuple[Goal, ...]],
        fin: dict[str, tuple[Goal, ...]],
    ) -> tuple[bool, str]:
        """Check the contract obligations of an assignment on the map the team knows.

        With no team goal there is nothing to assign (each robot has only its own goals, as
        in a plain path-finding problem) and no check is made.
        """
        from hri_formal.contracts.decomposition import check_obligations, decompose

        if not self.sc.goals and not self.sc.final_goals:
            return True, "no team goal to assign"

        robots = tuple(
            dataclasses.replace(
                rb.spec,
                start=self.planning_cell(rb),
                goals=tuple(self.remaining(rb.spec.goals)),
            )
            for rb in (self.robots[rid] for rid in self.order)
        )
        goals = tuple(g for g in self.sc.goals if g.prop not in self.reached)
        team = {rid: asg.get(rid, ()) + fin.get(rid, ()) for rid in self.order}
        sub = dataclasses.replace(
            self.sc,
            workspace=ws,
            robots=robots,
            goals=goals,
            assignment=team,
        )
        try:
            verification = check_obligations(decompose(sub, team), self.timeout)
        except CheckTimeout as exc:
            return False, f"unknown: {exc}"
        failed = [f"{o.name}: {o.detail}" for o in verification.failed()]
        return verification.all_hold, "; ".join(failed) if failed else "all obligations hold"

    # -- planning -----------------------------------------------------------------------------
    def spec_for(self, rb: _Robot, blocked: frozenset[Cell] = frozenset()) -> Formula:
        extra = [Not(Prop(cell_prop(c))) for c in sorted(blocked) if self.ws.contains(c)]
        return conj(
            [
                mission_spec(
                    goals=[g.prop for g in self.reach_goals(rb)],
                    final_goals=[g.prop for g in self.final_goals(rb)],
                    obstacles=[OBSTACLE],
                ),
                *[Globally(e) for e in extra],
                self.sc.spec,
            ]
        )

    def reservations_for(
        self, rb: _Robot, wary: tuple[str, ...] = ()
    ) -> tuple[Reservations, Reservations]:
        """Return the cells and moves the robots within ``rb``'s range have claimed.

        A robot in robot mode with a plan claims its plan step by step and then its last
        cell for ever (it stays there until it plans again); one that has no plan claims its
        cell for ever; one that is about to plan in this step (it will plan around ``rb``)
        claims only, if its one goal left is a final cell, that cell from the earliest step
        it can get there. A robot on a human path or returning claims its cell for the
        look-ahead. The robots in ``wary`` (those ``rb`` is in conflict with) may be running
        late: their plans are also claimed one step later.

        Returns
        -------
        (Reservations, Reservations)
            The claims with, and without, the goals of the robots about to plan.
        """
        paths: list[list[Cell]] = []
        parked: list[bool] = []
        arriving: dict[Hashable, int] = {}
        for oid in self.order:
            o = self.robots[oid]
            if oid == rb.id or not self.in_range(rb.id, oid):
                continue
            if o.mode != "robot":
                paths.append([o.cell] * (_LOOKAHEAD + 2))
                parked.append(False)
                continue
            if o.needs_plan:
                goal = self.anticipated_goal(o)
                if goal is not None and goal[0] != rb.cell:
                    cell, eta = goal
                    arriving[cell] = min(arriving.get(cell, eta), eta)
                continue
            path = [o.cell, *o.plan]
            paths.append(path)
            parked.append(True)
            if oid in wary:  # the same plan one step late
                paths.append([o.cell, *path])
                parked.append(True)
        plain = from_paths(paths, parked)
        return (from_paths(paths, parked, arriving) if arriving else plain), plain

    def anticipated_goal(self, rb: _Robot) -> tuple[Cell, int] | None:
        """Return where and from when a robot about to plan will stay for good, if known.

        That is, for a robot whose only goal left is one final cell: the cell and the
        earliest step it can be there (its distance on its map); else None.
        """
        finals = self.final_goals(rb)
        if self.reach_goals(rb) or len(finals) != 1 or len(finals[0].cells) != 1:
            return None
        (cell,) = finals[0].cells
        eta = self.distance(self.known_ws(rb), rb.cell, finals[0])
        return (cell, int(eta)) if 0 < eta < math.inf else None

    def replan(
        self,
        rb: _Robot,
        reason: str,
        blocked: frozenset[Cell] = frozenset(),
        wary: tuple[str, ...] = (),
        give_way: bool = False,
    ) -> bool:
        """Plan ``rb``'s remaining goals on its map, around the plans of the robots in range.

        First with the other robots' plans as reservations (:meth:`reservations_for`), so
        that ``rb`` waits for a robot to pass rather than going round it; if no such plan
        exists, with the ``blocked`` cells avoided for ever instead (the other robots are
        then left to the collision protocol). On failure with ``blocked`` cells (a
        conflict), the old plan is kept. A robot that has reached its goals stays put,
        unless it is to ``give_way`` (to a robot whose plan runs through its cell).
        """
        if rb.group:
            self.dissolve(rb.group)
        if not give_way and not self.reach_goals(rb) and self.settled(rb):
            rb.plan, rb.needs_plan, rb.around_others = [], False, True
            return True
        ws = self.known_ws(rb)
        full = self.grid(ws, rb.cell)
        around = [c for g in self.reach_goals(rb) + self.final_goals(rb) for c in g.cells]
        around += [c for i in rb.known for c in self.truth[i].cells]
        local = local_subsystem(full, around, self.sc.protocol.local_margin)
        systems = [local, full] if local is not full else [full]
        res, plain = self.reservations_for(rb, wary)
        spec = self.spec_for(rb)
        attempts: list[tuple[TransitionSystem, Formula, Reservations | None]] = []
        if res and reach_avoid_parts(spec) is not None:
            attempts += [(ts, spec, res) for ts in systems]
            if plain != res:  # without the goals of the robots yet to plan
                attempts.append((full, spec, plain))
        spec_blocked = self.spec_for(rb, blocked)
        attempts += [(ts, spec_blocked, None) for ts in systems]
        error: str | None = None
        for ts, f, r in attempts:
            try:
                p = plan(
                    ts,
                    f,
                    "auto",
                    self.timeout,
                    title=f"mission {self.sc.name}, {rb.id}",
                    reservations=r,
                )
            except NoPlanError as exc:
                if r is None:  # the reason without reservations is the one to report
                    error = exc.reason
                continue
            cells = [cast(Cell, c) for c in p.path]
            rb.plan = cells[1 : p.loop_start + 1] if p.loop_start > 0 else []
            if p.loop_start + 1 < len(cells):  # an LTL loop: go round it once, then replan
                rb.plan = cells[1:]
            rb.needs_plan = False
            rb.no_plan_reason = None
            rb.around_others = r is not None or not res
            self.event(
                rb.id,
                "replan",
                reason=reason,
                moves=p.moves,
                engine=p.engine,
                cells=ts.graph.number_of_nodes(),
            )
            return True
        if blocked:
            self.event(rb.id, "no_plan", reason=f"{reason}: {error}", kept_plan=True)
            return False
        if self.give_up_unreachable(rb):
            return self.replan(rb, reason, give_way=give_way)
        rb.plan, rb.needs_plan = [], False
        rb.retry_at = self.k + 5
        if rb.no_plan_reason != error:
            self.event(rb.id, "no_plan", reason=error)
        rb.no_plan_reason = error
        return False

    def plan_round(self) -> None:
        """(Re)plan the robots that need it, in priority order.

        Each plans around the plans of the robots in range (those that planned before it
        in this step too). A robot that finds no plan around the others plans without them;
        the robots in range whose plans its new plan crosses (a settled robot sitting on it
        included) then plan again around it, each at most once per step: they give way.

        When several robots plan in one step (at the start, typically) and some find no plan
        around the others, the step's planning is done again with those robots first, up to
        ``protocol.planning_rounds`` times; the round with the fewest such robots is kept.
        """
        order = list(self.by_priority)
        before = self._planning_state()
        n_events = len(self.log.events)
        best: tuple[int, dict[str, tuple[Any, ...]], list[dict[str, Any]]] | None = None
        for attempt in range(self.sc.protocol.planning_rounds):
            if attempt:
                self._restore_planning_state(before)
                del self.log.events[n_events:]
            planned, alone = self._plan_in_order(order)
            if best is None or len(alone) < best[0]:
                best = (len(alone), self._planning_state(), self.log.events[n_events:])
            if not alone or len(planned) < 2:
                break
            order = [r for r in order if r in alone] + [r for r in order if r not in alone]
        assert best is not None
        self._restore_planning_state(best[1])
        self.log.events[n_events:] = best[2]

    def _planning_state(self) -> dict[str, tuple[Any, ...]]:
        """Return what planning changes of every robot (to try another planning order)."""
        return {
            rid: (
                list(rb.plan),
                rb.needs_plan,
                rb.around_others,
                rb.no_plan_reason,
                rb.retry_at,
                rb.group,
                set(rb.given_up),
            )
            for rid, rb in self.robots.items()
        }

    def _restore_planning_state(self, state: dict[str, tuple[Any, ...]]) -> None:
        for rid, (plan_, needs, around, reason, retry, group, given_up) in state.items():
            rb = self.robots[rid]
            rb.plan, rb.needs_plan, rb.around_others = list(plan_), needs, around
            rb.no_plan_reason, rb.retry_at, rb.group = reason, retry, group
            rb.given_up = set(given_up)

    def _plan_in_order(self, order: list[str]) -> tuple[list[str], list[str]]:
        """Plan the robots that need it in ``order``.

        Returns the robots planned, and those of them that planned alone (without the
        others' plans).
        """
        queue = [(rid, "") for rid in order]
        gave_way: set[str] = set()
        planned: list[str] = []
        alone: list[str] = []
        while queue:
            rid, why = queue.pop(0)
            rb = self.robots[rid]
            if rb.mode != "robot":
                continue
            stuck = not rb.plan and not self.settled(rb) and self.k >= rb.retry_at
            blocked = self.plan_blocked(rb)
            if why:
                reason = why
            elif rb.needs_plan or blocked or stuck:
                reason = "obstacle on the plan" if blocked else "new goals"
            else:
                continue
            planned.append(rid)
            if not self.replan(rb, reason, give_way=bool(why)) or rb.around_others:
                continue
            alone.append(rid)
            for oid in self.crossed_by(rb):
                if oid not in gave_way:
                    gave_way.add(oid)
                    queue.append((oid, f"giving way to {rid}"))
        return planned, alone

    def crossed_by(self, rb: _Robot) -> list[str]:
        """Return the robots in range that ``rb``'s plan runs into, step by step.

        That is, into their plans, or their cells if they have none.
        """
        mine = from_paths([[rb.cell, *rb.plan]])
        out = []
        for oid in self.order:
            o = self.robots[oid]
            if oid == rb.id or o.mode != "robot" or o.group or not self.in_range(rb.id, oid):
                continue
            if violations([o.cell, *o.plan], mine):
                out.append(oid)
        return out

    def dissolve(self, group: frozenset[str]) -> None:
        """End a joint plan: its robots plan on their own again."""
        for m in group:
            self.robots[m].group = frozenset()
            self.robots[m].needs_plan = True

    def plan_blocked(self, rb: _Robot) -> bool:
        ws = self.known_ws(rb)
        return any(c in ws.obstacles for c in rb.plan)

    # -- the human operator -------------------------------------------------------------------
    def p_human(self, rid: str) -> float:
        rb = self.robots[rid]
        near = len(sensed(self.index, tuple(rb.pos), rb.spec.sensor_range))
        return human_performance(self.gamma, self.operator_with == rid, near)

    def next_goal_cell(self, rb: _Robot) -> tuple[Goal, Cell, int] | None:
        goals = self.reach_goals(rb)
        for i, c in enumerate(rb.plan):
            for g in goals:
                if c in g.cells:
                    return g, c, i + 1
        return None

    def consider_human(self) -> None:
        if self.operator_with is not None:
            return
        op = self.sc.operator
        candidates = []
        for rid in self.order:
            rb = self.robots[rid]
            trust = self.trust.trust(rid)
            if rb.mode != "robot" or trust < op.consent_threshold or not rb.plan:
                continue
            target = self.next_goal_cell(rb)
            if target is None:
                continue
            goal, cell, robot_moves = target
            clearance = op.clearance * self.p_human(rid)
            seen_key = frozenset().union(*(r.known for r in self.robots.values()))
            key = (goal.prop, rb.cell, seen_key, round(clearance, 3))
            if key in rb.human_tried:
                continue
            rb.human_tried.add(key)
            # The operator sees every obstacle any robot has reported (the supervisor's view).
            seen = set().union(*(r.known for r in self.robots.values()))
            known = [self.truth[i].geometry for i in sorted(seen)]
            path = plan_human_path(self.ws, known, tuple(rb.pos), self.ws.center(cell), clearance)
            if path is None:
                continue
            known_ws = self.known_ws(rb)
            if not any(c in known_ws.risky for c in path.cells):
                continue  # only paths through gaps between obstacles (section 4.4)
            human_moves = math.ceil(path.length / self.ws.cell_size - 1e-9)
            if robot_moves - human_moves >= op.min_gain:
                candidates.append((trust, rb.spec.priority, rid, path, goal, robot_moves))
        if not candidates:
            return
        candidates.sort(key=lambda c: (-c[0], -c[1], self.order.index(c[2])))
        trust, _, rid, path, goal, robot_moves = candidates[0]
        rb = self.robots[rid]
        rb.human, rb.human_s = path, 0.0
        rb.return_cell = rb.cell
        self.operator_with = rid
        self.set_mode(rb, "human")
        self.event(
            rid,
            "human_plan_start",
            goal=goal.to_json(),
            trust=round(trust, 4),
            length_m=round(path.length, 3),
            robot_moves=robot_moves,
            clearance=round(path.clearance, 4),
            cells=[list(c) for c in path.cells],
        )

    def end_human(self, rb: _Robot, kind: str, **data: Any) -> None:
        if self.operator_with == rb.id:
            self.operator_with = None
        self.event(rb.id, kind, **data)

    def release(self, rb: _Robot, distance: float, here: Cell) -> None:
        """Drop a human plan: the robot came too close to a true obstacle (section 4.4)."""
        rb.faults += 1
        self.sense(rb)
        self.end_human(rb, "human_plan_release", distance=round(distance, 4), cell=list(here))
        self.event(rb.id, "fault", faults=rb.faults, cell=list(here))

    # -- supervisor -----------------------------------------------------------------------------
    def supervise(self, ids: list[str]) -> bool:
        """Let the human supervisor plan for the robots of a conflict jointly.

        Each moving robot must get a few cells further along its plan (or to its goal),
        and a robot with no move left must come back to its cell; other robots are
        obstacles. The joint plan (no shared cells, no swaps, fewest steps) comes from a
        centralized model of just these robots over a local sub-space, grown when no plan
        fits in it.
        """
        ws = self.known_ws()
        others = {self.robots[o].cell for o in self.order if o not in ids}
        blocked_ws = ws.with_obstacles(
            cells=ws.obstacle_cells | others, polygons=ws.obstacle_polygons
        )
        specs = {}
        around: list[Cell] = []
        for rid in ids:
            rb = self.robots[rid]
            around.append(rb.cell)
            free_plan = [c for c in rb.plan if c not in others]
            if free_plan:
                target = free_plan[min(len(free_plan) - 1, 5)]
                around.append(target)
                specs[rid] = mission_spec(goals=[cell_prop(target)], obstacles=[OBSTACLE])
            else:
                specs[rid] = mission_spec(final_goals=[cell_prop(rb.cell)], obstacles=[OBSTACLE])
        # Grow the sub-space when no joint plan fits; the whole map only for two robots
        # (the product of more robots' maps is too large to search in time).
        full_sizes: tuple[int | None, ...] = (
            self.sc.protocol.local_margin + 1,
            self.sc.protocol.local_margin + 4,
        ) + ((None,) if len(ids) <= 2 else ())
        jp = None
        error = ""
        for margin in full_sizes:
            systems = {}
            for rid in ids:
                full = grid_transition_system(blocked_ws, self.robots[rid].cell)
                systems[rid] = full if margin is None else local_subsystem(full, around, margin)
            try:
                jp = plan_joint(
                    systems,
                    specs,
                    min(self.timeout or 20.0, 20.0),
                    title=f"mission {self.sc.name}: supervisor",
                )
                break
            except (NoPlanError, ValueError, CheckTimeout) as exc:
                error = str(exc)
        if jp is None:
            self.event(ids[0], "supervisor", robots=ids, outcome="no_plan", reason=error)
            return False
        last = max(
            (
                max((k for k, c in enumerate(jp.paths[r]) if c != jp.paths[r][-1]), default=-1)
                for r in ids
            ),
            default=-1,
        )
        for rid in ids:
            rb = self.robots[rid]
            rb.plan = [cast(Cell, c) for c in jp.paths[rid][1 : last + 2]]  # in step, common end
            rb.needs_plan = False
            rb.waits = rb.replans_on_conflict = 0
            rb.group = frozenset(ids)
        self.event(ids[0], "supervisor", robots=ids, outcome="planned", makespan=jp.makespan)
        return True

    # -- one decision step --------------------------------------------------------------------
    def sense(self, rb: _Robot) -> None:
        """Add the true obstacles within ``rb``'s sensing range to its map."""
        for o in sensed(self.index, tuple(rb.pos), rb.spec.sensor_range):
            if o.index not in rb.known:
                rb.known.add(o.index)
                rb.obstacles_detected += 1
                first = o.cell if o.cell is not None else min(o.cells)
                self.event(rb.id, "obstacle_detected", obstacle=o.index, cell=list(first))

    def sense_and_share(self) -> None:
        for rid in self.order:
            self.sense(self.robots[rid])
        for n, a in enumerate(self.order):
            for b in self.order[n + 1 :]:
                ra, rb = self.robots[a], self.robots[b]
                if self.in_range(a, b):
                    union = ra.known | rb.known
                    ra.known, rb.known = set(union), set(union)

    def in_range(self, a: str, b: str) -> bool:
        ra, rb = self.robots[a], self.robots[b]
        reach = min(ra.spec.comm_range, rb.spec.comm_range)
        return float(np.linalg.norm(ra.pos - rb.pos)) <= reach + 1e-9

    def along_path(self, rb: _Robot, s_to: float) -> tuple[tuple[Cell, ...], list[np.ndarray]]:
        """Cells crossed and per-step references from ``rb.human_s`` to ``s_to`` on the path.

        The LQR law tracks a reference that slides along the operator's polyline, so the
        robot follows the path's bends instead of cutting across them.
        """
        assert rb.human is not None
        n = self.sc.protocol.steps_per_move
        s0 = rb.human_s
        refs = [np.array(rb.human.point_at(s0 + (s_to - s0) * (j + 1) / n)) for j in range(n)]
        cells: list[Cell] = []
        for j in range(41):
            c = self.ws.cell_at(rb.human.point_at(s0 + (s_to - s0) * j / 40))
            if c != rb.cell and (not cells or cells[-1] != c):
                cells.append(c)
        return tuple(cells), refs

    def start_return(self, rb: _Robot) -> None:
        """After a release: pick the cell to go back to, the last free one behind the robot."""
        assert rb.human is not None
        known = self.known_ws(rb)
        step = self.ws.cell_size / 40
        s = rb.human_s
        rb.return_cell, rb.return_s = rb.human.cells[0], 0.0
        while s > 0:
            s = max(0.0, s - step)
            c = self.ws.cell_at(rb.human.point_at(s))
            if c != rb.cell and c not in known.obstacles:
                rb.return_cell, rb.return_s = c, s
                break
        self.set_mode(rb, "returning")

    def intents(
        self,
    ) -> tuple[dict[str, Intent], dict[str, tuple[tuple[Cell, ...], list[np.ndarray]]]]:
        """Every robot's intent for the coming move, and the move itself (cells, references)."""
        n = self.sc.protocol.steps_per_move
        moves: dict[str, tuple[tuple[Cell, ...], list[np.ndarray]]] = {}
        intents: dict[str, Intent] = {}
        for rid in self.order:
            rb = self.robots[rid]
            if rb.mode == "human" and rb.human is not None:
                path, target = self.along_path(
                    rb, min(rb.human_s + self.ws.cell_size, rb.human.length)
                )
            elif rb.mode == "returning" and rb.human is not None and rb.human_s > rb.return_s:
                path, target = self.along_path(rb, max(rb.human_s - self.ws.cell_size, rb.return_s))
            elif rb.mode == "returning" and rb.return_cell is not None:
                path = (rb.return_cell,) if rb.return_cell != rb.cell else ()
                target = [np.array(self.ws.center(rb.return_cell))] * n
            elif rb.plan and rb.plan[0] != rb.cell:
                path = (rb.plan[0],)
                target = [np.array(self.ws.center(rb.plan[0]))] * n
            else:
                path, target = (), [np.array(self.ws.center(rb.cell))] * n
            moves[rid] = (path, target)
            ahead = tuple(rb.plan[1 : 1 + _LOOKAHEAD]) if rb.mode == "robot" else ()
            intents[rid] = Intent(rid, rb.cell, path, ahead, rb.spec.priority)
        return intents, moves

    def decide(self) -> dict[str, tuple[tuple[Cell, ...], list[np.ndarray]]]:
        """Run the collision protocol; return the move of every robot.

        Robots that replan to get out of a conflict are given a second round of the
        protocol with their new plans, so a successful replan costs no extra step.
        """
        groups = list({rb.group for rb in self.robots.values() if len(rb.group) > 1})
        intents, moves = self.intents()
        decisions = resolve(intents, self.in_range, groups)
        replanned = False
        for rid in self.order:
            rb = self.robots[rid]
            d = decisions[rid]
            if d.action in ("go", "stay") or rb.mode != "robot" or rb.group:
                continue
            blocker_idle = all(
                self.settled(self.robots[o]) or not self.robots[o].plan for o in d.others
            )
            waited = rb.waits + 1
            if d.action == "replan" or (
                d.conflict == "blocked"
                and (blocker_idle or waited >= max(2, self.sc.protocol.wait_bound // 2))
            ):
                if rb.replans_on_conflict >= self.sc.protocol.replan_bound:
                    # a replanning loop: the supervisor takes over
                    involved = self.conflict_set(rid, decisions)
                    if len(involved) > 1 and not any(self.robots[o].group for o in involved):
                        if self.supervise(involved):
                            replanned = True
                            continue
                rb.replans_on_conflict += 1
                blocked: set[Cell] = set()
                for o in d.others:
                    ro = self.robots[o]
                    blocked.add(ro.cell)
                    blocked.update(ro.plan[:_LOOKAHEAD])
                for o in self.order:  # robots that will not move again, within range
                    if o != rid and self.in_range(rid, o) and self.settled(self.robots[o]):
                        blocked.add(self.robots[o].cell)
                blocked.discard(rb.cell)
                goals = {c for g in self.reach_goals(rb) + self.final_goals(rb) for c in g.cells}
                reason = f"{d.conflict} with {', '.join(d.others)}"
                replanned |= self.replan(rb, reason, frozenset(blocked - goals), wary=d.others)
        if replanned:
            groups = list({rb.group for rb in self.robots.values() if len(rb.group) > 1})
            intents, moves = self.intents()
            decisions = resolve(intents, self.in_range, groups)
        out: dict[str, tuple[tuple[Cell, ...], list[np.ndarray]]] = {}
        for rid in self.order:
            rb = self.robots[rid]
            d = decisions[rid]
            self.log.robots[rid].propositions.append(
                [self.step, d.communication, d.observation, d.control]
            )
            if d.action in ("go", "stay"):
                rb.waits = 0 if d.action == "go" else rb.waits
                out[rid] = moves[rid] if d.action == "go" else self.hold(rb)
                continue
            rb.waits += 1
            out[rid] = self.hold(rb)
            self.event(rid, "wait", conflict=d.conflict, others=list(d.others))
            bound = self.sc.protocol
            if rb.group and rb.waits > bound.wait_bound:
                self.dissolve(rb.group)  # a joint plan stuck behind another robot is dropped
                continue
            if rb.mode != "robot" or rb.group:
                continue  # a robot on a joint plan waits with its group
            if rb.waits > bound.wait_bound or rb.replans_on_conflict > bound.replan_bound:
                involved = self.conflict_set(rid, decisions)
                if len(involved) > 1 and not any(self.robots[o].group for o in involved):
                    if self.supervise(involved):
                        for o in involved:
                            out[o] = self.hold(self.robots[o])
                    else:
                        rb.waits = 0  # try again after another wait bound
        return out

    def conflict_set(self, rid: str, decisions: dict[str, Any], limit: int = 4) -> list[str]:
        """Return the robots of a conflict: whom ``rid`` gives way to, and so on (``limit``)."""
        out = [rid]
        frontier = [rid]
        while frontier and len(out) < limit:
            nxt = []
            for r in frontier:
                for o in decisions[r].others:
                    if o not in out and self.robots[o].mode == "robot" and len(out) < limit:
                        out.append(o)
                        nxt.append(o)
            frontier = nxt
        return out

    def hold(self, rb: _Robot) -> tuple[tuple[Cell, ...], list[np.ndarray]]:
        """Stay: at the cell midpoint, or where it is on a human path."""
        n = self.sc.protocol.steps_per_move
        on_path = rb.mode in ("human", "returning") and rb.human is not None
        spot = rb.pos.copy() if on_path else np.array(self.ws.center(rb.cell))
        return (), [spot] * n

    def move(self, moves: dict[str, tuple[tuple[Cell, ...], list[np.ndarray]]]) -> None:
        n = self.sc.protocol.steps_per_move
        released: set[str] = set()
        for j in range(n):
            self.step += 1
            t = self.step * self.sc.dt
            for rid in self.order:
                rb = self.robots[rid]
                path, target = moves[rid]
                if rid not in released:
                    rb.pos, _u = self.law.step(rb.pos, target[j])
                here = self.ws.cell_at(tuple(rb.pos))
                allowed = {rb.cell, *path}
                if rb.mode in ("human", "returning") and rb.human is not None:
                    allowed |= set(rb.human.cells)
                if here not in allowed:
                    raise SimulationError(
                        f"robot {rid} entered cell {list(here)} at step {self.step}; its move "
                        f"named only {sorted(list(c) for c in allowed)} (bisimulation broken)"
                    )
                log = self.log.robots[rid]
                log.cells.append([self.step, here[0], here[1]])
                log.trajectory.append([round(t, 6), float(rb.pos[0]), float(rb.pos[1])])
                if rb.mode == "human" and rid not in released:
                    near = (
                        min(o.distance(tuple(rb.pos)) for o in self.truth)
                        if self.truth
                        else math.inf
                    )
                    if near <= self.sc.operator.release_distance:
                        released.add(rid)
                        self.release(rb, near, here)
        for rid in self.order:
            rb = self.robots[rid]
            path, _target = moves[rid]
            if rid in released:
                rb.cell = self.ws.cell_at(tuple(rb.pos))
                self.start_return(rb)
                continue
            if rb.mode == "human" and rb.human is not None:
                rb.cell = self.ws.cell_at(tuple(rb.pos))
                if path:
                    rb.human_s = min(rb.human_s + self.ws.cell_size, rb.human.length)
                if rb.human_s >= rb.human.length - 1e-9:
                    rb.cell = rb.human.cells[-1]
                    self.end_human(rb, "human_plan_end", cell=list(rb.cell))
                    rb.human = None
                    self.set_mode(rb, "robot")
                    rb.needs_plan = True
            elif rb.mode == "returning":
                rb.cell = self.ws.cell_at(tuple(rb.pos))
                if rb.human is not None and path and rb.human_s > rb.return_s:
                    rb.human_s = max(rb.human_s - self.ws.cell_size, rb.return_s)
                elif (
                    rb.return_cell is not None
                    and rb.cell == rb.return_cell
                    and (rb.human is None or rb.human_s <= rb.return_s + 1e-9)
                    and not path
                ):
                    rb.human = None
                    self.set_mode(rb, "robot")
                    rb.needs_plan = True
                elif path and rb.return_cell == path[-1]:
                    rb.cell = rb.return_cell
                    rb.human = None
                    self.set_mode(rb, "robot")
                    rb.needs_plan = True
            else:
                if path:
                    rb.cell = path[-1]
                if rb.plan and rb.plan[0] == rb.cell:  # a move made, or a wait the plan named
                    rb.plan.pop(0)
                if rb.group and not any(self.robots[m].plan for m in rb.group):
                    self.dissolve(rb.group)
            self.check_goals(rb)
        self.faulted.extend(sorted(released))

    def update_trust(self) -> None:
        collaborating = 1 if self.operator_with is not None else 0
        self.gamma = utilization(self.gamma, collaborating, self.sc.operator.tau)
        self.log.utilization.append([self.step, round(self.gamma, 6)])
        for rid in self.order:
            rb = self.robots[rid]
            value = self.trust.update(
                rid, rb.obstacles_detected, rb.goals_reached, self.p_human(rid), rb.faults
            )
            self.log.robots[rid].trust.append([self.step, round(value, 6)])

    def record_start(self) -> None:
        for rid in self.order:
            rb = self.robots[rid]
            log = self.log.robots[rid]
            log.cells.append([0, rb.cell[0], rb.cell[1]])
            log.trajectory.append([0.0, float(rb.pos[0]), float(rb.pos[1])])
            log.trust.append([0, round(self.trust.trust(rid), 6)])
            self.set_mode(rb, "robot")

    def run(self, progress: Callable[[str], None] | None) -> MissionLog:
        t0 = time.perf_counter()
        self.record_start()
        self.sense_and_share()
        self.assign("start")
        max_decisions = max(1, self.sc.max_steps // self.sc.protocol.steps_per_move)
        for rb in self.robots.values():
            self.check_goals(rb)
        while self.k < max_decisions:
            if self.all_done():
                self.log.finished = self.all_reached()
                break
            self.k += 1
            self.sense_and_share()
            self.plan_round()
            self.consider_human()
            moves = self.decide()
            self.move(moves)
            self.update_trust()
            if self.faulted:  # after the trust update, so the fault's drop counts
                self.assign(f"fault of {', '.join(self.faulted)}")
                self.faulted = []
            if progress is not None and self.k % 50 == 0:
                done = sum(1 for g in self.sc.goals if g.prop in self.reached)
                progress(f"step {self.step}: {done}/{len(self.sc.goals)} team goals reached")
        else:
            self.log.finished = self.all_reached()
        self.log.steps = self.step
        self.log.decisions = self.k
        self.log.seconds = time.perf_counter() - t0
        return self.log


def run_mission(
    scenario: Scenario,
    seed: int | None = None,
    timeout: float | None = 60.0,
    progress: Callable[[str], None] | None = None,
) -> MissionLog:
    """Run the ISR mission of a scenario.

    Parameters
    ----------
    scenario : Scenario
    seed : int, optional
        Overrides the scenario's ``seed``.
    timeout : float or None
        Time limit of each model-checker call, seconds.
    progress : callable, optional
        Called with a short message every 50 decision steps.

    Returns
    -------
    MissionLog
        Check it with :func:`hri_formal.mission.report.check_log`.

    Raises
    ------
    SimulationError
        When a robot enters a cell its plan did not name.
    ScenarioError
        When the scenario cannot be run as a mission (e.g. 8-connectivity).
    """
    return _Mission(scenario, seed, timeout).run(progress)
