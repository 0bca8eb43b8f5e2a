"""A mission run as recorded in ``run.json``: what its figures and its report read.

:class:`RunRecord` is built from the ``run.json`` document alone (its ``scenario_data`` gives
the map, its ``obstacles`` the true obstacles numbered as the ``obstacle_detected`` events
name them), so figures can be drawn again long after the run, without the sensing code or
the simulation.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

from shapely.geometry import Polygon, box

from hri_formal.core.workspace import Cell
from hri_formal.errors import ScenarioError
from hri_formal.mission.sensing import Obstacle
from hri_formal.scenario.model import Scenario

__all__ = ["RunRecord", "Interval", "load_json"]

_REQUIRED = ("scenario_data", "obstacles", "robots", "events", "steps", "dt", "steps_per_move")


def load_json(path: Path) -> dict[str, Any]:
    """Read a JSON output file; a missing or broken file is a :class:`ScenarioError`."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ScenarioError(f"cannot read the file: {exc.strerror or exc}", str(path)) from None
    except json.JSONDecodeError as exc:
        raise ScenarioError(f"invalid JSON: line {exc.lineno}: {exc.msg}", str(path)) from None
    if not isinstance(data, dict):
        raise ScenarioError("expected a JSON object", str(path))
    return data


@dataclass(frozen=True)
class Interval:
    """A stretch of simulation steps ``[start, end)`` of one robot.

    Attributes
    ----------
    robot : str
    start, end : int
    kind : str
        For human plans: how it ended, ``"end"`` (the path was followed to its end),
        ``"release"`` (dropped near an obstacle: a fault) or ``"running"`` (at the end of
        the run).
    data : dict
        The ``human_plan_start`` event.
    """

    robot: str
    start: int
    end: int
    kind: str
    data: Mapping[str, Any]


