"""The multi-robot ISR mission (thesis sections 4.2-4.5) as an object that steps.

A team of robots, supervised and possibly assisted by one human operator, must reach a
set of goals in a workspace whose obstacles they discover as they go. Time advances in
*decision steps*; :meth:`Mission.step` runs one:

1. every robot senses, and robots in range share their maps (:mod:`.knowledge`);
2. robots that need it (re)plan with the model checker (:mod:`.replanning`);
3. the operator's answers that are ready are applied, overdue requests declined
   (:mod:`.exchange`);
4. the human planning switch: a trusted robot may ask for a human path
   (:mod:`.human_planning`);
5. the collision protocol decides who goes, waits, replans or goes to the supervisor
   (:mod:`.conflicts`, :mod:`.supervisor`);
6. ``protocol.steps_per_move`` simulation steps of the LQR law, with the abstraction check
   and releases of human paths (:mod:`.motion`);
7. trust (eqs. 4.3-4.7) and the operator's utilization are updated, and the goals are
   re-assigned after a fault (:mod:`.assignment`).

Goals are assigned by trust at the start. The mission is done when every goal has been
reached (or given up as unreachable), every robot with final goals is in them and every
robot's own LTL task is done (:mod:`.tasks`: ``horizon`` loops of a patrol, a sequence
completed), or after ``max_steps`` simulation steps. Its only randomness is the
simulated operator's human model (:class:`~hri_formal.mission.operator.HumanModel`),
seeded by ``seed``: the same seed gives the same run.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from hri_formal.errors import ScenarioError
from hri_formal.mission.assignment import assign
from hri_formal.mission.checkpoint import state_data, state_from_data
from hri_formal.mission.conflicts import decide
from hri_formal.mission.exchange import collect, context
from hri_formal.mission.goals import all_done, all_reached, check_goals
from hri_formal.mission.human_planning import answer_consent, answer_path, consider_human, p_human
from hri_formal.mission.kinematics import lqr_law
from hri_formal.mission.knowledge import sense_and_share
from hri_formal.mission.log import MissionLog, RobotLog
from hri_formal.mission.motion import move
from hri_formal.mission.operator import Operator, simulated_operator
from hri_formal.mission.replanning import plan_round
from hri_formal.mission.sensing import obstacles_of
from hri_formal.mission.state import Knowledge, MissionState, Motion, RobotState
from hri_formal.mission.supervisor import answer_arbitrate
from hri_formal.mission.tasks import check_tasks, start_task
from hri_formal.mission.trust import TrustModel, utilization
from hri_formal.mission.view import Snapshot, snapshot_of
from hri_formal.scenario.load import scenario_from_dict
from hri_formal.scenario.model import Scenario

__all__ = ["Mission", "run_mission", "SNAPSHOT_FORMAT"]

SNAPSHOT_FORMAT = "hri-formal mission snapshot 1"
"""The ``format`` of :meth:`Mission.snapshot`'s data."""

DONE_REASONS = ("all goals reached", "nothing left to do", "max_steps", "all tasks done")
"""The values of :attr:`Mission.done_reason`."""

PROGRESS_EVERY = 50
"""Decision steps between two progress messages of :func:`run_mission`."""


def _update_trust(m: MissionState) -> None:
    """Advance the utilization (eq. 4.5) and every robot's trust (eq. 4.3) one step."""
    collaborating = 1 if m.operator_with is not None else 0
    m.gamma = utilization(m.gamma, collaborating, m.scenario.operator.tau)
    m.log.utilization.append([m.step, round(m.gamma, 6)])
    for rid in m.order:
        c = m.robots[rid].counters
        value = m.trust.update(
            rid, c.obstacles_detected, c.goals_reached, p_human(m, rid), c.faults
        )
        m.log.robots[rid].trust.append([m.step, round(value, 6)])


