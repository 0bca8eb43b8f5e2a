"""JSON Schemas of the machine-readable outputs, generated from pydantic models.

``plan.json`` (:class:`PlanDoc`), ``run.json`` (:class:`RunDoc`), ``verify.json``
(:class:`VerifyDoc`), the AUV studies' ``metrics.json`` (:class:`MetricsDoc`) and their
recorded time series ``timeseries.json`` (:class:`TimeseriesDoc`).
:func:`schema_of` returns the JSON Schema (draft 2020-12) that ``hri schema KIND`` prints;
the tests validate every output they write against it with ``jsonschema``.

The models describe the documents; the documents are still written by the modules that
own them (:mod:`hri_formal.planning.report`, :mod:`hri_formal.mission.report`,
:mod:`hri_formal.contracts.report`, :mod:`hri_formal.auv.studies`). A key added there must be
added here too, or the schema tests fail. Every document forbids unknown keys (events may
carry any details after their common keys).
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field

__all__ = [
    "PlanDoc",
    "RunDoc",
    "VerifyDoc",
    "MetricsDoc",
    "TimeseriesDoc",
    "PlanRobot",
    "RunRobot",
    "Event",
    "Obligation",
    "SCHEMAS",
    "schema_of",
]

Cell = tuple[int, int]
GoalJson = Annotated[Cell | str, Field(description="a cell [x, y] or a region name")]
Count = Annotated[int, Field(ge=0)]


class _Doc(BaseModel):
    model_config = ConfigDict(extra="forbid")


# -- plan.json -------------------------------------------------------------------------------


class PlanRobot(_Doc):
    """One robot's entry of ``plan.json``."""

    status: Literal["planned", "no_plan", "timeout", "error"]
    spec: str = Field(description="the robot's LTL specification")
    smv: str | None = Field(None, description="file name of its NuSMV model")
    start: Cell
    path: list[Cell] | None = Field(None, description="the lasso's states in order")
    loop_start: Count | None = Field(None, description="after the last state, path[loop_start]")
    moves: Count | None = Field(None, description="moves before the loop (= prefix_moves)")
    prefix_moves: Count | None = None
    loop_moves: Count | None = Field(
        None, description="moves of the loop, the one back to path[loop_start] included"
    )
    cost: float | None = Field(None, description="prefix_moves + loop_weight * loop_moves")
    loop_weight: float | None = Field(None, description="weight of a loop move")
    engine: str | None = None
    seconds: float | None = None
    reason: str | None = Field(None, description="why there is no plan")


class PlanDoc(_Doc):
    """``plan.json``: the plans of every robot of a scenario (``hri plan``)."""

    scenario: str
    status: Literal["planned", "no_plan", "timeout", "error"]
    assignment: dict[str, list[GoalJson]]
    robots: dict[str, PlanRobot]
    reason: str | None = None
    scenario_data: dict[str, Any] = Field(description="the scenario as read from its file")


# -- verify.json -----------------------------------------------------------------------------


class Counterexample(_Doc):
    """A lasso: the value of every proposition of the formula at every step."""

    loop_start: Count
    steps: list[dict[str, bool]]


class Obligation(_Doc):
    """One proof obligation of the assume-guarantee decomposition."""

    name: str
    robot: str | None
    kind: str
    formula: str
    holds: bool | None = Field(description="null: unknown (time-out)")
    verdict: Literal["holds", "fails", "unknown"]
    seconds: float
    engine: str | None = Field(None, description="how the check was decided")
    counterexample: Counterexample | None
    detail: str | None


class Contract(_Doc):
    """A robot's contract."""

    assumptions: str
    guarantees: str


class VerifyDoc(_Doc):
    """``verify.json``: the contract check of a scenario (``hri verify``)."""

    scenario: str
    all_hold: bool
    status: Literal["hold", "fail", "unknown"]
    team_spec: str
    assignment: dict[str, list[GoalJson]]
    contracts: dict[str, Contract]
    obligations: list[Obligation]
    scenario_data: dict[str, Any]


# -- run.json --------------------------------------------------------------------------------