@dataclass(frozen=True)
class RunRecord:
    """A ``run.json`` document with the values its figures need.

    Attributes
    ----------
    doc : dict
        The document.
    scenario : Scenario
        Rebuilt from ``doc["scenario_data"]``.
    obstacles : tuple of Obstacle
        The true obstacles, from ``doc["obstacles"]``.
    source : str
        Where the document came from (for error messages).
    """

    doc: Mapping[str, Any]
    scenario: Scenario
    obstacles: tuple[Obstacle, ...]
    source: str = "run.json"

    @classmethod
    def from_doc(cls, doc: Mapping[str, Any], source: str = "run.json") -> RunRecord:
        """Build a record from a ``run.json`` document.

        Raises
        ------
        ScenarioError
            When a key the figures need is missing (a ``run.json`` written before they
            were recorded) or the scenario it carries does not load.
        """
        from hri_formal.scenario.load import scenario_from_dict

        for key in _REQUIRED:
            if key not in doc:
                raise ScenarioError(
                    "missing key: write the run again with this version of hri", source, key
                )
        scenario = scenario_from_dict(doc["scenario_data"], f"{source}: scenario_data")
        obstacles = []
        for i, entry in enumerate(doc["obstacles"]):
            cells = frozenset((int(x), int(y)) for x, y in entry["cells"])
            if entry.get("cell") is not None:
                x, y = entry["cell"]
                s = scenario.workspace.cell_size
                geom: Polygon = box(x * s, y * s, (x + 1) * s, (y + 1) * s)
                cell: Cell | None = (int(x), int(y))
            elif entry.get("polygon"):
                geom, cell = Polygon(entry["polygon"]), None
            else:
                raise ScenarioError(
                    "an obstacle needs a cell or a polygon", source, f"obstacles[{i}]"
                )
            obstacles.append(Obstacle(int(entry["index"]), geom, cell, cells))
        return cls(doc, scenario, tuple(obstacles), source)

    @classmethod
    def load(cls, path: Path) -> RunRecord:
        """Read ``run.json`` (see :meth:`from_doc`)."""
        return cls.from_doc(load_json(path), str(path))

    # -- simple views ---------------------------------------------------------------------
    @property
    def name(self) -> str:
        """The scenario's name."""
        return str(self.doc.get("scenario", self.scenario.name))

    @property
    def steps(self) -> int:
        """Simulation steps run."""
        return int(self.doc["steps"])

    @property
    def dt(self) -> float:
        """Seconds per simulation step."""
        return float(self.doc["dt"])

    @property
    def events(self) -> list[dict[str, Any]]:
        """The recorded events."""
        return list(self.doc["events"])

    @property
    def robot_ids(self) -> list[str]:
        """Robot ids in scenario order."""
        return [r.id for r in self.scenario.robots]

    @property
    def known(self) -> bool:
        """Whether every obstacle was known from the start (``obstacles_known``)."""
        return self.scenario.obstacles_known

    def robot(self, rid: str) -> Mapping[str, Any]:
        """Return robot ``rid``'s record (``cells``, ``trajectory``, ``trust``, ``modes``)."""
        return self.doc["robots"][rid]

    def trajectory(self, rid: str, until: int | None = None) -> list[list[float]]:
        """Return robot ``rid``'s ``[time, x, y]`` rows up to simulation step ``until``."""
        rows = self.robot(rid)["trajectory"]
        if until is None:
            return list(rows)
        limit = until * self.dt + 1e-9
        return [row for row in rows if row[0] <= limit]

    def position(self, rid: str, step: int) -> tuple[float, float]:
        """Return robot ``rid``'s position in metres at simulation step ``step``."""
        rows = self.trajectory(rid, step) or self.robot(rid)["trajectory"][:1]
        return float(rows[-1][1]), float(rows[-1][2])

    def cell(self, rid: str, step: int) -> Cell:
        """Return robot ``rid``'s cell at simulation step ``step``."""
        best = self.robot(rid)["cells"][0]
        for row in self.robot(rid)["cells"]:
            if row[0] > step:
                break
            best = row
        return int(best[1]), int(best[2])

    def trust_at(self, rid: str, step: int) -> float:
        """Return the trust in robot ``rid`` at simulation step ``step``."""
        value = self.robot(rid)["trust"][0][1]
        for s, t in self.robot(rid)["trust"]:
            if s > step:
                break
            value = t
        return float(value)

    def mode_at(self, rid: str, step: int) -> str:
        """Return robot ``rid``'s mode (robot, human, returning, done) at ``step``."""
        mode = "robot"
        for s, m in self.robot(rid)["modes"]:
            if s > step:
                break
            mode = m
        return str(mode)

    # -- derived from the events ----------------------------------------------------------
    @cached_property
    def detected_at(self) -> dict[int, int]:
        """The step at which the team first detected each obstacle (index to step).

        From the ``obstacle_detected`` events: the ``obstacle`` index decides (a cell may
        be covered by two polygons); an event without an index marks every obstacle
        covering its ``cell``. With ``obstacles_known`` every obstacle maps to 0.
        """
        if self.known:
            return {o.index: 0 for o in self.obstacles}
        first: dict[int, int] = {}
        for e in self.doc["events"]:
            if e["type"] != "obstacle_detected":
                continue
            if e.get("obstacle") is not None:
                hit = [int(e["obstacle"])]
            else:
                cell = tuple(e["cell"])
                hit = [o.index for o in self.obstacles if cell in o.cells]
            for i in hit:
                first[i] = min(first.get(i, e["step"]), e["step"])
        return first

    @cached_property
    def human_plans(self) -> list[Interval]:
        """Every human-planned stretch: from ``human_plan_start`` to its end or release."""
        out: list[Interval] = []
        open_: dict[str, dict[str, Any]] = {}
        for e in self.doc["events"]:
            rid = e.get("robot")
            if e["type"] == "human_plan_start":
                open_[rid] = e
            elif e["type"] in ("human_plan_end", "human_plan_release") and rid in open_:
                start = open_.pop(rid)
                kind = "end" if e["type"] == "human_plan_end" else "release"
                out.append(Interval(rid, start["step"], e["step"], kind, start))
        for rid, start in open_.items():
            out.append(Interval(rid, start["step"], self.steps, "running", start))
        return sorted(out, key=lambda i: (i.start, i.robot))

    def goal_owner(self) -> dict[str, str]:
        """Return, for each goal reached (its JSON as text), the robot that first reached it."""
        owner: dict[str, str] = {}
        for e in self.doc["events"]:
            if e["type"] == "goal_reached":
                owner.setdefault(json.dumps(e["goal"]), e["robot"])
        return owner

    def plan_at(self, rid: str, step: int) -> tuple[list[Cell], str]:
        """Return the cells robot ``rid`` still planned to visit at ``step``, and who planned.

        The plan is the last one recorded at or before ``step``: the robot's ``replan`` (or
        its plan in the team's ``improve`` event), the supervisor's joint plan or a human
        plan (``human_plan_start``; none once it ends or is released, until the robot plans
        again), without the cells already passed.
        ``who`` is ``"robot"``, ``"supervisor"`` or ``"human"``.
        """
        plan: list[Cell] = []
        who = "robot"
        for e in self.doc["events"]:
            if e["step"] > step:
                break
            kind = e["type"]
            if kind == "replan" and e.get("robot") == rid and "plan" in e:
                plan, who = [(int(x), int(y)) for x, y in e["plan"]], "robot"
            elif kind == "improve" and rid in e.get("plans", {}):  # the team's improved plan
                plan, who = [(int(x), int(y)) for x, y in e["plans"][rid]], "robot"
            elif kind == "supervisor" and rid in e.get("plans", {}):
                plan, who = [(int(x), int(y)) for x, y in e["plans"][rid]], "supervisor"
            elif kind == "human_plan_start" and e.get("robot") == rid:
                plan, who = [(int(x), int(y)) for x, y in e.get("cells", [])], "human"
            elif kind in ("human_plan_end", "human_plan_release") and e.get("robot") == rid:
                plan, who = [], "robot"  # the robot plans again (or first goes back)
        return self._ahead(rid, step, plan), who

    def _ahead(self, rid: str, step: int, plan: list[Cell]) -> list[Cell]:
        here = self.cell(rid, step)
        if here in plan:
            return plan[plan.index(here) :]
        return [here, *plan] if plan else []
