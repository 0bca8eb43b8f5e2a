"""The scenario file schema (pydantic): types, ranges and unknown keys.

Defaults are those of the domain values in :mod:`hri_formal.scenario.model`, defined there
once. Semantic checks (cells on the grid, goals outside obstacles, ...) are the loader's.
"""

from __future__ import annotations

from typing import Annotated, Literal, Union

from pydantic import BaseModel, ConfigDict, Field, StrictFloat, StrictInt

from hri_formal.scenario.model import OperatorParams as _O
from hri_formal.scenario.model import ProtocolParams as _P
from hri_formal.scenario.model import Robot as _R
from hri_formal.scenario.model import Scenario as _S
from hri_formal.scenario.model import TrustParams as _T

__all__ = ["ScenarioIn", "PolygonIn", "MAX_SIDE"]

#: Most cells along a side of a workspace.
MAX_SIDE = 2000

_Num = Union[StrictInt, StrictFloat]  # noqa: UP007 - pydantic union of annotated types
_CellIn = Annotated[list[StrictInt], Field(min_length=2, max_length=2)]
_Point = Annotated[list[_Num], Field(min_length=2, max_length=2)]


class _Strict(BaseModel):
    # NaN and infinities are meaningless for every number of a scenario (sizes, ranges,
    # coefficients): YAML's .nan / .inf are refused.
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)


class _PolygonIn(_Strict):
    polygon: Annotated[list[_Point], Field(min_length=3)]


class _WorkspaceIn(_Strict):
    cols: Annotated[StrictInt, Field(ge=1, le=MAX_SIDE)]
    rows: Annotated[StrictInt, Field(ge=1, le=MAX_SIDE)]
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
    initial_trust: Annotated[_Num, Field(ge=0, le=1)] = _R.initial_trust
    spec: str | None = None


class _TrustIn(_Strict):
    A: _Num = _T.A
    B1: _Num = _T.B1
    B2: _Num = _T.B2
    C1: _Num = _T.C1
    C2: _Num = _T.C2
    D1: _Num = _T.D1
    D2: _Num = _T.D2
    C_O: Annotated[_Num, Field(ge=0)] = _T.C_O
    C_G: Annotated[_Num, Field(ge=0)] = _T.C_G
    C_H: Annotated[_Num, Field(le=0)] = _T.C_H


class _OperatorIn(_Strict):
    consent_threshold: Annotated[_Num, Field(ge=0, le=1)] = _O.consent_threshold
    tau: Annotated[_Num, Field(ge=1)] = _O.tau
    release_distance: Annotated[_Num, Field(ge=0)] = _O.release_distance
    clearance: Annotated[_Num, Field(ge=0)] = _O.clearance
    min_gain: Annotated[StrictInt, Field(ge=1)] = _O.min_gain
    response_budget: Annotated[StrictInt, Field(ge=0)] = _O.response_budget
    model: Literal["human", "ideal"] = "human"
    reaction_time: Annotated[_Num, Field(ge=0)] = _O.reaction_time
    reaction_spread: Annotated[_Num, Field(ge=0)] = _O.reaction_spread
    path_time: Annotated[_Num, Field(ge=0)] = _O.path_time
    path_spread: Annotated[_Num, Field(ge=0)] = _O.path_spread
    path_noise: Annotated[_Num, Field(ge=0, le=1)] = _O.path_noise
    decline_rate: Annotated[_Num, Field(ge=0, le=1)] = _O.decline_rate


class _ProtocolIn(_Strict):
    min_separation: Annotated[_Num, Field(ge=0)] | None = None
    wait_bound: Annotated[StrictInt, Field(ge=1)] = _P.wait_bound
    replan_bound: Annotated[StrictInt, Field(ge=1)] = _P.replan_bound
    local_margin: Annotated[StrictInt, Field(ge=0)] = _P.local_margin
    steps_per_move: Annotated[StrictInt, Field(ge=2, le=200)] = _P.steps_per_move
    planning_rounds: Annotated[StrictInt, Field(ge=1, le=20)] = _P.planning_rounds
    lookahead: Annotated[StrictInt, Field(ge=0, le=50)] = _P.lookahead
    retry_after: Annotated[StrictInt, Field(ge=1)] = _P.retry_after
    blocked_patience: Annotated[StrictInt, Field(ge=1)] | None = None
    conflict_limit: Annotated[StrictInt, Field(ge=2)] = _P.conflict_limit
    supervisor_reach: Annotated[StrictInt, Field(ge=1)] = _P.supervisor_reach
    supervisor_margins: Annotated[list[Annotated[StrictInt, Field(ge=0)]], Field(min_length=1)] = (
        list(_P.supervisor_margins)
    )
    supervisor_full_map: Annotated[StrictInt, Field(ge=0)] = _P.supervisor_full_map
    supervisor_timeout: Annotated[_Num, Field(gt=0)] = _P.supervisor_timeout
    improve_queries: Annotated[StrictInt, Field(ge=0, le=1_000_000)] = _P.improve_queries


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
    max_steps: Annotated[StrictInt, Field(ge=1)] = _S.max_steps
    dt: Annotated[_Num, Field(gt=0, le=10)] = _S.dt
    horizon: Annotated[StrictInt, Field(ge=1)] | None = None


ScenarioIn = _ScenarioIn
PolygonIn = _PolygonIn
