"""The human operator behind one interface: requests, answers, and two operators.

The mission talks to its human supervisor only through an :class:`Operator`. It poses
:class:`OperatorRequest` records and receives :class:`OperatorAnswer` records; both are
plain data with the simulation step they belong to (:mod:`.messages`, re-exported here), so
every exchange can be written to ``run.json`` (``operator_log``) and replayed.

Three kinds of request (thesis section 4.4 and the supervisor of section 4.3.1):

``consent``
    May the operator plan for this trusted robot now? ``details``: ``trust``, ``goal`` (the
    goal's JSON value), ``goal_cell`` [x, y], ``robot_moves`` (moves of the robot's own
    plan to it), ``human_moves`` (the moves of the robot's estimate of a path through the
    gap), ``risky_cells`` (the gap cells that estimate crosses).
``path``
    Give the robot a path in metres. ``details``: ``start`` [x, y] m (the robot's
    position), ``goal`` [x, y] m (the goal cell's midpoint), ``goal_cell``, ``clearance``
    (metres to keep from the obstacles the team has reported).
``arbitrate``
    A conflict the collision protocol could not clear: accept the supervisor's joint plan
    (``details["joint_plan"]``: robot -> list of cells, or None when it found none), or
    draw ``paths`` (robot -> list of [x, y] m). ``robots`` names the robots.

The mission never blocks on an operator: it polls right after asking and at every decision
step, and a request still unanswered after its ``deadline`` (a simulation step, from the
scenario's ``operator.response_budget``) counts as declined.

:class:`SimulatedOperator` is the operator of the thesis's experiments; by default it carries
a seeded :class:`HumanModel` (reaction delays, an unsteady hand, occasional declines), with
``operator.model: ideal`` it answers at once and exactly (:func:`simulated_operator`);
:class:`ReplayOperator` gives the answers recorded in an earlier ``run.json`` or a console
session log, at the recorded steps, so a recorded session reproduces exactly.
"""

from __future__ import annotations

import json
import math
from abc import ABC, abstractmethod
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from shapely.geometry import LineString
from shapely.geometry.base import BaseGeometry

from hri_formal.core.files import read_text
from hri_formal.core.workspace import Workspace
from hri_formal.errors import ScenarioError, SessionLogError
from hri_formal.mission.human import plan_human_path
from hri_formal.mission.messages import REQUEST_KINDS, OperatorAnswer, OperatorRequest, RequestKind
from hri_formal.mission.session import Session, is_session_log, read_session
from hri_formal.scenario.model import Scenario

__all__ = [
    "REQUEST_KINDS",
    "RequestKind",
    "OperatorRequest",
    "OperatorAnswer",
    "OperatorContext",
    "Operator",
    "SimulatedOperator",
    "HumanModel",
    "simulated_operator",
    "ReplayOperator",
]


@dataclass(frozen=True)
class OperatorContext:
    """The read-only view of the mission an operator may use to answer.

    Attributes
    ----------
    workspace : Workspace
        The workspace (its bounds and cells; its obstacles are not all known).
    reported : tuple of shapely geometries
        The obstacles the team has reported so far (what the supervisor sees).
    step : int
        The simulation step now.
    """

    workspace: Workspace
    reported: tuple[BaseGeometry, ...]
    step: int


class Operator(ABC):
    """The human supervisor as the mission sees it (see the module documentation)."""

    @abstractmethod
    def ask(self, request: OperatorRequest, context: OperatorContext) -> None:
        """Take a request; answer it now or later through :meth:`poll`."""

    @abstractmethod
    def poll(self, step: int) -> list[OperatorAnswer]:
        """Return the answers ready at simulation step ``step`` (each returned once)."""

    def notify(self, kind: str, step: int, data: Mapping[str, Any]) -> None:  # noqa: B027
        """Be told of an event: ``human_plan_release``, ``fault``, ``reassignment``, ...

        The default ignores it.
        """