class Mission:
    """A mission that advances one decision step at a time.

    Parameters
    ----------
    scenario : Scenario
    operator : Operator, optional
        The human supervisor; default the scenario's simulated operator
        (:func:`~hri_formal.mission.operator.simulated_operator`).
    seed : int, optional
        Overrides the scenario's ``seed``, which seeds the simulated operator's human model.
    timeout : float or None
        Time limit of each model-checker call, seconds.
    fast : bool
        Record only the discrete record's decision steps: while every robot is in robot
        mode, the motion of the whole team is simulated at once and the record gets one
        sample per decision step (``cells``, ``trajectory``) instead of one per
        simulation step; the abstraction check still looks at every simulation step.
        The decisions, plans, events and the cells at the decision steps are the same as
        without it. Checks of the record that look between decision steps (separation,
        obstacle contact) then see only the decision steps.

    Raises
    ------
    ScenarioError
        When the scenario cannot be run as a mission (e.g. 8-connectivity, a task the
        mission cannot carry out: :func:`~hri_formal.mission.tasks.check_tasks`).

    Examples
    --------
    >>> from hri_formal.scenario import load_scenario
    >>> m = Mission(load_scenario("scenarios/crossing.yaml"))
    >>> while not m.done:
    ...     view = m.step()
    >>> m.done_reason, m.log.finished
    ('all goals reached', True)
    """

    def __init__(
        self,
        scenario: Scenario,
        operator: Operator | None = None,
        seed: int | None = None,
        timeout: float | None = 60.0,
        *,
        fast: bool = False,
        _state: MissionState | None = None,
    ):
        if scenario.connectivity != 4:
            raise ScenarioError(
                "the mission loop moves robots through cell sides: use connectivity 4",
                scenario.source,
                "workspace.connectivity",
            )
        self.scenario = scenario
        if _state is None:
            check_tasks(scenario, timeout)
        if operator is None:
            operator = simulated_operator(scenario, seed)
        if _state is not None:
            self.state = _state
        else:
            self.state = self._new_state(scenario, operator, seed, timeout)
        self.state.fast = fast
        self.state.handlers.update(
            consent=answer_consent, path=answer_path, arbitrate=answer_arbitrate
        )
        self._done_reason: str | None = None
        if _state is None:
            t0 = time.perf_counter()
            self._start()
            self.state.log.seconds += time.perf_counter() - t0
        self._check_done()

    @staticmethod
    def _new_state(
        sc: Scenario, operator: Operator, seed: int | None, timeout: float | None
    ) -> MissionState:
        truth = obstacles_of(sc.workspace)
        robots = {}
        for r in sc.robots:
            known = {o.index for o in truth} if sc.obstacles_known else set()
            pos = np.array(sc.workspace.center(r.start), dtype=float)
            robots[r.id] = RobotState(r, Motion(pos, r.start), knowledge=Knowledge(known))
        used_seed = sc.seed if seed is None else seed
        return MissionState(
            scenario=sc,
            seed=used_seed,
            timeout=timeout,
            operator=operator,
            robots=robots,
            trust=TrustModel(sc.trust, {r.id: r.initial_trust for r in sc.robots}),
            log=MissionLog(sc, robots={r.id: RobotLog() for r in sc.robots}, seed=used_seed),
            truth=truth,
            law=lqr_law(sc.dt),
        )

    def _start(self) -> None:
        m = self.state
        for rid in m.order:
            rb = m.robots[rid]
            log = m.log.robots[rid]
            log.cells.append([0, rb.motion.cell[0], rb.motion.cell[1]])
            log.trajectory.append([0.0, float(rb.motion.pos[0]), float(rb.motion.pos[1])])
            log.trust.append([0, round(m.trust.trust(rid), 6)])
            m.set_mode(rb, "robot")
            start_task(m, rb)
        sense_and_share(m)
        assign(m, "start")
        for rb in m.robots.values():
            check_goals(m, rb)

    def _check_done(self) -> None:
        m = self.state
        max_decisions = max(1, m.scenario.max_steps // m.scenario.protocol.steps_per_move)
        if all_done(m):
            tasks = any(rb.task is not None for rb in m.robots.values())
            reached = DONE_REASONS[3] if tasks else DONE_REASONS[0]
            self._done_reason = reached if all_reached(m) else DONE_REASONS[1]
        elif m.k >= max_decisions:
            self._done_reason = DONE_REASONS[2]
        if self._done_reason is not None:
            m.log.finished = all_reached(m)
            m.log.done_reason = self._done_reason

    @property
    def done(self) -> bool:
        """Whether the mission has finished (see :attr:`done_reason`)."""
        return self._done_reason is not None

    @property
    def done_reason(self) -> str | None:
        """Return why the mission finished, or None.

        ``all goals reached``, ``all tasks done`` (goals reached and every robot's own
        task done), ``nothing left to do`` (goals given up) or ``max_steps``.
        """
        return self._done_reason

    @property
    def log(self) -> MissionLog:
        """The record so far."""
        return self.state.log

    def view(self, events: list[dict[str, Any]] | None = None) -> Snapshot:
        """Return what a viewer sees now (with ``events``, by default none)."""
        return snapshot_of(self.state, events or [], self.done, self.done_reason)

    def step(self) -> Snapshot:
        """Advance one decision step and return the :class:`Snapshot` after it.

        Raises
        ------
        RuntimeError
            When the mission is already done.
        SimulationError
            When a robot enters a cell its move did not name.
        """
        if self.done:
            raise RuntimeError(f"the mission is done ({self.done_reason})")
        m = self.state
        t0 = time.perf_counter()
        first = len(m.log.events)
        m.k += 1
        sense_and_share(m)
        plan_round(m)
        collect(m)
        consider_human(m)
        moves = decide(m)
        move(m, moves)
        _update_trust(m)
        if m.faulted:  # after the trust update, so the fault's drop counts
            assign(m, f"fault of {', '.join(m.faulted)}")
            m.faulted = []
        m.log.steps, m.log.decisions = m.step, m.k
        self._check_done()
        m.log.seconds += time.perf_counter() - t0
        return self.view(m.log.events[first:])

    def snapshot(self) -> dict[str, Any]:
        """Return the whole mission as plain JSON data, to resume with :meth:`restore`.

        It holds the scenario's data (as loaded), the state of every robot, trust, the
        operator's requests in flight and the log so far.
        """
        sc = self.scenario
        return {
            "format": SNAPSHOT_FORMAT,
            "scenario": {"source": sc.source, "data": json.loads(json.dumps(dict(sc.raw)))},
            "operator": type(self.state.operator).__name__,
            "state": state_data(self.state),
        }

    @classmethod
    def restore(
        cls,
        data: Mapping[str, Any],
        operator: Operator | None = None,
        scenario: Scenario | None = None,
    ) -> Mission:
        """Resume a mission from :meth:`snapshot`'s data.

        Parameters
        ----------
        data : mapping
            As returned by :meth:`snapshot` (e.g. read back from JSON).
        operator : Operator, optional
            The operator from now on (default: the scenario's simulated operator, seeded as
            the mission was); it is asked
            again the requests that were in flight.
        scenario : Scenario, optional
            The scenario, when it was not loaded from data (default: rebuilt from the
            snapshot's copy of the scenario's data).

        Raises
        ------
        ScenarioError
            When ``data`` is not such a snapshot.
        """
        source = "<snapshot>"
        try:
            if data.get("format") != SNAPSHOT_FORMAT:
                raise ValueError(f"format is {data.get('format')!r}, not {SNAPSHOT_FORMAT!r}")
            if scenario is None:
                sd = data["scenario"]
                if not sd["data"]:
                    raise ValueError("it holds no scenario data: pass the scenario")
                scenario = scenario_from_dict(sd["data"], sd["source"])
            if operator is None:
                operator = simulated_operator(scenario, int(data["state"]["seed"]))
            truth = obstacles_of(scenario.workspace)
            state = state_from_data(
                dict(data["state"]), scenario, operator, truth, lqr_law(scenario.dt)
            )
        except (KeyError, ValueError, TypeError) as exc:
            if isinstance(exc, ScenarioError):
                raise
            raise ScenarioError(f"not a mission snapshot: {exc!r}", source) from None
        mission = cls(scenario, operator, _state=state)
        for i in sorted(state.pending):
            operator.ask(state.pending[i].request, context(state))
        return mission


def run_mission(
    scenario: Scenario,
    seed: int | None = None,
    timeout: float | None = 60.0,
    progress: Callable[[str], None] | None = None,
    operator: Operator | None = None,
    fast: bool = False,
) -> MissionLog:
    """Run the ISR mission of a scenario to its end.

    Parameters
    ----------
    scenario : Scenario
    seed : int, optional
        Overrides the scenario's ``seed``.
    timeout : float or None
        Time limit of each model-checker call, seconds.
    progress : callable, optional
        Called with a short message every :data:`PROGRESS_EVERY` decision steps.
    operator : Operator, optional
        Default: the simulated operator.
    fast : bool
        See :class:`Mission`.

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
    mission = Mission(scenario, operator=operator, seed=seed, timeout=timeout, fast=fast)
    while not mission.done:
        view = mission.step()
        if progress is not None and view.decision % PROGRESS_EVERY == 0:
            progress(
                f"step {view.step}: {view.team_goals_reached}/{view.team_goals} team goals reached"
            )
    return mission.log
