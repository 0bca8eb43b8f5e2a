"""The multi-robot ISR mission with a human supervisor (thesis chapter 4, sections 4.2-4.5).

:class:`Mission` steps a mission one decision step at a time; :func:`run_mission` runs it
to its end. The human supervisor is an :class:`Operator` (:class:`SimulatedOperator` by
default, :class:`ReplayOperator` to replay a recorded session).
"""

from hri_formal.mission.assignment import trust_assignment, trust_shares
from hri_formal.mission.log import MissionLog, RobotLog
from hri_formal.mission.loop import Mission, run_mission
from hri_formal.mission.operator import (
    HumanModel,
    Operator,
    OperatorAnswer,
    OperatorContext,
    OperatorRequest,
    ReplayOperator,
    SimulatedOperator,
    simulated_operator,
)
from hri_formal.mission.protocol import Decision, Intent, resolve
from hri_formal.mission.report import check_log, run_json
from hri_formal.mission.trust import TrustModel, human_performance, utilization
from hri_formal.mission.view import OperatorView, RobotView, Snapshot

__all__ = [
    "Mission",
    "run_mission",
    "Snapshot",
    "RobotView",
    "OperatorView",
    "Operator",
    "OperatorRequest",
    "OperatorAnswer",
    "OperatorContext",
    "SimulatedOperator",
    "HumanModel",
    "simulated_operator",
    "ReplayOperator",
    "MissionLog",
    "RobotLog",
    "check_log",
    "run_json",
    "TrustModel",
    "human_performance",
    "utilization",
    "trust_shares",
    "trust_assignment",
    "Intent",
    "Decision",
    "resolve",
]
