"""The mission of a console session, run in a worker thread at a chosen speed.

The worker thread owns the :class:`~hri_formal.mission.Mission`: it steps it one decision
step at a time (NuSMV planning included, so the server's event loop never waits for it),
paces the steps to ``speed`` times real time, and publishes a new view after every step
and at every simulation step in between (the robots' positions along their trajectories).
Everything the person does and everything the mission asks is written to the session log
as it happens. When the mission is done the runner writes ``run.json`` and the figures.

The mission starts paused; ``resume`` starts it. ``step`` runs one decision step while
paused.
"""

from __future__ import annotations

import copy
import threading
import time
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any

from hri_formal.console.api import MAX_SPEED, BadRequest
from hri_formal.console.operator import ConsoleOperator
from hri_formal.console.view import mission_view, scenario_view
from hri_formal.core.workspace import Workspace
from hri_formal.mission.session import SessionWriter
from hri_formal.mission.simulated_session import decision_record, session_header
from hri_formal.scenario.model import Scenario

__all__ = ["MissionRunner"]

_FRAME_SECONDS = 0.05  # publish intermediate positions at most this often


class MissionRunner:
    """A mission driven by a console.

    Parameters
    ----------
    scenario : Scenario
    out : Path
        Output folder (``run.json``, figures).
    session_path : Path
        The session log to write.
    scenario_file : Path, optional
        Recorded (with its hash) in the session log.
    seed : int, optional
        Overrides the scenario's seed.
    speed : float
        Mission seconds per wall-clock second.
    timeout : float or None
        Time limit of each model-checker call, seconds.
    write_outputs : callable, optional
        Called with the mission's log and ``out`` when the mission is done; writes
        ``run.json`` and the figures (the same code as ``hri run``) and returns the paths.
    hide_unsensed : bool
        Leave obstacles no robot has sensed out of the view.
    on_done : callable, optional
        Called with the runner when the outputs are written.
    """

    def __init__(
        self,
        scenario: Scenario,
        out: Path,
        session_path: Path,
        scenario_file: Path | None = None,
        seed: int | None = None,
        speed: float = 1.0,
        timeout: float | None = 60.0,
        write_outputs: Callable[[Any, Path], list[Path]] | None = None,
        hide_unsensed: bool = False,
        on_done: Callable[[MissionRunner], None] | None = None,
    ):
        from hri_formal.mission import Mission

        if not 0 < speed <= MAX_SPEED:
            raise ValueError(f"speed must lie in (0, {MAX_SPEED}], got {speed}")
        self.scenario = scenario
        self.out = out
        self.write_outputs = write_outputs
        self.hide_unsensed = hide_unsensed
        self.on_done = on_done
        self.seed = scenario.seed if seed is None else seed
        self.operator = ConsoleOperator(None)
        self.mission = Mission(scenario, operator=self.operator, seed=self.seed, timeout=timeout)
        # the log only once the mission could start (a bad scenario leaves no file)
        self.session = SessionWriter(
            session_path,
            session_header(scenario, scenario_file, self.seed, "console"),
            scenario.dt,
        )
        self.operator.session = self.session
        self._cond = threading.Condition()
        self.paused = True
        self.started = False
        self.speed = float(speed)
        self._steps_wanted = 0
        self._stop = False
        self.busy_since: float | None = None
        self.done = False
        self.done_reason: str | None = None
        self.error: str | None = None
        self.written: list[str] = []
        self.reports: dict[str, float] = {}
        self._events_logged = 0
        self._cache: dict[frozenset[int], Workspace] = {}
        self._scenario_json = scenario_view(scenario, hide_unsensed)
        self._view_lock = threading.Lock()
        self.version = 0
        self._view: dict[str, Any] = {}
        self._publish()
        self._thread = threading.Thread(target=self._main, name="hri-mission", daemon=True)

    # -- the view --------------------------------------------------------------------------
    @property
    def step(self) -> int:
        """The mission's simulation step now."""
        return int(self.mission.state.step)

    def _publish(
        self, positions: dict[str, list[float]] | None = None, step: int | None = None
    ) -> None:
        view = mission_view(self.mission.state, self.hide_unsensed, self._cache)
        if positions is not None and step is not None:
            view["step"] = step
            view["time"] = round(step * self.scenario.dt, 3)
            for rid, pos in positions.items():
                view["robots"][rid]["position"] = pos
        with self._view_lock:
            self._view = view
            self.version += 1

    def _bump(self) -> None:
        """Mark the view changed (the event stream sends it again)."""
        with self._view_lock:
            self.version += 1

    def scenario_json(self) -> dict[str, Any]:
        """Return the scenario view (``GET /api/scenario``)."""
        return self._scenario_json

    def requests_json(self) -> list[dict[str, Any]]:
        """Return the open requests (``GET /api/requests``)."""
        return [r.to_json() for r in self.operator.open_requests()]

    def state_json(self) -> dict[str, Any]:
        """Return the live view (``GET /api/state``)."""
        with self._view_lock:
            view = copy.copy(self._view)
        view.update(self.tick_json())
        view["requests"] = self.requests_json()
        view["reports"] = dict(self.reports)
        view["done_reason"] = self.done_reason
        view["outputs"] = list(self.written)
        view["error"] = self.error
        return view

    def tick_json(self) -> dict[str, Any]:
        """Return the small status sent between changes (the event stream's ``tick``)."""
        busy = self.busy_since
        return {
            "paused": self.paused,
            "started": self.started,
            "speed": self.speed,
            "done": self.done,
            "busy": busy is not None and time.monotonic() - busy > 0.2,
            "mission_step": self.step,
        }

    # -- the person's actions --------------------------------------------------------------
    def control(self, action: str, speed: float | None = None) -> dict[str, Any]:
        """Pause, resume, step or change the speed; log it; return the new status."""
        if self.done:
            raise BadRequest("the mission is over", "action", 409)
        with self._cond:
            if action == "pause":
                self.paused = True
            elif action == "resume":
                self.paused = False
                self.started = True
            elif action == "step":
                if not self.paused:
                    raise BadRequest("'step' works while paused", "action", 409)
                self.started = True
                self._steps_wanted += 1
            elif action == "speed":
                assert speed is not None
                self.speed = float(speed)
            self._cond.notify_all()
        extra = {"speed": self.speed} if action == "speed" else {}
        self.session.write("control", self.step, action=action, **extra)
        self._bump()
        return self.tick_json()

    def report_trust(self, robot: str, trust: float) -> None:
        """Log the person's trust in a robot (a ``trust_report`` record)."""
        if robot not in self.mission.state.robots:
            raise BadRequest(f"no robot {robot!r}", "robot", 400)
        if self.done:
            raise BadRequest("the mission is over", "robot", 409)
        self.reports[robot] = float(trust)
        self.session.write("trust_report", self.step, robot=robot, trust=float(trust))
        self._bump()

    def submit_answer(self, body: Any) -> Any:
        """Check and queue an answer (see :meth:`ConsoleOperator.submit`)."""
        if self.done:
            raise BadRequest("the mission is over", "request", 409)
        req = self.operator.submit(body, self.step)
        self._bump()
        return req

    # -- the worker thread -----------------------------------------------------------------
    def start(self) -> None:
        """Start the worker thread (the mission itself waits for ``resume``)."""
        self._thread.start()

    def stop(self, wait: float = 5.0) -> None:
        """Ask the worker to stop and wait for it; close the session log."""
        with self._cond:
            self._stop = True
            self._cond.notify_all()
        if self._thread.is_alive():
            self._thread.join(wait)
        self.session.close()

    def wait_done(self, timeout: float | None = None) -> bool:
        """Wait until the mission is done; return whether it is."""
        with self._cond:
            return self._cond.wait_for(lambda: self.done or self.error is not None, timeout)

    def _main(self) -> None:
        try:
            self._loop()
        except Exception as exc:  # the page shows it; the log keeps the trace
            self.error = f"{type(exc).__name__}: {exc}"
            self.session.write(
                "end",
                self.step,
                done_reason=f"error: {self.error}",
                steps=self.step,
                traceback=traceback.format_exc(),
            )
            with self._cond:
                self._cond.notify_all()
            self._bump()

    def _loop(self) -> None:
        sc = self.scenario
        while True:
            with self._cond:
                self._cond.wait_for(lambda: self._stop or not self.paused or self._steps_wanted > 0)
                if self._stop:
                    return
                if self.paused:
                    self._steps_wanted -= 1
            t0 = time.monotonic()
            self.operator.expire(self.step)
            self.operator.release()
            before = self.step
            self.busy_since = t0
            self.mission.step()
            self.busy_since = None
            self._log_step()
            if self.mission.done:
                self._finish()
                return
            after = self.step
            self._play(before, after, t0, sc.dt)

    def _play(self, before: int, after: int, t0: float, dt: float) -> None:
        """Publish the positions of the simulation steps ``before+1 .. after`` at pace."""
        n = max(0, after - before)
        if n == 0:
            self._publish()
            return
        budget = n * dt / self.speed
        frames = max(1, min(n, int(budget / _FRAME_SECONDS)))
        logs = self.mission.state.log.robots
        for f in range(1, frames + 1):
            j = before + round(n * f / frames)
            wake = t0 + budget * f / frames
            pause = wake - time.monotonic()
            if pause > 0:
                with self._cond:
                    if self._cond.wait_for(lambda: self._stop, pause):
                        return
            if f == frames:
                self._publish()
                break
            positions = {}
            for rid, log in logs.items():
                back = after - j
                traj = log.trajectory
                k = len(traj) - 1 - back
                if 0 <= k < len(traj):
                    positions[rid] = [round(traj[k][1], 3), round(traj[k][2], 3)]
            self._publish(positions, j)

    def _log_step(self) -> None:
        m = self.mission.state
        events = m.log.events
        for ev in events[self._events_logged :]:
            self.session.write("event", int(ev.get("step", m.step)), event=ev)
        self._events_logged = len(events)
        self.session.write("decision", m.step, **decision_record(m))

    def _finish(self) -> None:
        m = self.mission
        if self.write_outputs is not None:
            self.written.extend(p.name for p in self.write_outputs(m.log, self.out))
        self.done_reason = str(m.done_reason)
        self.session.write(
            "end",
            self.step,
            done_reason=self.done_reason,
            steps=self.step,
            outputs=list(self.written),
        )
        self.session.close()
        with self._cond:
            self.done = True
            self.paused = True
            self._cond.notify_all()
        self._publish()
        if self.on_done is not None:
            self.on_done(self)