class RunRobot(_Doc):
    """One robot's record in ``run.json``."""

    cells: list[tuple[int, int, int]] = Field(description="[step, x, y] every simulation step")
    trajectory: list[tuple[float, float, float]] = Field(description="[time s, x m, y m]")
    goals_reached: list[GoalJson]
    trust: list[tuple[int, float]] = Field(description="[step, trust] every decision step")
    propositions: list[tuple[int, bool, bool, bool]] = Field(description="[step, c, o, u]")
    modes: list[tuple[int, Literal["robot", "human", "returning", "done"]]]


class Event(BaseModel):
    """An event of the run; each type adds its own details after these keys."""

    model_config = ConfigDict(extra="allow")

    step: Count
    decision: Count
    robot: str | None
    type: str


class Assignment(_Doc):
    """A goal assignment and its contract verdict."""

    step: Count
    reason: str
    candidate: str | None = Field(None, description="which candidate assignment this is")
    goals: dict[str, list[GoalJson]]
    verified: bool
    obligations: str


class TaskVerdict(_Doc):
    """One conjunct of a robot's task, judged on the run's record (``mission.judge``)."""

    conjunct: str
    verdict: Literal["satisfied", "violated", "unknown"]
    judged: Literal["prefix", "safety", "loops", "final cell", "undecided"]
    loops: Count = Field(description="repetitions of the plan's loop the robot completed")
    detail: str


class RunResult(_Doc):
    """The independent check of the run's record."""

    all_goals_reached: bool
    collisions: Count
    vertex_conflicts: Count
    swaps: Count
    too_close_steps: Count
    min_distance_m: float | None
    obstacle_contacts: Count
    spec_satisfied: bool
    missing_goals: list[GoalJson]
    violations: list[str]
    verdict: Literal["satisfied", "violated", "unknown"]
    truncated: bool = Field(description="stopped by max_steps")
    unknown: list[str] = Field(description="liveness conjuncts undecided on a truncated run")
    collision_term: dict[str, bool] = Field(description="G (c & o -> !u) per robot")
    collision_term_steps: dict[str, list[int]] = Field(
        description="per robot, the decision steps where c & o & u held"
    )
    illegal_moves: list[Any] = Field(
        description="successive decision cells that are not moves of the transition system"
    )
    tasks: dict[str, list[TaskVerdict]] = Field(
        default_factory=dict,
        description="per robot with an LTL task (its spec and the scenario's), "
        "each conjunct's verdict",
    )


class RecordedObstacle(_Doc):
    """A true obstacle, numbered as the ``obstacle_detected`` events name it."""

    index: Count
    cell: Cell | None = None
    polygon: list[tuple[float, float]] | None = None
    cells: list[Cell]


class OperatorRecord(_Doc):
    """A settled operator request: the request, the answer (null: past its deadline)."""

    request: dict[str, Any]
    answer: dict[str, Any] | None
    step: Count


class RunDoc(_Doc):
    """``run.json``: the record of a mission (``hri run``)."""

    scenario: str
    seed: int
    dt: float
    steps: Count
    decisions: Count
    steps_per_move: Annotated[int, Field(ge=1)]
    finished: bool
    done_reason: str | None = None
    robots: dict[str, RunRobot]
    utilization: list[tuple[int, float]]
    events: list[Event]
    assignments: list[Assignment]
    operator_log: list[OperatorRecord]
    result: RunResult
    obstacles: list[RecordedObstacle]
    scenario_data: dict[str, Any]


# -- metrics.json and timeseries.json (AUV) -------------------------------------------------


class CrossTrack(_Doc):
    """Statistics of the cross-track error over a run (m)."""

    mean_abs_m: float
    rms_m: float
    p95_abs_m: float
    max_abs_m: float


class SwitchRecord(_Doc):
    """One mode switch of a collaborative run."""

    time_s: float
    position_m: Annotated[list[float], Field(min_length=3, max_length=3)]
    cross_track_m: float
    drift_mps: float
    mode: Literal["manual", "auto"] = Field(description="the mode switched to")
    waypoint: Annotated[int, Field(ge=1)] = Field(description="the active waypoint, from 1")


