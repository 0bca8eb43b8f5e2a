"""The multi-robot ISR mission with a human supervisor (thesis chapter 4, sections 4.2-4.5)."""

from hri_formal.mission.assign import trust_assignment, trust_shares
from hri_formal.mission.protocol import Decision, Intent, resolve
from hri_formal.mission.report import check_log, run_json
from hri_formal.mission.sim import MissionLog, RobotLog, run_mission
from hri_formal.mission.trust import TrustModel, human_performance, utilization

__all__ = [
    "run_mission",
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