@dataclass(frozen=True)
class HumanModel:
    """A seeded model of a person answering the mission's requests (thesis section 4.4).

    Each request draws from its own generator, seeded by ``(seed, request id)``, so a run is
    reproduced by its seed alone (also after :meth:`Mission.restore`), and different seeds
    give different timings.

    Attributes
    ----------
    dt : float
        Seconds per simulation step (to turn delays into steps).
    reaction_time, reaction_spread : float
        Mean and standard deviation (s) of the delay before a consent answer.
    path_time, path_spread : float
        Mean and standard deviation (s) of the time to draw a path.
    path_noise : float
        Largest displacement of a path's inner points, as a fraction of its clearance.
    decline_rate : float
        Probability of declining a consent that would be given.
    seed : int
    """

    dt: float
    reaction_time: float = 1.0
    reaction_spread: float = 0.5
    path_time: float = 2.0
    path_spread: float = 1.0
    path_noise: float = 0.5
    decline_rate: float = 0.05
    seed: int = 0

    def rng(self, request: OperatorRequest) -> np.random.Generator:
        """Return the generator of one request."""
        return np.random.default_rng([self.seed % 2**32, request.id])

    def delay(self, rng: np.random.Generator, mean: float, spread: float) -> int:
        """Draw a delay in simulation steps: log-normal with this mean and spread (s)."""
        if mean <= 0:
            return 0
        sigma2 = math.log1p((spread / mean) ** 2)
        seconds = float(rng.lognormal(math.log(mean) - sigma2 / 2, math.sqrt(sigma2)))
        return max(0, math.ceil(seconds / self.dt - 1e-9))

    def unsteady(
        self,
        rng: np.random.Generator,
        points: Sequence[tuple[float, float]],
        clearance: float,
        context: OperatorContext,
    ) -> tuple[tuple[float, float], ...]:
        """Displace a path's inner points by at most ``path_noise * clearance`` each.

        The displaced path is kept only when it stays in the workspace and keeps at least
        ``(1 - path_noise) * clearance`` from the reported obstacles (the noise stays
        within the clearance); else the exact path is returned.
        """
        pts = [tuple(map(float, p)) for p in points]
        bound = self.path_noise * clearance
        if bound <= 0 or len(pts) < 3:
            return tuple((p[0], p[1]) for p in pts)
        moved = [pts[0]]
        for p in pts[1:-1]:
            angle = rng.uniform(0.0, 2 * math.pi)
            r = bound * math.sqrt(rng.uniform(0.0, 1.0))
            moved.append((p[0] + r * math.cos(angle), p[1] + r * math.sin(angle)))
        moved.append(pts[-1])
        line = LineString(moved)
        keep = (1 - self.path_noise) * clearance
        inside = context.workspace.bounds.covers(line)
        clear = all(line.distance(o) >= keep - 1e-9 for o in context.reported)
        chosen = moved if inside and clear else pts
        return tuple((p[0], p[1]) for p in chosen)


class SimulatedOperator(Operator):
    """The operator of the thesis's experiments.

    - ``consent``: given when the trust in the request is at least ``consent_threshold``.
    - ``path``: the shortest path from start to goal keeping the requested clearance from
      the reported obstacles (:func:`hri_formal.mission.human.plan_human_path`); declined
      when there is none.
    - ``arbitrate``: the supervisor's joint plan is accepted when there is one.

    Without a ``human`` model every answer comes at once and exactly (the ideal operator).
    With one, a consent comes after a reaction delay and is occasionally declined, and a
    path after the time to draw it, with its inner points displaced within the clearance.

    Parameters
    ----------
    consent_threshold : float
        Least trust to consent; the mission passes the scenario's
        ``operator.consent_threshold`` unless told otherwise.
    human : HumanModel, optional
        The seeded human model (default: none, the ideal operator).
    """

    def __init__(self, consent_threshold: float = 0.0, human: HumanModel | None = None):
        self.consent_threshold = consent_threshold
        self.human = human
        self._ready: list[OperatorAnswer] = []

    def ask(self, request: OperatorRequest, context: OperatorContext) -> None:
        """Answer (now, or after the human model's delay; delivered by :meth:`poll`)."""
        d = request.details
        h = self.human
        rng = h.rng(request) if h is not None else None
        if request.kind == "consent":
            ok = float(d["trust"]) >= self.consent_threshold
            step = request.step
            if h is not None and rng is not None:
                step += h.delay(rng, h.reaction_time, h.reaction_spread)
                ok = ok and float(rng.uniform()) >= h.decline_rate
            self._ready.append(OperatorAnswer(request.id, ok, step))
        elif request.kind == "path":
            clearance = float(d["clearance"])
            path = plan_human_path(
                context.workspace,
                list(context.reported),
                (float(d["start"][0]), float(d["start"][1])),
                (float(d["goal"][0]), float(d["goal"][1])),
                clearance,
            )
            pts: tuple[tuple[float, float], ...] = path.points if path is not None else ()
            step = request.step
            if h is not None and rng is not None:
                step += h.delay(rng, h.path_time, h.path_spread)
                pts = h.unsteady(rng, pts, clearance, context) if pts else pts
            self._ready.append(OperatorAnswer(request.id, path is not None, step, pts))
        else:
            ok = d.get("joint_plan") is not None
            step = request.step
            if h is not None and rng is not None:
                step += h.delay(rng, h.reaction_time, h.reaction_spread)
            self._ready.append(OperatorAnswer(request.id, ok, step))

    def poll(self, step: int) -> list[OperatorAnswer]:
        """Return the answers whose time has come."""
        ready = [a for a in self._ready if a.step <= step]
        self._ready = [a for a in self._ready if a.step > step]
        return ready