class RiccatiRecord(_Doc):
    """The switched Riccati set a collaborative run used."""

    set_size: Count
    set_sizes: list[Count] = Field(description="after each backward step")
    steps: Count
    stop_reason: Literal["fixed point", "step limit"]
    epsilon: float
    scaling: Literal["none", "diagonal"]
    hold_steps: Annotated[int, Field(ge=1)]
    sdp_solves: Count


Outcome = Literal["reached", "missed", "pending"]


class MissionMetrics(_Doc):
    """``hri auv crosscurrent`` / ``figure8``: one waypoint mission (Table 2.1's row)."""

    mode: Literal["auto", "manual", "collaborative"]
    waypoints_total: Count
    waypoints_reached: Count
    waypoints_missed: list[Annotated[int, Field(ge=1)]]
    waypoint_outcomes: list[Outcome]
    finished: bool
    route_completed: bool
    deviation_m: list[float | None] = Field(description="closest approach of reached waypoints")
    closest_approach_m: list[float | None]
    final_position_m: Annotated[list[float], Field(min_length=3, max_length=3)]
    next_waypoint_distance_m: float | None
    mission_time_s: float
    operator_time_s: float
    operator_share: Annotated[float, Field(ge=0, le=1)]
    max_utilization: Annotated[float, Field(ge=0, le=1)]
    final_utilization: Annotated[float, Field(ge=0, le=1)]
    cross_track: CrossTrack
    switches: Count
    switch_log: list[SwitchRecord]
    wall_time_s: float
    riccati: RiccatiRecord | None = Field(None, description="collaborative runs only")


class PathRequestRecord(_Doc):
    """One request for a path update (chapter 3)."""

    time_s: float
    position: Annotated[list[float], Field(min_length=2, max_length=2)]
    obstacle: Count
    distance_m: float = Field(description="sensor distance at the request")
    stop_distance_m: float = Field(description="distance to the obstacle when the path came")
    detour: list[Annotated[list[float], Field(min_length=2, max_length=2)]]
    speed_at_answer_mps: float
    answer_position: Annotated[list[float], Field(min_length=2, max_length=2)]


class ObstacleMetrics(_Doc):
    """``hri auv obstacles``: obstacle avoidance with operator path updates."""

    waypoints_total: Count
    waypoints_reached: Count
    finished: bool
    collided: bool
    min_clearance_m: float | None = Field(description="null: no obstacle ever in range")
    mission_time_s: float
    max_rpm: float
    min_rpm: float
    requests: list[PathRequestRecord]
    riccati_set_sizes: list[Count]
    riccati_stop_reason: Literal["fixed point", "step limit"]
    riccati_value_changes: list[float] = Field(
        description="the last steps' relative changes of the value function"
    )
    wall_time_s: float


class SweepSummary(_Doc):
    """Means and standard deviations over the sweep (Table 2.2)."""

    runs: Count
    finished: Count
    deviation_mean_m: list[float | None]
    deviation_std_m: list[float | None]
    deviation_count: list[Count]
    operator_share_mean: float
    operator_share_std: float
    max_utilization_mean: float
    max_utilization_std: float
    mission_time_mean_s: float
    mission_time_std_s: float


class SweepRunRecord(MissionMetrics):
    """One run of the sweep: its current and its mission's metrics."""

    index: Count
    width_m: float
    center_m: float
    strength_mps: float


class SweepMetrics(_Doc):
    """``hri auv sweep``: the robustness sweep."""

    summary: SweepSummary
    wall_time_s: float
    workers: Annotated[int, Field(ge=1)]
    runs: list[SweepRunRecord]


#: ``metrics.json`` of an AUV study: one of the three shapes (unknown keys are refused).
MetricsDoc = MissionMetrics | ObstacleMetrics | SweepMetrics

Column = list[float]


