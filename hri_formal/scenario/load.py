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
        spec: "G F goal_a & G F dock"   # optional: its own LTL task over the labels
    goals: [[3, 7], goal_a]       # goals for the team (one robot per goal)
    final_goals: []
    assignment: {r1: [[3, 7]]}    # optional: which robot takes which team goals
    spec: "G !(x5y5)"             # optional extra LTL over the labels, conjoined
    seed: 0
    horizon: 3                    # optional: loop repetitions of a patrol in a mission

Every error (unknown key, wrong type, a cell off the grid, a start or goal inside an
obstacle, two robots in one start cell, an LTL syntax error, ...) raises
:class:`~hri_formal.errors.ScenarioError` naming the file, the key path (e.g.
``robots[0].start``) and the value.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, TypeVar

from pydantic import ValidationError
from shapely.geometry import Polygon

from hri_formal.core.messages import clip, excerpt
from hri_formal.core.names import key_path, name_problem
from hri_formal.core.workspace import Cell, Workspace, cell_prop
from hri_formal.core.yaml_input import load_yaml
from hri_formal.errors import ScenarioError, SpecSyntaxError
from hri_formal.ltl.ast import TRUE, Formula
from hri_formal.ltl.parser import parse
from hri_formal.scenario.model import (
    Goal,
    OperatorParams,
    ProtocolParams,
    Robot,
    Scenario,
    TrustParams,
)
from hri_formal.scenario.schema import PolygonIn, ScenarioIn

__all__ = ["load_scenario", "scenario_from_dict", "with_horizon"]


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
            out = key_path(out, part)
    return out or "<top level>"


def _from_validation_error(err: ValidationError, source: str) -> ScenarioError:
    errors = err.errors()
    # Prefer the deepest, most specific error; report how many more there are.
    first = max(errors, key=lambda e: len(e["loc"]))
    if first["type"] == "extra_forbidden":
        msg = f"unknown key (value {excerpt(first['input'])})"
        key = _loc(first["loc"])
    elif first["type"] == "missing":
        msg = "required key is missing"
        key = _loc(first["loc"])
    else:
        msg = f"{first['msg']} (got {excerpt(first['input'])})"
        key = _loc(first["loc"])
    # Errors of the other branches of a union share the key: they are not more problems.
    others = {_loc(e["loc"]) for e in errors} - {key}
    if others:
        shown = sorted(others)[:5]
        more = ", ..." if len(others) > len(shown) else ""
        msg += f" [and {len(others)} more problem(s), at {', '.join(shown)}{more}]"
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
    data = load_yaml(Path(path), "file")
    return scenario_from_dict(data, source)


def scenario_from_dict(data: Any, source: str = "<dict>") -> Scenario:
    """Validate a scenario given as plain data (as read from YAML).

    See :func:`load_scenario`.
    """
    if not isinstance(data, dict):
        raise ScenarioError(f"a scenario is a mapping of keys, got {type(data).__name__}", source)
    try:
        raw = ScenarioIn.model_validate(data)
    except ValidationError as err:
        raise _from_validation_error(err, source) from None
    return _Builder(raw, source, data).build()


def with_horizon(scenario: Scenario, horizon: int) -> Scenario:
    """Return ``scenario`` with its ``horizon`` key set (``hri run --horizon`` overrides it).

    The scenario's data is changed too, so a snapshot or ``run.json`` records the horizon
    used.

    Raises
    ------
    ScenarioError
        When ``horizon`` is not a positive integer.
    """
    if isinstance(horizon, bool) or not isinstance(horizon, int) or horizon < 1:
        raise ScenarioError(
            f"the horizon must be a positive number of loops, got {horizon!r}",
            scenario.source,
            "horizon",
        )
    raw = {**dict(scenario.raw), "horizon": horizon} if scenario.raw else {}
    return dataclasses.replace(scenario, horizon=horizon, raw=raw)


def _text_problem(text: str, limit: int) -> str | None:
    """Say what is wrong with a one-line text (a scenario name), or return None."""
    if len(text) > limit:
        return f"{excerpt(text, 40)} has {len(text)} characters, at most {limit} are allowed"
    bad = next((ch for ch in text if not ch.isprintable()), None)
    if bad is not None:
        return (
            f"{excerpt(text, 60)} has the character {bad!r}: no line break or other "
            "control character is allowed"
        )
    return None


_P = TypeVar("_P")


