"""Study files: a base scenario and what varies, expanded into cases.

A study is a YAML file::

    name: trust sweep               # optional, default: the file's name
    kind: mission                   # mission (default; ``hri run``) or auv (cross-current)
    base: ../scenarios/isr.yaml     # a scenario file, relative to the study file, or a
                                    # Moving AI benchmark: {map: X.map, scen: X.scen}
    set:                            # optional overrides applied to every case
      max_steps: 3000
    vary:                           # every combination of these values is one case
      seed: [0, 1, 2]
      trust.B1: [0.01, 0.02]        # dotted key paths into the scenario (robots.0.x: lists)
      agents: [10, 20]              # mission: keep the first k robots (agents of a benchmark)
      base: [a.yaml, {map: b.map, scen: b.scen}]   # the base itself may vary (maps)
    timeout: 60                     # mission: time limit of each model-checker call, s

Every case's scenario is validated like a scenario file before anything runs; an error
names the study file, the key under ``vary`` (or ``set``) and the case.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from hri_formal.errors import ScenarioError

__all__ = ["Study", "Case", "load_study", "study_from_dict", "case_scenario_data"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


class _StudyIn(_Strict):
    name: str | None = None
    kind: Literal["mission", "auv"] = "mission"
    base: str | dict[str, Any]
    set: dict[str, Any] = Field(default_factory=dict)
    vary: dict[str, list[Any]] = Field(default_factory=dict)
    timeout: float = Field(default=60.0, gt=0)


@dataclass(frozen=True)
class Case:
    """One case of a study.

    Attributes
    ----------
    index : int
        Position in the study's order (the product of the ``vary`` lists).
    params : dict
        The value of every ``vary`` key in this case (the table's parameter columns).
    scenario : dict
        The case's scenario as plain data (validated).
    case_id : str
        A digest of the kind, the scenario data and the timeout: the same case gets the same
        id in every run, so a resumed study recognises finished cases (and an edited base
        scenario makes new ones).
    """

    index: int
    params: dict[str, Any]
    scenario: dict[str, Any]
    case_id: str


@dataclass(frozen=True)
class Study:
    """A validated study.

    Attributes
    ----------
    name : str
    kind : {"mission", "auv"}
    source : str
        The study file.
    cases : tuple of Case
    vary_keys : tuple of str
        The ``vary`` keys, in the file's order.
    timeout : float
    """

    name: str
    kind: str
    source: str
    cases: tuple[Case, ...]
    vary_keys: tuple[str, ...]
    timeout: float


def load_study(path: str | Path) -> Study:
    """Read, validate and expand a study file.

    Raises
    ------
    ScenarioError
        For an unreadable file, invalid YAML, an unknown or invalid key, or a case whose
        scenario is invalid; the message names the file and the key.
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
    return study_from_dict(data, source, Path(path).resolve().parent)


def study_from_dict(data: Any, source: str = "<study>", folder: Path | None = None) -> Study:
    """Validate and expand a study given as plain data.

    Parameters
    ----------
    data : Any
        As read from YAML.
    source : str
        Named in error messages.
    folder : Path, optional
        Relative paths (``base``) are taken from here (default: the working folder).
    """
    if not isinstance(data, dict):
        raise ScenarioError(f"a study is a mapping of keys, got {type(data).__name__}", source)
    try:
        raw = _StudyIn.model_validate(data)
    except ValidationError as err:
        e = err.errors()[0]
        key = ".".join(str(p) for p in e["loc"])
        msg = "unknown key" if e["type"] == "extra_forbidden" else e["msg"]
        raise ScenarioError(msg, source, key) from None
    folder = folder or Path.cwd()
    for key, values in raw.vary.items():
        if not values:
            raise ScenarioError("needs at least one value", source, f"vary.{key}")
        if key == "agents" and raw.kind != "mission":
            raise ScenarioError("agents varies only in mission studies", source, "vary.agents")
    bases = raw.vary.get("base", [raw.base])
    loaded = [
        _load_base(b, raw.kind, folder, source, "vary.base" if "base" in raw.vary else "base")
        for b in bases
    ]
    keys = list(raw.vary)
    cases = []
    for index, combo in enumerate(itertools.product(*(raw.vary[k] for k in keys))):
        params = dict(zip(keys, combo, strict=True))
        base = loaded[bases.index(params["base"])] if "base" in params else loaded[0]
        scenario = _apply(base, raw.set, params, source)
        _validate(scenario, raw.kind, source, params)
        digest = hashlib.sha256(
            json.dumps([raw.kind, scenario, raw.timeout], sort_keys=True).encode()
        ).hexdigest()[:16]
        shown = {k: (_base_name(v) if k == "base" else v) for k, v in params.items()}
        cases.append(Case(index, shown, scenario, digest))
    name = raw.name or Path(source).stem
    return Study(name, raw.kind, source, tuple(cases), tuple(keys), raw.timeout)


def case_scenario_data(study: Study, index: int) -> dict[str, Any]:
    """Return a copy of one case's scenario data."""
    return copy.deepcopy(study.cases[index].scenario)


def _base_name(value: Any) -> str:
    if isinstance(value, dict):
        return f"{Path(str(value.get('map', ''))).stem}/{Path(str(value.get('scen', ''))).stem}"
    return Path(str(value)).stem


def _load_base(value: Any, kind: str, folder: Path, source: str, key: str) -> dict[str, Any]:
    """Return the base scenario data of a ``base`` entry (a file or a Moving AI pair)."""
    if isinstance(value, dict):
        if kind != "mission":
            raise ScenarioError("a Moving AI base is for mission studies", source, key)
        extra = set(value) - {"map", "scen", "comm_range"}
        if extra or not {"map", "scen"} <= set(value):
            raise ScenarioError(
                f"a Moving AI base has keys map, scen and optionally comm_range, got "
                f"{sorted(value)}",
                source,
                key,
            )
        from hri_formal.scenario.movingai import read_map, read_scen, scenario_data

        map_path, scen_path = folder / str(value["map"]), folder / str(value["scen"])
        m = read_map(map_path)
        agents = len(read_scen(scen_path, m.height))
        return scenario_data(map_path, scen_path, agents, value.get("comm_range"))
    if not isinstance(value, str):
        raise ScenarioError(f"a base is a file name or {{map, scen}}, got {value!r}", source, key)
    path = folder / value
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ScenarioError(f"cannot read {path}: {exc.strerror or exc}", source, key) from None
    except yaml.YAMLError as exc:
        raise ScenarioError(f"invalid YAML in {path}: {exc}", source, key) from None
    if not isinstance(data, dict):
        raise ScenarioError(f"{path} is not a scenario (a mapping of keys)", source, key)
    vehicle = data.get("vehicle_file")
    if kind == "auv" and isinstance(vehicle, str) and not Path(vehicle).is_absolute():
        data["vehicle_file"] = str(path.parent / vehicle)  # relative to the base, as it reads
    return data


def _apply(
    base: dict[str, Any], fixed: dict[str, Any], params: dict[str, Any], source: str
) -> dict[str, Any]:
    """Return the base with the ``set`` and ``vary`` overrides of one case applied."""
    out = copy.deepcopy(base)
    for group, items in (("set", fixed), ("vary", params)):
        for key, value in items.items():
            if group == "vary" and key in ("base", "agents"):
                continue
            _put(out, key, copy.deepcopy(value), source, f"{group}.{key}")
    if "agents" in params:
        k = params["agents"]
        robots = out.get("robots", [])
        if not isinstance(k, int) or isinstance(k, bool) or not 1 <= k <= len(robots):
            raise ScenarioError(
                f"agents must be a whole number from 1 to the base's {len(robots)} robots, "
                f"got {k!r}",
                source,
                "vary.agents",
            )
        out["robots"] = robots[:k]
        out["name"] = f"{out.get('name', 'case')}-k{k}"
    return out


def _put(data: dict[str, Any], key: str, value: Any, source: str, where: str) -> None:
    """Set a dotted key path (``trust.B1``, ``robots.0.sensor_range``) in scenario data."""
    parts = key.split(".")
    node: Any = data
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        if isinstance(node, list):
            if not part.isdigit() or int(part) >= len(node):
                raise ScenarioError(
                    f"{'.'.join(parts[:i]) or 'the scenario'} is a list of {len(node)}; "
                    f"{part!r} is not an index of it",
                    source,
                    where,
                )
            if last:
                node[int(part)] = value
            else:
                node = node[int(part)]
        elif isinstance(node, dict):
            if last:
                node[part] = value
            else:
                node = node.setdefault(part, {})
        else:
            raise ScenarioError(
                f"{'.'.join(parts[:i])} is a value, not a section with keys", source, where
            )


def _validate(scenario: dict[str, Any], kind: str, source: str, params: dict[str, Any]) -> None:
    """Validate a case's scenario; the error names the study file and the case."""
    shown = ", ".join(f"{k}={_base_name(v) if k == 'base' else v}" for k, v in params.items())
    try:
        if kind == "auv":
            from hri_formal.auv.scenario import parse_scenario

            parse_scenario(scenario, "<case>", kind="crosscurrent")
        else:
            from hri_formal.scenario.load import scenario_from_dict

            scenario_from_dict(scenario, "<case>")
    except ScenarioError as exc:
        where = f"case ({shown})" if shown else "the base scenario"
        raise ScenarioError(f"{where}: {exc.message}", source, exc.key) from None