class MissionSeriesColumns(_Doc):
    """The columns of a mission's ``timeseries.json`` (one entry per sample)."""

    t_s: Column
    x_m: Column
    y_m: Column
    z_m: Column
    phi_rad: Column
    theta_rad: Column
    psi_rad: Column
    u_mps: Column
    v_mps: Column
    w_mps: Column
    p_radps: Column
    q_radps: Column
    r_radps: Column
    alpha_rad: Column
    beta_rad: Column
    rpm: Column
    mode: list[Literal[1, 2]] = Field(description="1 manual, 2 autonomous")
    gamma: Column
    cross_track_m: Column
    drift_mps: Column


class ObstacleSeriesColumns(_Doc):
    """The columns of the obstacle study's ``timeseries.json``."""

    t_s: Column
    x_m: Column
    y_m: Column
    z_m: Column
    phi_rad: Column
    theta_rad: Column
    psi_rad: Column
    u_mps: Column
    v_mps: Column
    w_mps: Column
    p_radps: Column
    q_radps: Column
    r_radps: Column
    alpha_rad: Column
    beta_rad: Column
    rpm: Column
    mode: list[Literal[1, 2]] = Field(description="1 stopped for the operator, 2 autonomous")
    sensor_m: Column = Field(description="forward sensor reading r <= 0")


class CurrentRecord(_Doc):
    """The band current of a mission."""

    center_x_m: float
    width_m: float
    velocity_mps: Annotated[list[float], Field(min_length=3, max_length=3)]
    edge_m: float


class PreferenceMap(_Doc):
    """The mode eq. 2.13 prefers on a grid of cross-track error and drift."""

    cross_track_m: Annotated[list[float], Field(min_length=3, max_length=3)] = Field(
        description="lo, hi, count"
    )
    drift_mps: Annotated[list[float], Field(min_length=3, max_length=3)]
    gamma: float
    rows: list[Annotated[str, Field(pattern="^[12]+$")]] = Field(
        description="one string per drift value, one character (mode) per cross-track value"
    )


Point3 = Annotated[list[float], Field(min_length=3, max_length=3)]


class MissionTimeseries(_Doc):
    """``timeseries.json`` of ``hri auv crosscurrent`` / ``figure8``."""

    format: Literal[1]
    kind: Literal["mission"]
    mode: Literal["auto", "manual", "collaborative"]
    sample_s: float
    series: MissionSeriesColumns
    waypoints: list[Point3]
    outcomes: list[Outcome]
    event_time_s: list[float | None]
    mission_time_s: float
    operator_time_s: float
    current: CurrentRecord | None
    preference: PreferenceMap | None


class ObstacleRecord(_Doc):
    """A box obstacle."""

    center_m: Annotated[list[float], Field(min_length=2, max_length=2)]
    size_m: Annotated[list[float], Field(min_length=2, max_length=2)]


class ObstacleTimeseries(_Doc):
    """``timeseries.json`` of ``hri auv obstacles``."""

    format: Literal[1]
    kind: Literal["obstacles"]
    sample_s: float
    series: ObstacleSeriesColumns
    waypoints: list[Point3]
    reached_time_s: list[float]
    mission_time_s: float
    obstacles: list[ObstacleRecord]
    sensor_range_m: float
    requests: list[PathRequestRecord]


#: ``timeseries.json`` of an AUV run.
TimeseriesDoc = MissionTimeseries | ObstacleTimeseries

SCHEMAS: dict[str, type[BaseModel]] = {
    "plan": PlanDoc,
    "run": RunDoc,
    "verify": VerifyDoc,
}


_UNIONS: dict[str, Any] = {"metrics": MetricsDoc, "timeseries": TimeseriesDoc}


def schema_of(kind: str) -> dict[str, Any]:
    """Return the JSON Schema of an output (``plan``, ``run``, ``verify``, ``metrics``, ...).

    Raises
    ------
    ValueError
        For another ``kind``.
    """
    from pydantic import TypeAdapter

    if kind in _UNIONS:
        schema = TypeAdapter(_UNIONS[kind]).json_schema()
        schema["title"] = f"{kind}.json"
    elif kind in SCHEMAS:
        schema = SCHEMAS[kind].model_json_schema()
        schema["title"] = f"{kind}.json"
    else:
        raise ValueError(f"no schema for {kind!r}: plan, run, verify, metrics or timeseries")
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    return schema
