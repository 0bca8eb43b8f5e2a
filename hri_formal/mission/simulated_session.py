"""Session logs without a person: the simulated operator and a simulated trust report.

:func:`simulate_session` runs a mission with the :class:`SimulatedOperator` and writes the
session log a console run would (requests, answers, events, the trust model's inputs after
every decision step) plus the trust reports of a simulated participant whose "true" trust
is the model's, with the scenario's coefficients, and who reports it with Gaussian noise
(seeded). ``hri fit-trust`` on such logs must give the scenario's coefficients back; the
tests check it. :func:`decision_record` is the ``decision`` record both this and the
console write.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from hri_formal.mission.human_planning import p_human
from hri_formal.mission.log import MissionLog
from hri_formal.mission.loop import Mission
from hri_formal.mission.operator import (
    Operator,
    OperatorAnswer,
    OperatorContext,
    OperatorRequest,
    SimulatedOperator,
)
from hri_formal.mission.session import SessionWriter, file_sha256
from hri_formal.mission.state import MissionState
from hri_formal.scenario.model import Scenario

__all__ = ["session_header", "decision_record", "LoggedOperator", "simulate_session"]


def session_header(
    sc: Scenario, scenario_file: Path | None, seed: int, source: str
) -> dict[str, Any]:
    """Return the ``session`` record's fields (see :mod:`hri_formal.mission.session`)."""
    import dataclasses

    return {
        "source": source,
        "scenario": sc.name,
        "scenario_file": None if scenario_file is None else str(scenario_file),
        "scenario_sha256": None if scenario_file is None else file_sha256(scenario_file),
        "seed": int(seed),
        "dt": sc.dt,
        "robots": [r.id for r in sc.robots],
        "initial_trust": {r.id: r.initial_trust for r in sc.robots},
        "trust": dataclasses.asdict(sc.trust),
        "operator": dataclasses.asdict(sc.operator),
    }


def decision_record(m: MissionState) -> dict[str, Any]:
    """Return the trust model's inputs and trust of every robot now (a ``decision`` record).

    Called after a decision step, it gives the values eq. 4.3 used in that step:
    :math:`N_O`, :math:`N_G`, :math:`N_H` and :math:`P_H` (eq. 4.6) per robot, and
    :math:`\\gamma` (eq. 4.5).
    """
    return {
        "gamma": round(m.gamma, 12),
        "pairing": m.operator_with,
        "robots": {
            rid: {
                "obstacles": m.robots[rid].counters.obstacles_detected,
                "goals": m.robots[rid].counters.goals_reached,
                "faults": m.robots[rid].counters.faults,
                "p_human": p_human(m, rid),
                "trust": m.trust.trust(rid),
            }
            for rid in m.order
        },
    }


class LoggedOperator(Operator):
    """An operator that writes every request and answer of another to a session log.

    Parameters
    ----------
    inner : Operator
    session : SessionWriter
    by : str
        The ``by`` of the ``answer`` records (e.g. ``"simulated"``).
    """

    def __init__(self, inner: Operator, session: SessionWriter, by: str = "simulated"):
        self.inner = inner
        self.session = session
        self.by = by

    def ask(self, request: OperatorRequest, context: OperatorContext) -> None:
        """Log the request and pass it on."""
        self.session.write("request", request.step, request=request.to_json())
        self.inner.ask(request, context)

    def poll(self, step: int) -> list[OperatorAnswer]:
        """Pass the inner operator's answers on, logging each."""
        answers = self.inner.poll(step)
        for a in answers:
            self.session.write("answer", step, answer=a.to_json(), by=self.by)
        return answers

    def notify(self, kind: str, step: int, data: Mapping[str, Any]) -> None:
        """Pass the notification on."""
        self.inner.notify(kind, step, data)


def simulate_session(
    scenario: Scenario,
    path: str | Path,
    seed: int = 0,
    noise: float = 0.02,
    report_every: int = 1,
    timeout: float | None = 60.0,
    scenario_file: Path | None = None,
) -> MissionLog:
    """Run a mission with the simulated operator and write its session log.

    Parameters
    ----------
    scenario : Scenario
        Its ``trust`` block holds the simulated participant's true coefficients.
    path : str or Path
        The session log to write.
    seed : int
        Seeds the report noise (the mission itself uses the scenario's seed).
    noise : float
        Standard deviation of the report noise; reports are kept in [0, 1].
    report_every : int
        The participant reports every robot's trust after every ``report_every``-th
        decision step.
    timeout : float or None
        Time limit of each model-checker call, seconds.
    scenario_file : Path, optional
        Recorded in the header.

    Returns
    -------
    MissionLog
    """
    if report_every < 1:
        raise ValueError(f"report_every must be at least 1, got {report_every}")
    if noise < 0:
        raise ValueError(f"noise must be non-negative, got {noise}")
    rng = np.random.default_rng(seed)
    session = SessionWriter(
        path, session_header(scenario, scenario_file, scenario.seed, "simulated"), scenario.dt
    )
    try:
        operator = LoggedOperator(SimulatedOperator(scenario.operator.consent_threshold), session)
        mission = Mission(scenario, operator=operator, timeout=timeout)
        logged = 0
        while not mission.done:
            mission.step()
            m = mission.state
            for ev in m.log.events[logged:]:
                session.write("event", int(ev["step"]), event=ev)
            logged = len(m.log.events)
            record = decision_record(m)
            session.write("decision", m.step, **record)
            if m.k % report_every == 0:
                for rid, values in record["robots"].items():
                    y = float(np.clip(values["trust"] + rng.normal(0.0, noise), 0.0, 1.0))
                    session.write("trust_report", m.step, robot=rid, trust=y)
        session.write(
            "end",
            mission.state.step,
            done_reason=str(mission.done_reason),
            steps=mission.state.step,
        )
    finally:
        session.close()
    return mission.log