def simulated_operator(scenario: Scenario, seed: int | None = None) -> SimulatedOperator:
    """Return the scenario's simulated operator.

    Parameters
    ----------
    scenario : Scenario
        Its ``operator`` settings: ``model`` ``human`` (default) or ``ideal``.
    seed : int, optional
        Seeds the human model (default: the scenario's ``seed``).
    """
    op = scenario.operator
    if op.model == "ideal":
        return SimulatedOperator(op.consent_threshold)
    human = HumanModel(
        dt=scenario.dt,
        reaction_time=op.reaction_time,
        reaction_spread=op.reaction_spread,
        path_time=op.path_time,
        path_spread=op.path_spread,
        path_noise=op.path_noise,
        decline_rate=op.decline_rate,
        seed=scenario.seed if seed is None else seed,
    )
    return SimulatedOperator(op.consent_threshold, human)


class ReplayOperator(Operator):
    """Answers recorded earlier, each delivered at its recorded step.

    Parameters
    ----------
    answers : iterable of OperatorAnswer
        At most one per request id.
    requests : iterable of OperatorRequest, optional
        The requests they answered, as recorded: when given, every request the mission
        asks is checked against the recording (kind, robot, step), so a replay that has
        drifted from its recording is an error, not a different run.
    source : str
        Where the recording came from (for messages).
    key : str
        Where in ``source`` the recording is (for messages): ``operator_log``, ``answers``.

    Raises
    ------
    ScenarioError
        When two answers are given to one request, or (in :meth:`ask`) when the mission
        asks something the recording did not: a request that differs from the recorded one,
        any request of an empty recording, or one whose recorded answer came before it was
        asked. A request that a recording of answers only does not answer expires at its
        deadline, with a sentence in :attr:`warnings`; :meth:`unused` names the answers
        left over at the end (``hri run --replay`` prints both as warnings).
    """

    def __init__(
        self,
        answers: Iterable[OperatorAnswer],
        requests: Iterable[OperatorRequest] = (),
        source: str = "<replay>",
        key: str = "operator_log",
    ):
        self.source = source
        self.key = key
        self._answers: dict[int, OperatorAnswer] = {}
        for a in answers:
            if a.request in self._answers:
                raise ScenarioError(f"two answers to request {a.request}", source)
            self._answers[a.request] = a
        self._requests = {r.id: r for r in requests}
        self._asked: set[int] = set()
        self.warnings: list[str] = []
        """What the replay had to guess (a request with no recorded answer), in order."""

    @classmethod
    def from_log(
        cls, entries: Sequence[Mapping[str, Any]], source: str = "<replay>"
    ) -> ReplayOperator:
        """Build from ``operator_log`` entries (``{"request", "answer", "step"}``).

        Entries whose ``answer`` is null (declined by the deadline) replay as unanswered.
        """
        answers, requests = [], []
        for i, entry in enumerate(entries):
            try:
                requests.append(OperatorRequest.from_json(entry["request"]))
                if entry.get("answer") is not None:
                    answers.append(OperatorAnswer.from_json(entry["answer"]))
            except (ValueError, KeyError, TypeError) as exc:
                raise ScenarioError(str(exc), source, f"operator_log[{i}]") from None
        return cls(answers, requests, source)

    @classmethod
    def from_session(cls, session: Session) -> ReplayOperator:
        """Build from a console session log's ``request`` and ``answer`` records.

        Requests that expired unanswered have no ``answer`` record and replay as
        unanswered (declined at their deadline), as they were.

        Raises
        ------
        SessionLogError
            When a request or answer record is malformed (the message names its line).
        """
        answers, requests = [], []
        for i, record in enumerate(session.records):
            try:
                if record["type"] == "request":
                    requests.append(OperatorRequest.from_json(record["request"]))
                elif record["type"] == "answer":
                    answers.append(OperatorAnswer.from_json(record["answer"]))
            except (ValueError, KeyError, TypeError) as exc:
                line = session.lines[i] if i < len(session.lines) else None
                raise SessionLogError(str(exc), session.path, line, key=record["type"]) from None
        return cls(answers, requests, str(session.path), "request records")

    @classmethod
    def from_file(cls, path: str | Path) -> ReplayOperator:
        """Read a ``run.json``, a console session log or an ``{"answers": [...]}`` file.

        A ``run.json`` gives its ``operator_log``; a session log (JSON Lines,
        :mod:`hri_formal.mission.session`) its ``request`` and ``answer`` records; the
        third a list of answers (with optional ``"requests"``).

        Raises
        ------
        ScenarioError
            When the file cannot be read, is not JSON, or holds none of these.
        SessionLogError
            When it is a session log with a malformed record.
        """
        source = str(path)
        text = read_text(path, "operator recording")  # bounded, UTF-8, offsets in errors
        if is_session_log(text):
            return cls.from_session(read_session(path))

        def no_constant(token: str) -> Any:
            raise ValueError(f"{token} is not a JSON number")

        try:
            data = json.loads(text, parse_constant=no_constant)
        except json.JSONDecodeError as exc:
            raise ScenarioError(
                f"invalid JSON: line {exc.lineno}, column {exc.colno}: {exc.msg}", source
            ) from None
        except ValueError as exc:
            raise ScenarioError(f"invalid JSON: {exc}", source) from None
        if isinstance(data, Mapping) and isinstance(data.get("operator_log"), list):
            return cls.from_log(data["operator_log"], source)
        if isinstance(data, Mapping) and isinstance(data.get("answers"), list):
            try:
                answers = [OperatorAnswer.from_json(a) for a in data["answers"]]
                requests = [OperatorRequest.from_json(r) for r in data.get("requests") or ()]
            except (ValueError, TypeError, AttributeError) as exc:
                raise ScenarioError(str(exc), source, "answers") from None
            return cls(answers, requests, source, "answers")
        raise ScenarioError(
            "not an operator recording: expected a run.json with 'operator_log', a console "
            "session log (JSON Lines) or {\"answers\": [...]}",
            source,
        )

    def ask(self, request: OperatorRequest, context: OperatorContext) -> None:
        """Note the request; check it against the recording when there is one."""
        recorded = self._requests.get(request.id)
        if self._requests and (
            recorded is None
            or (recorded.kind, recorded.robot, recorded.step)
            != (request.kind, request.robot, request.step)
        ):
            was = (
                f"a {recorded.kind} request for {recorded.robot} at step {recorded.step}"
                if recorded is not None
                else "no such request"
            )
            raise ScenarioError(
                f"the replayed mission asks request {request.id}, a {request.kind} request "
                f"for {request.robot} at step {request.step}, but the recording has {was}",
                self.source,
                self.key,
            )
        what = f"request {request.id}, a {request.kind} request for {request.robot} at step"
        answer = self._answers.get(request.id)
        if recorded is None and answer is None:
            if not self._requests and not self._answers and not self._asked:
                raise ScenarioError(
                    f"the replayed mission asks {what} {request.step}, but the recording "
                    "is empty (no request, no answer)",
                    self.source,
                    self.key,
                )
            self.warnings.append(
                f"{self.source}: {self.key}: no recorded answer to {what} {request.step}; "
                f"it expires at its deadline (step {request.deadline})"
            )
        if answer is not None and answer.step < request.step:
            raise ScenarioError(
                f"the recorded answer to {what} {request.step} is applied at step "
                f"{answer.step}, before the request is asked (a recording of another mission?)",
                self.source,
                self.key,
            )
        self._asked.add(request.id)

    def unused(self) -> list[str]:
        """Return a sentence for each recorded answer the mission never asked for.

        Call it when the mission is done: a recording of another mission leaves answers
        over.
        """
        return [
            f"{self.source}: {self.key}: the recorded answer to request {rid} was never "
            "used (the mission asked no such request)"
            for rid in sorted(self._answers)
            if rid not in self._asked
        ]

    def poll(self, step: int) -> list[OperatorAnswer]:
        """Return the recorded answers to asked requests whose step has come."""
        ready = [
            a for rid, a in sorted(self._answers.items()) if rid in self._asked and a.step <= step
        ]
        for a in ready:
            del self._answers[a.request]
        return ready
