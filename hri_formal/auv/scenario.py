"""YAML scenarios of the AUV studies, validated at the boundary.

Every scenario file has a ``kind`` (``crosscurrent``, ``sweep``, ``obstacles``,
``figure8``); the schema of each kind is a strict pydantic model: unknown keys, wrong
types and out-of-range values raise :class:`~hri_formal.errors.ScenarioError` naming the
file and the key path (e.g. ``control.r_auto[1]``).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from hri_formal.auv.currents import BandCurrent
from hri_formal.auv.missions import ControlConfig, initial_state
from hri_formal.auv.obstacles import BoxObstacle, ObstacleConfig
from hri_formal.auv.operator import HumanLimits
from hri_formal.core.messages import excerpt
from hri_formal.core.names import key_path
from hri_formal.core.yaml_input import load_yaml
from hri_formal.errors import ScenarioError

__all__ = [
    "StartSpec",
    "CurrentSpec",
    "ControlSpec",
    "OperatorSpec",
    "ObstacleSpec",
    "ObstacleControlSpec",
    "SweepSpec",
    "CrosscurrentScenario",
    "SweepScenario",
    "ObstaclesScenario",
    "Figure8Scenario",
    "Scenario",
    "load_scenario",
    "parse_scenario",
    "default_scenario_path",
    "SCENARIO_DIR",
]

#: ``scenarios/`` of a source checkout (the CLI's default scenarios live there).
SCENARIO_DIR = Path(__file__).resolve().parents[2] / "scenarios"

Point3 = Annotated[list[float], Field(min_length=3, max_length=3)]
Point2 = Annotated[list[float], Field(min_length=2, max_length=2)]
Pos = Annotated[float, Field(gt=0)]


class _Strict(BaseModel):
    # NaN and infinities are meaningless for every number here (positions, weights, times).
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True, allow_inf_nan=False)


class StartSpec(_Strict):
    """Initial pose: position (m), heading (deg, NED: 0 = +x, 90 = +y), speed (m/s)."""

    x: float
    y: float
    z: float = 5.0
    psi_deg: float = 90.0
    u: float = 0.0

    def state(self) -> np.ndarray:
        """Full 12-state vector."""
        return initial_state(self.x, self.y, self.z, math.radians(self.psi_deg), self.u)


class CurrentSpec(_Strict):
    """Band current across the route (section 2.4)."""

    center_x_m: float = 0.0
    width_m: Pos = 200.0
    velocity_mps: Point3 = [0.0, 0.3, 0.0]
    edge_m: Annotated[float, Field(ge=0)] = 0.0

    def field(self) -> BandCurrent:
        """Return the current field."""
        v = self.velocity_mps
        return BandCurrent(
            center_x=self.center_x_m,
            width=self.width_m,
            velocity=(v[0], v[1], v[2]),
            edge=self.edge_m,
        )


_CC = ControlConfig()
Q8 = Annotated[list[Annotated[float, Field(ge=0)]], Field(min_length=8, max_length=8)]
R3 = Annotated[list[Pos], Field(min_length=3, max_length=3)]


class ControlSpec(_Strict):
    """Weights of chapter 2 (see :class:`~hri_formal.auv.missions.ControlConfig`)."""

    u0: Pos = _CC.u0
    dt: Annotated[float, Field(gt=0, le=0.1)] = _CC.dt
    q_auto: Q8 = list(_CC.q_auto)
    r_auto: R3 = list(_CC.r_auto)
    q_manual: Q8 = list(_CC.q_manual)
    r_manual: R3 = list(_CC.r_manual)
    cross_track_weight: Annotated[float, Field(ge=0)] = _CC.cross_track_weight
    autopilot_cross_track_weight: Annotated[float, Field(ge=0)] = _CC.autopilot_cross_track_weight
    drift_persistence_s: Pos = _CC.drift_persistence_s
    observer_time_s: Pos = _CC.observer_time_s
    tau_s: Pos = _CC.tau_s
    gamma_weight: Annotated[float, Field(ge=0)] = _CC.gamma_weight
    engagement_weight: Annotated[float, Field(ge=0)] = _CC.engagement_weight
    epsilon: Annotated[float, Field(ge=0)] = _CC.epsilon
    scaling: Literal["none", "diagonal"] = _CC.scaling  # type: ignore[assignment]
    hold_steps: Annotated[int, Field(ge=1)] = _CC.hold_steps
    q_xi: Annotated[float, Field(ge=0)] = _CC.q_xi
    t_xi_s: Annotated[float, Field(ge=0)] = _CC.t_xi_s
    max_riccati_steps: Annotated[int, Field(ge=1)] = _CC.max_riccati_steps
    fixed_point_rtol: Pos = _CC.fixed_point_rtol

    def config(self) -> ControlConfig:
        """As a :class:`ControlConfig`."""
        d = self.model_dump()
        for k in ("q_auto", "r_auto", "q_manual", "r_manual"):
            d[k] = tuple(float(v) for v in d[k])
        return ControlConfig(**d)


class OperatorSpec(_Strict):
    """The human model's limits (see :class:`~hri_formal.auv.operator.HumanLimits`)."""

    reaction_time_s: Annotated[float, Field(ge=0)] = 0.0
    heading_noise_deg: Annotated[float, Field(ge=0)] = 0.0
    cross_track_noise_m: Annotated[float, Field(ge=0)] = 0.0
    noise_hold_s: Pos = 2.0
    seed: int = 0

    def limits(self) -> HumanLimits:
        """As :class:`HumanLimits`."""
        return HumanLimits(**self.model_dump())


