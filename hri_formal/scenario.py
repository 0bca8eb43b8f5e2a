"""Scenario files: YAML in, validated domain values out.

A scenario names a workspace, the robots and what they must achieve::

    name: demo
    workspace:
      cols: 10
      rows: 10
      cell_size: 1.0              # metres, default 1.0
      connectivity: 4             # 4 or 8, default 4
      obstacles:                  # cells [x, y] or polygons in metres
        - [3, 4]
        - polygon: [[2.2, 5.1], [2.8, 5.1], [2.8, 5.9]]
      regions:                    # optional named regions: cells or a polygon
        goal_a: [[1, 8], [2, 8]]
        dock: {polygon: [[0, 0], [2, 0], [2, 1]]}
    robots:
      - id: r1
        start: [0, 0]
        goals: [[9, 9]]           # optional: goals fixed for this robot (cells or regions)
        final_goals: [[9, 0]]     # optional
    goals: [[3, 7], goal_a]       # goals for the team (one robot per goal)
    final_goals: []
    assignment: {r1: [[3, 7]]}    # optional: which robot takes which team goals
    spec: "G !(x5y5)"             # optional extra LTL over the labels, conjoined
    seed: 0

Every error (unknown key, wrong type, a cell off the grid, a start or goal inside an
obstacle, two robots in one start cell, an LTL syntax error, ...) raises
:class:`~hri_formal.errors.ScenarioError` naming the file, the key path (e.g.
``robots[0].start``) and the value.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Union

import yaml
from pydantic import BaseModel, ConfigDict, Field, StrictFloat, StrictInt, ValidationError
from shapely.geometry import Polygon

from hri_formal.errors import ScenarioError, SpecSyntaxError
from hri_formal.ltl.ast import TRUE, Formula
from hri_formal.ltl.parser import parse
from hri_formal.workspace import Cell, Workspace, cell_prop, parse_cell_prop

__all__ = [
    "Goal",
    "Robot",
    "TrustParams",
    "OperatorParams",
    "ProtocolParams",
    "Scenario",
    "load_scenario",
    "scenario_from_dict",
]


# -- schema (pydantic: types and unknown keys) ----------------------------------------------

_Num = Union[StrictInt, StrictFloat]  # noqa: UP007 - pydantic union of annotated types
_CellIn = Annotated[list[StrictInt], Field(min_length=2, max_length=2)]
_Point = Annotated[list[_Num], Field(min_length=2, max_length=2)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)


class _PolygonIn(_Strict):
    polygon: Annotated[list[_Point], Field(min_length=3)]


class _WorkspaceIn(_Strict):
    cols: Annotated[StrictInt, Field(ge=1, le=2000)]
    rows: Annotated[StrictInt, Field(ge=1, le=2000)]
    cell_size: Annotated[_Num, Field(gt=0)] = 1.0
    connectivity: StrictInt = 4
    obstacles: list[_CellIn | _PolygonIn] = []
    regions: dict[str, list[_CellIn] | _PolygonIn] = {}


_GoalIn = Union[_CellIn, str]  # noqa: UP007


class _RobotIn(_Strict):
    id: str
    start: _CellIn
    goals: list[_GoalIn] = []
    final_goals: list[_GoalIn] = []
    sensor_range: Annotated[_Num, Field(gt=0)] | None = None
    comm_range: Annotated[_Num, Field(gt=0)] | None = None
    priority: StrictInt | None = None
    initial_trust: Annotated[_Num, Field(ge=0, le=1)] = 0.5


class _TrustIn(_Strict):
    A: _Num = 1.0
    B1: _Num = 0.02
    B2: _Num = 0.02
    C1: _Num = 0.05
    C2: _Num = 0.05
    D1: _Num = 0.2
    D2: _Num = 0.2
    C_O: Annotated[_Num, Field(ge=0)] = 1.0
    C_G: Annotated[_Num, Field(ge=0)] = 2.0
    C_H: Annotated[_Num, Field(le=0)] = -1.0


class _OperatorIn(_Strict):
    consent_threshold: Annotated[_Num, Field(ge=0, le=1)] = 0.6
    tau: Annotated[_Num, Field(ge=1)] = 50.0
    release_distance: Annotated[_Num, Field(ge=0)] = 0.15
    clearance: Annotated[_Num, Field(ge=0)] = 0.3
    min_gain: Annotated[StrictInt, Field(ge=1)] = 2


class _ProtocolIn(_Strict):
    min_separation: Annotated[_Num, Field(ge=0)] | None = None
    wait_bound: Annotated[StrictInt, Field(ge=1)] = 6
    replan_bound: Annotated[StrictInt, Field(ge=1)] = 3
    local_margin: Annotated[StrictInt, Field(ge=0)] = 2
    steps_per_move: Annotated[StrictInt, Field(ge=2, le=200)] = 10
    planning_rounds: Annotated[StrictInt, Field(ge=1, le=20)] = 3


class _ScenarioIn(_Strict):
    name: str
    description: str = ""
    workspace: _WorkspaceIn
    robots: Annotated[list[_RobotIn], Field(min_length=1)]
    goals: list[_GoalIn] = []
    final_goals: list[_GoalIn] = []
    assignment: dict[str, list[_GoalIn]] | None = None
    spec: str | None = None
    seed: StrictInt = 0
    obstacles_known: bool = False
    trust: _TrustIn = _TrustIn()
    operator: _OperatorIn = _OperatorIn()
    protocol: _ProtocolIn = _ProtocolIn()
    max_steps: Annotated[StrictInt, Field(ge=1)] = 5000
    dt: Annotated[_Num, Field(gt=0, le=10)] = 0.1


# -- domain values --------------------------------------------------------------------------


@dataclass(frozen=True)
class Goal:
    """A goal: the proposition that marks it and the cells where it holds.

    Attributes
    ----------
    prop : str
        ``x{X}y{Y}`` for a cell goal, or a region name.
    cells : frozenset of Cell
        Where the goal is reached.
    """

    prop: str
    cells: frozenset[Cell]

    @property
    def cell(self) -> Cell | None:
        """The cell of a single-cell goal, else None."""
        return parse_cell_prop(self.prop)

    def to_json(self) -> Any:
        """Return ``[x, y]`` for a cell goal, the region name otherwise."""
        c = self.cell
        return [c[0], c[1]] if c is not None else self.prop


@dataclass(frozen=True)
class Robot:
    """A robot of a scenario.

    Attributes
    ----------
    id : str
    start : Cell
    goals : tuple of Goal
        Goals fixed for this robot (``F goal``).
    final_goals : tuple of Goal
        Final goals fixed for this robot (``F G goal``).
    sensor_range : float
        Metres within which the robot senses obstacles (default: 3 cells).
    comm_range : float
        Metres within which it exchanges maps and plans (default: its sensor range, as in
        the thesis's section 4.5).
    priority : int
        Collision protocol rank: the higher wins; by default robots listed first rank
        higher.
    initial_trust : float
        The operator's trust in the robot at step 0, in [0, 1].
    """

    id: str
    start: Cell
    goals: tuple[Goal, ...] = ()
    final_goals: tuple[Goal, ...] = ()
    sensor_range: float = 3.0
    comm_range: float = 3.0
    priority: int = 0
    initial_trust: float = 0.5


@dataclass(frozen=True)
class TrustParams:
    """Coefficients of the trust model (thesis eqs. 4.3, 4.4 and 4.7).

    ``T(k) = A T(k-1) + B1 P_R(k) - B2 P_R(k-1) + C1 P_H(k) - C2 P_H(k-1)
    + D1 F(k) - D2 F(k-1)``, with ``P_R = C_O N_O + C_G N_G`` and ``F = C_H N_H``. The
    defaults make trust grow by 0.02 per obstacle detected and 0.04 per goal reached,
    follow the operator's performance, and drop by 0.2 per fault, kept in [0, 1].
    """

    A: float = 1.0
    B1: float = 0.02
    B2: float = 0.02
    C1: float = 0.05
    C2: float = 0.05
    D1: float = 0.2
    D2: float = 0.2
    C_O: float = 1.0
    C_G: float = 2.0
    C_H: float = -1.0


@dataclass(frozen=True)
class OperatorParams:
    """The simulated human operator.

    Attributes
    ----------
    consent_threshold : float
        Least trust in a robot for the operator to plan its path.
    tau : float
        Sensitivity of the utilization ratio (eq. 4.5), in decision steps.
    release_distance : float
        The robot drops a human plan when it comes this close to a true obstacle (metres).
    clearance : float
        Clearance the operator keeps from known obstacles at full performance (metres);
        it scales with the operator's performance :math:`P_H`.
    min_gain : int
        Least number of moves a human path must save for the robot to ask for one.
    """

    consent_threshold: float = 0.6
    tau: float = 50.0
    release_distance: float = 0.15
    clearance: float = 0.3
    min_gain: int = 2


@dataclass(frozen=True)
class ProtocolParams:
    """The collision avoidance protocol and the mission loop.

    Attributes
    ----------
    min_separation : float
        Least distance between two robots in continuous space (metres; default half a cell).
    wait_bound : int
        Decision steps a robot may wait on the same conflict before the supervisor steps in.
    replan_bound : int
        Replans for the same conflict before the supervisor steps in.
    local_margin : int
        Margin in cells of the local sub-space a robot plans over.
    steps_per_move : int
        Simulation steps of one move between cell midpoints.
    planning_rounds : int
        How many planning orders to try when several robots plan in one step and some find
        no plan around the others' (each new order puts those robots first).
    """

    min_separation: float = 0.5
    wait_bound: int = 6
    replan_bound: int = 3
    local_margin: int = 2
    steps_per_move: int = 10
    planning_rounds: int = 3


@dataclass(frozen=True)
class Scenario:
    """A validated scenario.

    Attributes
    ----------
    name : str
    workspace : Workspace
    robots : tuple of Robot
    goals, final_goals : tuple of Goal
        Team goals, each to be reached (or finally kept) by one robot.
    assignment : mapping of robot id to tuple of Goal, optional
        Which robot takes which team goals (team goals and final goals alike).
    spec : Formula
        Extra specification conjoined to every robot's (``true`` when absent).
    spec_text : str or None
        ``spec`` as written in the file.
    connectivity : int
        4 or 8.
    seed : int
    source : str
        The file the scenario came from (or ``<dict>``).
    obstacles_known : bool
        Whether the robots know every obstacle at the start (the mission loop).
    trust, operator, protocol : TrustParams, OperatorParams, ProtocolParams
    max_steps : int
        Simulation steps after which a mission stops.
    dt : float
        Simulation time step, seconds.
    """

    name: str
    workspace: Workspace
    robots: tuple[Robot, ...]
    goals: tuple[Goal, ...] = ()
    final_goals: tuple[Goal, ...] = ()
    assignment: Mapping[str, tuple[Goal, ...]] | None = None
    spec: Formula = TRUE
    spec_text: str | None = None
    connectivity: int = 4
    seed: int = 0
    source: str = "<dict>"
    description: str = ""
    obstacles_known: bool = False
    trust: TrustParams = TrustParams()
    operator: OperatorParams = OperatorParams()
    protocol: ProtocolParams = ProtocolParams()
    max_steps: int = 5000
    dt: float = 0.1
    raw: Mapping[str, Any] = field(default_factory=dict, repr=False)

    def robot(self, robot_id: str) -> Robot:
        """Return the robot named ``robot_id``.

        Raises
        ------
        ScenarioError
            If no robot has that id.
        """
        for r in self.robots:
            if r.id == robot_id:
                return r
        ids = ", ".join(r.id for r in self.robots)
        raise ScenarioError(f"no robot {robot_id!r} (robots: {ids})", self.source, "robots")


# -- loading --------------------------------------------------------------------------------


def _loc(loc: Sequence[Any]) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif part in ("list[int]", "str", "_PolygonIn", "list[_CellIn]") or (
            isinstance(part, str) and part.startswith(("list[", "function-", "union["))
        ):
            continue  # pydantic's names of union branches are noise for users
        else:
            out += f".{part}" if out else str(part)
    return out or "<top level>"


def _from_validation_error(err: ValidationError, source: str) -> ScenarioError:
    errors = err.errors()
    # Prefer the deepest, most specific error; report how many more there are.
    first = max(errors, key=lambda e: len(e["loc"]))
    if first["type"] == "extra_forbidden":
        msg = f"unknown key (value {first['input']!r})"
        key = _loc(first["loc"])
    elif first["type"] == "missing":
        msg = "required key is missing"
        key = _loc(first["loc"])
    else:
        msg = f"{first['msg']} (got {first['input']!r})"
        key = _loc(first["loc"])
    # Errors of the other branches of a union share the key: they are not more problems.
    others = {_loc(e["loc"]) for e in errors} - {key}
    if others:
        msg += f" [and {len(others)} more problem(s), at {', '.join(sorted(others))}]"
    return ScenarioError(msg, source, key)


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario YAML file.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    Scenario

    Raises
    ------
    ScenarioError
        For a missing or unreadable file, invalid YAML, or any invalid value; the message
        names the file, the key path and the value.
    """
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise ScenarioError(f"cannot read the file: {exc.strerror or exc}", source) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        problem = getattr(exc, "problem", None) or str(exc)
        raise ScenarioError(f"invalid YAML: {where}{problem}", source) from None
    return scenario_from_dict(data, source)


def scenario_from_dict(data: Any, source: str = "<dict>") -> Scenario:
    """Validate a scenario given as plain data (as read from YAML).

    See :func:`load_scenario`.
    """
    if not isinstance(data, dict):
        raise ScenarioError(
            f"a scenario is a mapping of keys, got {type(data).__name__}", source
        )
    try:
        raw = _ScenarioIn.model_validate(data)
    except ValidationError as err:
        raise _from_validation_error(err, source) from None
    return _Builder(raw, source, data).build()


class _Builder:
    """Semantic checks and conversion to domain values."""

    def __init__(self, raw: _ScenarioIn, source: str, data: Mapping[str, Any]):
        self.raw = raw
        self.source = source
        self.data = data

    def fail(self, key: str, msg: str) -> ScenarioError:
        return ScenarioError(msg, self.source, key)

    def cell(self, key: str, value: list[int], ws_cols: int, ws_rows: int) -> Cell:
        x, y = value
        if not (0 <= x < ws_cols and 0 <= y < ws_rows):
            return_msg = (
                f"cell {list(value)} is off the {ws_cols} x {ws_rows} grid "
                f"(x in 0..{ws_cols - 1}, y in 0..{ws_rows - 1})"
            )
            raise self.fail(key, return_msg)
        return (x, y)

    def polygon(self, key: str, points: list[list[float]]) -> Polygon:
        poly = Polygon([tuple(float(v) for v in p) for p in points])
        if not poly.is_valid or poly.area <= 0:
            raise self.fail(key, f"polygon {points} is not a valid simple polygon with an area")
        return poly

    def build(self) -> Scenario:
        r = self.raw
        w = r.workspace
        if w.connectivity not in (4, 8):
            raise self.fail("workspace.connectivity", f"must be 4 or 8, got {w.connectivity}")
        cells: set[Cell] = set()
        polys: list[Polygon] = []
        for i, ob in enumerate(w.obstacles):
            key = f"workspace.obstacles[{i}]"
            if isinstance(ob, _PolygonIn):
                poly = self.polygon(key + ".polygon", ob.polygon)
                bounds = Workspace(w.cols, w.rows, float(w.cell_size)).bounds
                if not poly.intersects(bounds) or poly.intersection(bounds).area <= 0:
                    raise self.fail(key, f"polygon {ob.polygon} lies outside the workspace")
                polys.append(poly)
            else:
                cells.add(self.cell(key, ob, w.cols, w.rows))
        regions: dict[str, frozenset[Cell]] = {}
        base = Workspace(w.cols, w.rows, float(w.cell_size))
        for name, reg in w.regions.items():
            key = f"workspace.regions.{name}"
            try:
                Workspace(1, 1, regions={name: frozenset()})
            except ValueError as exc:
                raise self.fail(key, str(exc)) from None
            if isinstance(reg, _PolygonIn):
                covered = base.cells_covered(self.polygon(key + ".polygon", reg.polygon))
                if not covered:
                    raise self.fail(key, "polygon covers no cell of the workspace")
                regions[name] = covered
            else:
                if not reg:
                    raise self.fail(key, "a region needs at least one cell")
                regions[name] = frozenset(
                    self.cell(f"{key}[{j}]", c, w.cols, w.rows) for j, c in enumerate(reg)
                )
        ws = Workspace(w.cols, w.rows, float(w.cell_size), frozenset(cells), tuple(polys), regions)

        def goal(key: str, g: list[int] | str) -> Goal:
            if isinstance(g, str):
                if g not in regions:
                    known = ", ".join(sorted(regions)) or "none defined"
                    raise self.fail(key, f"unknown region {g!r} (regions: {known})")
                region = regions[g]
                if region <= ws.obstacles:
                    raise self.fail(key, f"every cell of region {g!r} is inside an obstacle")
                return Goal(g, region)
            c = self.cell(key, g, w.cols, w.rows)
            if c in ws.obstacles:
                raise self.fail(key, f"goal {list(c)} is inside an obstacle")
            return Goal(cell_prop(c), frozenset({c}))

        robots: list[Robot] = []
        starts: dict[Cell, str] = {}
        for i, rb in enumerate(r.robots):
            key = f"robots[{i}]"
            if not rb.id or not rb.id.replace("_", "").isalnum():
                raise self.fail(key + ".id", f"robot id {rb.id!r} must be letters, digits or _")
            if any(o.id == rb.id for o in robots):
                raise self.fail(key + ".id", f"duplicate robot id {rb.id!r}")
            start = self.cell(key + ".start", rb.start, w.cols, w.rows)
            if start in ws.obstacles:
                raise self.fail(key + ".start", f"start {list(start)} is inside an obstacle")
            if start in starts:
                raise self.fail(
                    key + ".start", f"start {list(start)} is also robot {starts[start]!r}'s start"
                )
            starts[start] = rb.id
            sensor = float(rb.sensor_range) if rb.sensor_range is not None else 3.0 * ws.cell_size
            comm = float(rb.comm_range) if rb.comm_range is not None else sensor
            if comm < 2 * ws.cell_size:
                raise self.fail(
                    key + (".comm_range" if rb.comm_range is not None else ".sensor_range"),
                    f"communication range {comm:g} m is shorter than two cells "
                    f"({2 * ws.cell_size:g} m): robots could not see a collision coming",
                )
            robots.append(
                Robot(
                    rb.id,
                    start,
                    tuple(goal(f"{key}.goals[{j}]", g) for j, g in enumerate(rb.goals)),
                    tuple(goal(f"{key}.final_goals[{j}]", g) for j, g in enumerate(rb.final_goals)),
                    sensor_range=sensor,
                    comm_range=comm,
                    priority=rb.priority if rb.priority is not None else len(r.robots) - i,
                    initial_trust=float(rb.initial_trust),
                )
            )
        goals = tuple(goal(f"goals[{j}]", g) for j, g in enumerate(r.goals))
        finals = tuple(goal(f"final_goals[{j}]", g) for j, g in enumerate(r.final_goals))

        assignment = None
        if r.assignment is not None:
            ids = {rb.id for rb in robots}
            team = {g.prop for g in goals + finals}
            assignment = {}
            taken: dict[str, str] = {}
            for rid, gl in r.assignment.items():
                if rid not in ids:
                    raise self.fail(f"assignment.{rid}", f"no robot {rid!r}")
                got = []
                for j, g in enumerate(gl):
                    gg = goal(f"assignment.{rid}[{j}]", g)
                    if gg.prop not in team:
                        raise self.fail(
                            f"assignment.{rid}[{j}]", f"{gg.to_json()} is not a team goal"
                        )
                    if gg.prop in taken:
                        raise self.fail(
                            f"assignment.{rid}[{j}]",
                            f"{gg.to_json()} is already assigned to {taken[gg.prop]!r}",
                        )
                    taken[gg.prop] = rid
                    got.append(gg)
                assignment[rid] = tuple(got)

        spec: Formula = TRUE
        if r.spec is not None:
            try:
                spec = parse(r.spec)
            except SpecSyntaxError as exc:
                raise self.fail("spec", str(exc)) from None
            unknown = sorted(p for p in spec.propositions() if not ws.known_label(p))
            if unknown:
                raise self.fail(
                    "spec",
                    f"unknown proposition(s) {', '.join(unknown)} in {r.spec!r} (labels: "
                    "cells x<column>y<row> on the grid, obstacle, risky, and the regions)",
                )
        return Scenario(
            name=r.name,
            workspace=ws,
            robots=tuple(robots),
            goals=goals,
            final_goals=finals,
            assignment=assignment,
            spec=spec,
            spec_text=r.spec,
            connectivity=w.connectivity,
            seed=r.seed,
            source=self.source,
            description=r.description,
            obstacles_known=r.obstacles_known,
            trust=TrustParams(**{k: float(v) for k, v in r.trust.model_dump().items()}),
            operator=OperatorParams(
                consent_threshold=float(r.operator.consent_threshold),
                tau=float(r.operator.tau),
                release_distance=float(r.operator.release_distance),
                clearance=float(r.operator.clearance),
                min_gain=r.operator.min_gain,
            ),
            protocol=ProtocolParams(
                min_separation=float(r.protocol.min_separation)
                if r.protocol.min_separation is not None
                else 0.5 * ws.cell_size,
                wait_bound=r.protocol.wait_bound,
                replan_bound=r.protocol.replan_bound,
                local_margin=r.protocol.local_margin,
                steps_per_move=r.protocol.steps_per_move,
                planning_rounds=r.protocol.planning_rounds,
            ),
            max_steps=r.max_steps,
            dt=float(r.dt),
            raw=dict(self.data),
        )
