"""JSON Schemas of the machine-readable outputs, generated from pydantic models.

``plan.json`` (:class:`PlanDoc`), ``run.json`` (:class:`RunDoc`), ``verify.json``
(:class:`VerifyDoc`) and the AUV studies' ``metrics.json`` (:class:`MetricsDoc`).
:func:`schema_of` returns the JSON Schema (draft 2020-12) that ``hri schema KIND`` prints;
the tests validate every output they write against it with ``jsonschema``.

The models describe the documents; the documents are still written by the modules that
own them (:mod:`hri_formal.planning.report`, :mod:`hri_formal.mission.report`,
:mod:`hri_formal.contracts.report`, :mod:`hri_formal.auv.studies`). A key added there must be
added here too, or the schema tests fail. ``plan``, ``run`` and ``verify`` forbid unknown
keys (events may carry any details after their common keys); ``metrics`` allows them, as the
AUV studies each add their own.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field

__all__ = [
    "PlanDoc",
    "RunDoc",
    "VerifyDoc",
    "MetricsDoc",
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


# -- metrics.json (AUV) ----------------------------------------------------------------------


class _Open(BaseModel):
    model_config = ConfigDict(extra="allow")


class MissionMetrics(_Open):
    """``hri auv crosscurrent`` / ``figure8``: one waypoint mission."""

    mode: str
    waypoints_total: Count
    waypoints_reached: Count
    finished: bool
    mission_time_s: float


class ObstacleMetrics(_Open):
    """``hri auv obstacles``: obstacle avoidance with operator path updates."""

    waypoints_total: Count
    waypoints_reached: Count
    finished: bool
    collided: bool
    min_clearance_m: float
    requests: list[dict[str, Any]]


class SweepMetrics(_Open):
    """``hri auv sweep``: the robustness sweep."""

    summary: dict[str, Any]
    runs: list[dict[str, Any]]


#: ``metrics.json`` of an AUV study: one of the three shapes.
MetricsDoc = MissionMetrics | ObstacleMetrics | SweepMetrics

SCHEMAS: dict[str, type[BaseModel]] = {
    "plan": PlanDoc,
    "run": RunDoc,
    "verify": VerifyDoc,
}


def schema_of(kind: str) -> dict[str, Any]:
    """Return the JSON Schema of an output: ``plan``, ``run``, ``verify`` or ``metrics``.

    Raises
    ------
    ValueError
        For another ``kind``.
    """
    from pydantic import TypeAdapter

    if kind == "metrics":
        schema = TypeAdapter(MetricsDoc).json_schema()
        schema["title"] = "metrics.json"
    elif kind in SCHEMAS:
        schema = SCHEMAS[kind].model_json_schema()
        schema["title"] = f"{kind}.json"
    else:
        raise ValueError(f"no schema for {kind!r}: plan, run, verify or metrics")
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    return schema