class ObstacleSpec(_Strict):
    """Axis-aligned box obstacle: centre and size (m)."""

    center: Point2
    size: Annotated[list[Pos], Field(min_length=2, max_length=2)]

    def box(self) -> BoxObstacle:
        """As a :class:`BoxObstacle`."""
        return BoxObstacle((self.center[0], self.center[1]), (self.size[0], self.size[1]))


class ObstacleControlSpec(_Strict):
    """Weights of chapter 3 (see :class:`~hri_formal.auv.obstacles.ObstacleConfig`)."""

    u0: Pos = 2.0
    dt: Annotated[float, Field(gt=0, le=0.1)] = 0.01
    q_x: Annotated[list[Annotated[float, Field(ge=0)]], Field(min_length=8, max_length=8)] = [
        10,
        0,
        10,
        1,
        1,
        1,
        1,
        1,
    ]
    q_r_auto: Annotated[float, Field(ge=0)] = 10.0
    q_r_manual: Annotated[float, Field(ge=0)] = 0.0
    r_auto: Annotated[list[Pos], Field(min_length=3, max_length=3)] = [50, 50, 1]
    manual_factor: Pos = 10.0
    engagement_weight: Annotated[float, Field(ge=0)] = 200.0
    sensor_range_m: Pos = 25.0
    clearance_m: Pos = 10.0
    planning_time_s: Annotated[float, Field(ge=0)] = 5.0
    epsilon: Annotated[float, Field(ge=0)] = 0.1
    scaling: Literal["none", "diagonal"] = "diagonal"
    hold_steps: Annotated[int, Field(ge=1)] = 100
    max_riccati_steps: Annotated[int, Field(ge=1)] = 300

    def config(self) -> ObstacleConfig:
        """As an :class:`ObstacleConfig`."""
        d = self.model_dump()
        for k in ("q_x", "r_auto"):
            d[k] = tuple(float(v) for v in d[k])
        return ObstacleConfig(**d)


class _Route(_Strict):
    name: str = ""
    vehicle_file: str | None = None
    waypoints: Annotated[list[Point3], Field(min_length=1)]
    start: StartSpec
    radius_m: Pos = 5.0
    max_time_s: Pos = 1000.0

    def waypoint_array(self) -> np.ndarray:
        """Waypoints, shape (W, 3)."""
        return np.array(self.waypoints, dtype=float)


class CrosscurrentScenario(_Route):
    """Section 2.4: waypoints through a band cross current."""

    kind: Literal["crosscurrent"]
    mode: Literal["auto", "manual", "collaborative"] = "collaborative"
    current: CurrentSpec | None = CurrentSpec()
    compensate_current: bool = True
    operator: OperatorSpec = OperatorSpec()
    control: ControlSpec = ControlSpec()


