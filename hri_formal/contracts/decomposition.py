"""Decomposition of the team specification (eq. 4.2) into per-robot contracts.

Propositions of the team are robot-indexed: ``r1_region4`` is "robot ``r1`` is in
``region4``" (:func:`robot_prop`). From a scenario and a goal assignment:

- the team specification (eq. 4.2) asks every team goal to be reached by some robot,
  every final team goal to be kept for ever by some robot from some step on, no robot to
  enter an obstacle, each robot's own goals, and the scenario's extra ``spec`` of every
  robot:

  .. math::

      \\varphi = \\bigwedge_{g} \\Diamond \\bigvee_i g_i
          \\wedge \\bigwedge_{f} \\Diamond\\Box \\bigvee_i f_i
          \\wedge \\Box \\neg \\bigvee_i obstacle_i \\wedge \\dots

- robot :math:`i` gets the contract :math:`C_i = (A_i, G_i)`: it guarantees
  :math:`G_i` = ``F g`` for each of its goals, ``F G f`` for each of its final goals,
  ``G !obstacle``, its own task and the extra ``spec`` (its plan's specification
  :func:`hri_formal.planning.team.robot_spec`, over its own indexed propositions), and its
  part of the team's protocol: ``F G !f`` for every final goal ``f`` of another robot
  that shares no cell with its own final goals (it does not park for good where another
  robot must end; it gives way). It assumes :math:`A_i` = no other robot enters an
  obstacle, ``G !obstacle_j`` for every :math:`j \\neq i` (the thesis's
  :math:`\\langle \\neg region5 \\rangle R_1 \\langle \\varphi_1 \\rangle`), no other robot
  stays for good in one of its final goals, ``F G !f_j`` for each of its final goals
  ``f``, and any extra assumption the caller gives, which may mention only other robots'
  propositions. The last assumption is what makes the environment obligation carry
  information: it fails when a decomposition gives two robots final goals that overlap
  (neither can promise to leave the other's).

The proof obligations (:func:`check_obligations`), each reported separately:

1. ``implementation`` (per robot): robot :math:`i` has a plan :math:`\\pi_i`, a lasso of
   its own transition system, such that :math:`\\pi_i` together with *every* behaviour
   of the other robots' propositions satisfies :math:`A_i \\rightarrow G_i`. The plan
   comes from :func:`hri_formal.planning.single.plan` (existential model checking of the
   robot's system, complete: no plan means no path of the system satisfies
   :math:`G_i`); the universal part is then model-checked by NuSMV on the plan with the
   environment's propositions free (together with :math:`G_i` alone, which must hold
   on the plan whatever the environment does: obligation 2 relies on it). A robot's
   system allows every path (it may stay put for ever), so "every path satisfies
   :math:`G_i`" would be false for any reach goal; the obligation is about the robot's
   controlled behaviour, as in the thesis. When no
   plan exists the counterexample is the robot's shortest path to its goals that ignores
   its invariants (e.g. through the obstacle), re-checked to violate
   :math:`A_i \\rightarrow G_i`.
2. ``environment`` (per robot): :math:`\\bigwedge_{j \\neq i} G_j \\rightarrow A_i` is
   valid (the thesis's :math:`\\langle True \\rangle E_1 \\langle \\Box\\neg region5
   \\rangle`). The others' guarantees may be used unconditionally because obligation 1
   establishes each :math:`G_j` on robot :math:`j`'s plan whatever the others do, so the
   reasoning is not circular.
3. ``composition``: :math:`\\bigwedge_i G_i \\rightarrow \\varphi` is valid.
4. ``coverage``: every team goal and final goal of :math:`\\varphi` is assigned to
   exactly one robot, and only team goals are assigned.

Obligations 2 and 3 are validity checks over free propositions, batched in one NuSMV call;
obligation 1 costs one planning call and one NuSMV call per robot.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Hashable, Mapping
from dataclasses import dataclass
from typing import Literal

from hri_formal.checker import nusmv
from hri_formal.contracts import ltl_backend
from hri_formal.contracts.ltl import LTL, Contract
from hri_formal.contracts.result import CheckResult
from hri_formal.core.workspace import OBSTACLE
from hri_formal.errors import CheckTimeout, NoPlanError, SpecError
from hri_formal.ltl.ast import Finally, Formula, Globally, Implies, Not, Prop, conj, disj
from hri_formal.ltl.evaluator import Lasso, holds
from hri_formal.ltl.patterns import reach_avoid_parts
from hri_formal.planning.single import plan
from hri_formal.planning.team import assignment_of, robot_goals, robot_spec, robot_system
from hri_formal.scenario.model import Goal, Scenario

__all__ = [
    "KINDS",
    "robot_prop",
    "localize",
    "team_spec",
    "RobotContract",
    "Decomposition",
    "decompose",
    "Obligation",
    "Verification",
    "check_obligations",
    "verify_scenario",
]

ObligationKind = Literal["implementation", "environment", "composition", "coverage"]
#: The obligation kinds, in the order they are reported.
KINDS: tuple[ObligationKind, ...] = ("implementation", "environment", "composition", "coverage")


def robot_prop(robot_id: str, prop: str) -> str:
    """Return the team proposition "robot ``robot_id`` is where ``prop`` holds".

    Examples
    --------
    >>> robot_prop("r1", "region4")
    'r1_region4'
    """
    return f"{robot_id}_{prop}"


def localize(formula: Formula, robot_id: str) -> Formula:
    """Return ``formula`` (over a robot's own labels) over its robot-indexed propositions."""
    return ltl_backend.rename(formula, {p: robot_prop(robot_id, p) for p in formula.propositions()})


def _some_robot(scenario: Scenario, prop: str) -> Formula:
    return disj([Prop(robot_prop(r.id, prop)) for r in scenario.robots])


def team_spec(scenario: Scenario) -> Formula:
    """Return the team specification of eq. 4.2 over robot-indexed propositions.

    Every team goal is reached by some robot (``F (r1_g | r2_g | ...)``), every final
    team goal is kept by some robot from some step on (``F G (r1_f | ...)``), no robot
    enters an obstacle (``G !(r1_obstacle | ...)``); each robot reaches its own goals,
    carries out its own task (``spec``) and satisfies the scenario's extra ``spec``.

    Parameters
    ----------
    scenario : Scenario

    Returns
    -------
    Formula
    """
    parts: list[Formula] = []
    for g in scenario.goals:
        parts.append(Finally(_some_robot(scenario, g.prop)))
    for f in scenario.final_goals:
        parts.append(Finally(Globally(_some_robot(scenario, f.prop))))
    for r in scenario.robots:
        parts.extend(Finally(Prop(robot_prop(r.id, g.prop))) for g in r.goals)
        parts.extend(Finally(Globally(Prop(robot_prop(r.id, g.prop)))) for g in r.final_goals)
    parts.append(Globally(Not(_some_robot(scenario, OBSTACLE))))
    parts.extend(localize(r.spec, r.id) for r in scenario.robots)
    parts.extend(localize(scenario.spec, r.id) for r in scenario.robots)
    return conj(parts)


@dataclass(frozen=True)
class RobotContract:
    """One robot's part of a decomposition.

    Attributes
    ----------
    robot : str
    contract : Contract
        :math:`(A_i, G_i)` over robot-indexed propositions.
    local_spec : Formula
        :math:`G_i` over the robot's own labels: what its plan must satisfy.
    goals, final_goals : tuple of Goal
        Its reach and final goals (its own and the team goals assigned to it).
    """

    robot: str
    contract: Contract
    local_spec: Formula
    goals: tuple[Goal, ...]
    final_goals: tuple[Goal, ...]


@dataclass(frozen=True)
class Decomposition:
    """A team specification split into per-robot contracts.

    Attributes
    ----------
    scenario : Scenario
    assignment : mapping of robot id to tuple of Goal
        Team goals given to each robot.
    team_spec : Formula
        :math:`\\varphi`, eq. 4.2 over robot-indexed propositions.
    robots : mapping of robot id to RobotContract
    """

    scenario: Scenario
    assignment: Mapping[str, tuple[Goal, ...]]
    team_spec: Formula
    robots: Mapping[str, RobotContract]


def _owner(name: str, ids: list[str]) -> str | None:
    best = None
    for rid in ids:
        if name.startswith(rid + "_") and (best is None or len(rid) > len(best)):
            best = rid
    return best


def decompose(
    scenario: Scenario,
    assignment: Mapping[str, tuple[Goal, ...]] | None = None,
    assumptions: Mapping[str, Formula | str] | None = None,
) -> Decomposition:
    """Split a scenario's team specification into one contract per robot.

    Parameters
    ----------
    scenario : Scenario
    assignment : mapping of robot id to tuple of Goal, optional
        Which robot takes which team goals; default: the scenario's, else the balanced
        default of :func:`hri_formal.planning.team.default_assignment`.
    assumptions : mapping of robot id to Formula or str, optional
        Extra assumptions of a robot about the others, conjoined to :math:`A_i`; over
        other robots' indexed propositions (``r2_region4``).

    Returns
    -------
    Decomposition

    Raises
    ------
    SpecError
        When an extra assumption names an unknown robot, mentions the robot's own
        propositions or an unknown label, or does not parse.
    """
    assignment = dict(assignment) if assignment is not None else assignment_of(scenario)
    ids = [r.id for r in scenario.robots]
    extra: dict[str, Formula] = {}
    for rid, a in (assumptions or {}).items():
        if rid not in ids:
            raise SpecError(f"assumption for unknown robot {rid!r} (robots: {', '.join(ids)})")
        f = LTL.coerce(a)
        own = sorted(p for p in f.propositions() if _owner(p, ids) in (rid, None))
        if own:
            raise SpecError(
                f"assumptions of {rid} may only mention other robots' propositions "
                f"(<robot>_<label>): got {', '.join(own)}"
            )
        unknown = sorted(
            p
            for p in f.propositions()
            if not scenario.workspace.known_label(p[len(_owner(p, ids) or "") + 1 :])
        )
        if unknown:
            raise SpecError(f"assumptions of {rid} mention unknown label(s): {', '.join(unknown)}")
        extra[rid] = f
    robots: dict[str, RobotContract] = {}
    goals_of = {r.id: robot_goals(scenario, r.id, assignment) for r in scenario.robots}
    for r in scenario.robots:
        mine = {c for g in goals_of[r.id][1] for c in g.cells}
        leaves = [
            Finally(Globally(Not(Prop(f.prop))))
            for o in ids
            if o != r.id
            for f in goals_of[o][1]
            if not (set(f.cells) & mine)
        ]
        local = conj([robot_spec(scenario, r.id, assignment), *leaves])
        for label in sorted(local.propositions() | {OBSTACLE}):
            owner = _owner(robot_prop(r.id, label), ids)
            if owner != r.id:
                raise SpecError(
                    f"robot ids {r.id!r} and {owner!r} make the team proposition "
                    f"{robot_prop(r.id, label)!r} ambiguous; rename one of the robots"
                )
        a = conj(
            [
                *(Globally(Not(Prop(robot_prop(o, OBSTACLE)))) for o in ids if o != r.id),
                *(
                    Finally(Globally(Not(Prop(robot_prop(o, f.prop)))))
                    for o in ids
                    if o != r.id
                    for f in goals_of[r.id][1]
                ),
                extra.get(r.id, LTL.top),
            ]
        )
        reach, final = goals_of[r.id]
        robots[r.id] = RobotContract(r.id, Contract(a, localize(local, r.id)), local, reach, final)
    return Decomposition(scenario, assignment, team_spec(scenario), robots)


@dataclass(frozen=True)
class Obligation:
    """One proof obligation and its verdict.

    Attributes
    ----------
    name : str
        E.g. ``"r1 implements its contract"``.
    robot : str or None
        The robot it is about (None for team-level obligations).
    kind : {"implementation", "environment", "composition", "coverage"}
    formula : str
        What was checked.
    result : CheckResult
        The verdict, with the counterexample when there is one.
    detail : str
        A sentence on the outcome (why it fails, or what it rests on).
    """

    name: str
    robot: str | None
    kind: ObligationKind
    formula: str
    result: CheckResult
    detail: str = ""

    @property
    def holds(self) -> bool | None:
        """The verdict: True, False or None (unknown)."""
        return self.result.holds


@dataclass(frozen=True)
class Verification:
    """Every obligation of a decomposition, checked.

    Attributes
    ----------
    decomposition : Decomposition
    obligations : tuple of Obligation
    """

    decomposition: Decomposition
    obligations: tuple[Obligation, ...]

    @property
    def all_hold(self) -> bool:
        """True when every obligation holds."""
        return all(o.holds is True for o in self.obligations)

    @property
    def status(self) -> str:
        """``"hold"``, ``"fail"`` (one fails) or ``"unknown"`` (none fails, one is unknown)."""
        if any(o.holds is False for o in self.obligations):
            return "fail"
        if any(o.holds is None for o in self.obligations):
            return "unknown"
        return "hold"

    def failed(self) -> list[Obligation]:
        """Return the obligations that fail."""
        return [o for o in self.obligations if o.holds is False]


def _robot_word(
    dec: Decomposition, rid: str, path: tuple[Hashable, ...], loop_start: int, props: frozenset[str]
) -> Lasso:
    ts = robot_system(dec.scenario, rid)
    states = tuple(frozenset(robot_prop(rid, lab) for lab in ts.labels(s)) & props for s in path)
    return Lasso(states, loop_start)


def _implementation(dec: Decomposition, rid: str, timeout: float | None) -> Obligation:
    rc = dec.robots[rid]
    c = rc.contract
    target = Implies(c.assumptions, c.guarantees)
    formula = f"<{c.assumptions}> {rid} <{c.guarantees}>"
    name = f"{rid} implements its contract"
    own = frozenset(p for p in target.propositions() if p.startswith(rid + "_"))
    own = frozenset(robot_prop(rid, p) for p in rc.local_spec.propositions()) | own
    ts = robot_system(dec.scenario, rid)
    t0 = time.perf_counter()
    try:
        p = plan(
            ts, rc.local_spec, "auto", timeout, title=f"scenario {dec.scenario.name}, robot {rid}"
        )
    except CheckTimeout as exc:
        res = CheckResult(f"plan of {rid}", None, time.perf_counter() - t0, message=str(exc))
        return Obligation(name, rid, "implementation", formula, res, "planning timed out")
    except NoPlanError as exc:
        cex, path = _relaxed_counterexample(dec, rid, target, own, timeout)
        props = tuple(sorted(target.propositions()))
        res = CheckResult(
            f"some plan of {rid} satisfies {rc.local_spec}",
            False,
            time.perf_counter() - t0,
            props,
            counterexample=cex,
            message=exc.reason,
        )
        detail = f"no path of {rid}'s transition system satisfies {rc.local_spec}: {exc.reason}"
        if cex is not None:
            cells = " -> ".join(str(list(c)) if isinstance(c, tuple) else str(c) for c in path)
            detail += (
                f"; counterexample: its shortest path to the goals ignoring the invariants, "
                f"{cells}, then staying put"
            )
        return Obligation(name, rid, "implementation", formula, res, detail)
    word = _robot_word(dec, rid, p.path, p.loop_start, own)
    res, unconditional = ltl_backend.check(
        [
            ltl_backend.Query(target, "validity", f"plan of {rid} || any environment |= A -> G"),
            ltl_backend.Query(c.guarantees, "validity", f"plan of {rid} || any environment |= G"),
        ],
        timeout,
        fixed=word,
        fixed_props=own,
        title=f"scenario {dec.scenario.name}: {rid}'s plan against its contract",
    )
    seconds = res.seconds + unconditional.seconds + p.seconds
    moves = f"{p.moves} moves" if p.moves != 1 else "1 move"
    if p.loop_moves > 1:  # a lasso that goes round a loop (a patrol)
        moves = f"prefix {p.prefix_moves} + loop {p.loop_moves} moves"
    detail = f"plan of {moves} ({p.engine} engine), checked against A -> G for every environment"
    if res.holds and unconditional.holds is not True:
        # Obligations 2 and 3 use G unconditionally; a plan that needs A for G would make
        # that reasoning circular, so the obligation does not hold.
        res = dataclasses.replace(
            unconditional,
            holds=False if unconditional.holds is False else None,
            question=res.question,
            message="the plan meets its guarantee only under its assumption",
        )
        detail += "; but G does not hold on the plan whatever the environment does"
    res = dataclasses.replace(res, seconds=seconds)
    return Obligation(name, rid, "implementation", formula, res, detail)


def _relaxed_counterexample(
    dec: Decomposition, rid: str, target: Formula, own: frozenset[str], timeout: float | None
) -> tuple[Lasso | None, tuple[Hashable, ...]]:
    """Return the robot's shortest path to its goals ignoring its invariants, if it refutes."""
    rc = dec.robots[rid]
    parts = reach_avoid_parts(rc.local_spec)
    if parts is None or not (parts.reach or parts.final):
        return None, ()
    relaxed = conj(
        [
            parts.initial,
            *(Finally(r) for r in parts.reach),
            *(Finally(Globally(f)) for f in parts.final),
        ]
    )
    try:
        p = plan(robot_system(dec.scenario, rid), relaxed, "auto", timeout)
    except (NoPlanError, CheckTimeout):
        return None, ()
    word = _robot_word(dec, rid, p.path, p.loop_start, own)
    return (None, ()) if holds(target, word) else (word, p.path)


def _env_detail(res: CheckResult, who: str, rid: str) -> str:
    if res.holds is None:
        return "unknown: " + res.message
    if res.holds:
        return f"the guarantees of {who} imply what {rid} assumes"
    return (
        f"the guarantees of {who} do not imply what {rid} assumes: the counterexample "
        "satisfies them and violates the assumption"
    )


def _coverage(dec: Decomposition) -> Obligation:
    sc = dec.scenario
    team = [g.prop for g in sc.goals + sc.final_goals]
    owners: dict[str, list[str]] = {g: [] for g in team}
    stray: list[str] = []
    for rid, goals in dec.assignment.items():
        for g in goals:
            if g.prop in owners:
                owners[g.prop].append(rid)
            else:
                stray.append(f"{g.prop} (given to {rid})")
    problems = [f"{g} is assigned to no robot" for g, o in owners.items() if not o]
    problems += [
        f"{g} is assigned to {len(o)} robots ({', '.join(o)})"
        for g, o in owners.items()
        if len(o) > 1
    ]
    problems += [f"{s} is not a team goal" for s in stray]
    formula = (
        "each team goal (" + ", ".join(team) + ") is assigned to exactly one robot"
        if team
        else "no team goal to assign"
    )
    res = CheckResult("coverage of the team goals", not problems, 0.0, message="; ".join(problems))
    detail = "; ".join(problems) if problems else "every team goal has exactly one robot"
    return Obligation(
        "the assignment covers every team goal", None, "coverage", formula, res, detail
    )


def check_obligations(
    dec: Decomposition, timeout: float | None = nusmv.DEFAULT_TIMEOUT
) -> Verification:
    """Check every proof obligation of a decomposition (see the module documentation).

    Parameters
    ----------
    dec : Decomposition
    timeout : float or None
        Time limit of each model-checker call, seconds.

    Returns
    -------
    Verification
        Obligations in the order implementation (per robot), environment (per robot),
        composition, coverage.
    """
    ids = list(dec.robots)
    implementation = [_implementation(dec, rid, timeout) for rid in ids]
    queries = []
    env_text = []
    for rid in ids:
        others = conj([dec.robots[o].contract.guarantees for o in ids if o != rid])
        a = dec.robots[rid].contract.assumptions
        queries.append(ltl_backend.Query(Implies(others, a), "validity", f"E_{rid} |= A_{rid}"))
        env_text.append(f"<true> E_{rid} <{a}>: {Implies(others, a)}")
    all_g = conj([dec.robots[r].contract.guarantees for r in ids])
    queries.append(
        ltl_backend.Query(Implies(all_g, dec.team_spec), "validity", "G_1 & ... & G_n -> phi")
    )
    results = ltl_backend.check(
        queries, timeout, title=f"scenario {dec.scenario.name}: decomposition"
    )
    environment = []
    for rid, text, res in zip(ids, env_text, results, strict=False):
        names = [o for o in ids if o != rid]
        who = ", ".join(names) if names else "no other robot"
        environment.append(
            Obligation(
                f"{rid}'s environment satisfies its assumption",
                rid,
                "environment",
                text,
                res,
                _env_detail(res, who, rid),
            )
        )
    composition = Obligation(
        "the guarantees imply the team specification",
        None,
        "composition",
        str(Implies(all_g, dec.team_spec)),
        results[-1],
        {
            True: "the robots' guarantees together imply the team specification (eq. 4.2)",
            False: "the robots' guarantees together do not imply the team specification: "
            "the counterexample satisfies every guarantee and violates eq. 4.2",
            None: "unknown: " + results[-1].message,
        }[results[-1].holds],
    )
    obligations = (*implementation, *environment, composition, _coverage(dec))
    return Verification(dec, tuple(obligations))


def verify_scenario(
    scenario: Scenario,
    timeout: float | None = nusmv.DEFAULT_TIMEOUT,
    assignment: Mapping[str, tuple[Goal, ...]] | None = None,
    assumptions: Mapping[str, Formula | str] | None = None,
) -> Verification:
    """Decompose a scenario's team specification and check every obligation.

    Parameters
    ----------
    scenario : Scenario
    timeout : float or None
        Time limit of each model-checker call, seconds.
    assignment, assumptions
        See :func:`decompose`.

    Returns
    -------
    Verification

    Examples
    --------
    >>> from hri_formal.scenario.load import load_scenario
    >>> v = verify_scenario(load_scenario("scenarios/fig43.yaml"))  # doctest: +SKIP
    >>> v.status  # doctest: +SKIP
    'hold'
    """
    return check_obligations(decompose(scenario, assignment, assumptions), timeout)