def _params(cls: type[_P], values: Mapping[str, Any], **given: Any) -> _P:
    """Build a parameter dataclass from its validated schema values (``given`` take precedence).

    Each field is converted as the dataclass declares it (``float``, a tuple), so a new
    parameter needs only its field in :mod:`~hri_formal.scenario.model` and its key in the
    schema, not a line here.
    """
    out: dict[str, Any] = {}
    for f in dataclasses.fields(cls):  # type: ignore[arg-type]
        value = given[f.name] if f.name in given else values[f.name]
        if value is not None and f.type == "float":
            value = float(value)
        elif value is not None and str(f.type).startswith("tuple"):
            value = tuple(value)
        out[f.name] = value
    return cls(**out)


class _Builder:
    """Semantic checks and conversion to domain values."""

    def __init__(self, raw: ScenarioIn, source: str, data: Mapping[str, Any]):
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
            raise self.fail(
                key, f"polygon {excerpt(points)} is not a valid simple polygon with an area"
            )
        return poly

    def spec(self, key: str, text: str | None, ws: Workspace) -> Formula:
        """Parse an LTL specification of the file and check its propositions are labels."""
        if text is None:
            return TRUE
        try:
            spec = parse(text)
        except SpecSyntaxError as exc:
            raise self.fail(key, str(exc)) from None
        unknown = sorted(p for p in spec.propositions() if not ws.known_label(p))
        if unknown:
            raise self.fail(
                key,
                f"unknown proposition(s) {clip(', '.join(unknown), 200)} in "
                f"{excerpt(text)} (labels: "
                "cells x<column>y<row> on the grid, obstacle, risky, and the regions)",
            )
        return spec

    def build(self) -> Scenario:
        r = self.raw
        w = r.workspace
        if w.connectivity not in (4, 8):
            raise self.fail("workspace.connectivity", f"must be 4 or 8, got {w.connectivity}")
        cells: set[Cell] = set()
        polys: list[Polygon] = []
        for i, ob in enumerate(w.obstacles):
            key = f"workspace.obstacles[{i}]"
            if isinstance(ob, PolygonIn):
                poly = self.polygon(key + ".polygon", ob.polygon)
                bounds = Workspace(w.cols, w.rows, float(w.cell_size)).bounds
                if not poly.intersects(bounds) or poly.intersection(bounds).area <= 0:
                    raise self.fail(
                        key, f"polygon {excerpt(ob.polygon)} lies outside the workspace"
                    )
                polys.append(poly)
            else:
                cells.add(self.cell(key, ob, w.cols, w.rows))
        regions: dict[str, frozenset[Cell]] = {}
        base = Workspace(w.cols, w.rows, float(w.cell_size))
        for name, reg in w.regions.items():
            key = f"workspace.regions.{name}"
            problem = name_problem(name)
            if problem is not None:
                raise self.fail(key_path("workspace.regions", name), f"bad region name: {problem}")
            try:
                Workspace(1, 1, regions={name: frozenset()})
            except ValueError as exc:
                raise self.fail(key, str(exc)) from None
            if isinstance(reg, PolygonIn):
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
                    raise self.fail(
                        key, f"unknown region {excerpt(g, 40)} (regions: {clip(known, 200)})"
                    )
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
        problem = _text_problem(r.name, 200)
        if problem is not None:
            raise self.fail("name", problem)
        for i, rb in enumerate(r.robots):
            key = f"robots[{i}]"
            problem = name_problem(rb.id)
            if problem is not None:
                raise self.fail(key + ".id", f"bad robot id: {problem}")
            for j, o in enumerate(robots):
                if o.id.lower() == rb.id.lower():
                    same = "" if o.id == rb.id else " (ignoring case: they would share a file)"
                    raise self.fail(key + ".id", f"duplicate robot id {rb.id!r}: robots[{j}]{same}")
                a, b = sorted((o.id, rb.id), key=len)
                if b.startswith(a + "_"):
                    raise self.fail(
                        key + ".id",
                        f"robot ids {a!r} (robots[{j}] or here) and {b!r} make team "
                        f"propositions <robot>_<label> ambiguous; rename one of them",
                    )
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
                    spec=self.spec(key + ".spec", rb.spec, ws),
                    spec_text=rb.spec,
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
                    raise self.fail(key_path("assignment", rid), f"no robot {excerpt(rid, 40)}")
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

        spec = self.spec("spec", r.spec, ws)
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
            trust=_params(TrustParams, r.trust.model_dump()),
            operator=_params(OperatorParams, r.operator.model_dump()),
            protocol=_params(
                ProtocolParams,
                r.protocol.model_dump(),
                min_separation=float(r.protocol.min_separation)
                if r.protocol.min_separation is not None
                else 0.5 * ws.cell_size,
            ),
            max_steps=r.max_steps,
            dt=float(r.dt),
            horizon=r.horizon,
            raw=dict(self.data),
        )