class SweepSpec(_Strict):
    """Grid of band currents (Table 2.2)."""

    widths_m: Annotated[list[Pos], Field(min_length=1)] = [100.0, 200.0, 300.0]
    centers_m: Annotated[list[float], Field(min_length=1)] = [-150.0, 0.0, 150.0]
    strengths_mps: Annotated[list[float], Field(min_length=1)] = [0.1, 0.2, 0.3]
    direction: Point3 = [0.0, 1.0, 0.0]


class SweepScenario(_Route):
    """Robustness sweep: the cross-current study over a grid of currents."""

    kind: Literal["sweep"]
    mode: Literal["auto", "manual", "collaborative"] = "collaborative"
    sweep: SweepSpec = SweepSpec()
    compensate_current: bool = True
    operator: OperatorSpec = OperatorSpec()
    control: ControlSpec = ControlSpec()


class ObstaclesScenario(_Route):
    """Chapter 3: box obstacles on the route."""

    kind: Literal["obstacles"]
    obstacles: list[ObstacleSpec] = []
    control: ObstacleControlSpec = ObstacleControlSpec()


class Figure8Scenario(_Route):
    """Figs. 2.2-2.3: autonomous LQR through a 3-D figure eight."""

    kind: Literal["figure8"]
    mode: Literal["auto", "manual"] = "auto"
    control: ControlSpec = ControlSpec()


Scenario = CrosscurrentScenario | SweepScenario | ObstaclesScenario | Figure8Scenario
_KINDS: dict[str, type[_Route]] = {
    "crosscurrent": CrosscurrentScenario,
    "sweep": SweepScenario,
    "obstacles": ObstaclesScenario,
    "figure8": Figure8Scenario,
}


def _key(loc: tuple[Any, ...]) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out = key_path(out, part)
    return out


def parse_scenario(data: Any, source: str = "<scenario>", kind: str | None = None) -> Scenario:
    """Validate a scenario mapping.

    Parameters
    ----------
    data : Any
        Parsed YAML.
    source : str
        Name of the origin, used in error messages.
    kind : str, optional
        Required kind (e.g. the CLI command).

    Returns
    -------
    Scenario

    Raises
    ------
    ScenarioError
        Naming ``source`` and the offending key.
    """
    if not isinstance(data, dict):
        raise ScenarioError("a scenario must be a mapping of keys to values", source=source)
    got = data.get("kind")
    if got not in _KINDS:
        raise ScenarioError(
            f"unknown or missing kind {excerpt(got, 40)}; expected one of {sorted(_KINDS)}",
            source=source,
            key="kind",
        )
    if kind is not None and got != kind:
        raise ScenarioError(
            f"this command needs kind {kind!r}, got {excerpt(got, 40)}", source=source, key="kind"
        )
    try:
        return _KINDS[got].model_validate(data)  # type: ignore[return-value]
    except ValidationError as exc:
        err = exc.errors()[0]
        value = err.get("input")
        shown = excerpt(value) if not isinstance(value, dict) else "{...}"
        msg = err["msg"]
        if err["type"] == "extra_forbidden":
            msg = "unknown key"
        raise ScenarioError(f"{msg} (got {shown})", source=source, key=_key(err["loc"])) from None


def load_scenario(path: str | Path, kind: str | None = None) -> Scenario:
    """Read and validate a scenario YAML file.

    Parameters
    ----------
    path : str or Path
    kind : str, optional
        Required kind.

    Returns
    -------
    Scenario

    Raises
    ------
    ScenarioError
        If the file cannot be read or parsed, or fails validation.
    """
    p = Path(path)
    data = load_yaml(p, "scenario")
    scn = parse_scenario(data, source=str(p), kind=kind)
    if scn.vehicle_file is not None and not Path(scn.vehicle_file).is_absolute():
        # a relative vehicle data file is relative to the scenario file
        scn = scn.model_copy(update={"vehicle_file": str(p.parent / scn.vehicle_file)})
    return scn


def default_scenario_path(kind: str) -> Path:
    """``scenarios/auv_<kind>.yaml`` of the source checkout.

    Raises
    ------
    ScenarioError
        If it does not exist (e.g. an installed package): pass ``--scenario``.
    """
    p = SCENARIO_DIR / f"auv_{kind}.yaml"
    if not p.exists():
        raise ScenarioError("default scenario not found; pass the scenario file", source=str(p))
    return p
