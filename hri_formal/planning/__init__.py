"""Plans from the model checker: single robots, joint plans, team plans, reference planners.

- :mod:`~hri_formal.planning.single`: one robot's plan from a NuSMV counterexample, verified.
- :mod:`~hri_formal.planning.joint`: several robots in one centralized model.
- :mod:`~hri_formal.planning.team`: a scenario's goal assignment and per-robot plans.
- :mod:`~hri_formal.planning.reference`: explicit-state planners the tests compare against.
- :mod:`~hri_formal.planning.report`: ``plan.json``.
"""

from hri_formal.planning.joint import *  # noqa: F403
from hri_formal.planning.joint import __all__ as _joint_all
from hri_formal.planning.single import *  # noqa: F403
from hri_formal.planning.single import __all__ as _single_all

__all__ = [*_single_all, *_joint_all]
