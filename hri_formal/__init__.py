"""hri-formal: formal methods for human-robot interaction.

Symbolic motion planning with NuSMV over labelled grid transition systems (thesis chapter
4), and a companion AUV control module (:mod:`hri_formal.auv`, chapters 2-3).

The main objects are re-exported here::

    from hri_formal import Workspace, grid_transition_system, parse, plan
"""

from hri_formal.core.transition import *  # noqa: F403
from hri_formal.core.transition import __all__ as _transition_all
from hri_formal.core.workspace import *  # noqa: F403
from hri_formal.core.workspace import __all__ as _workspace_all
from hri_formal.errors import *  # noqa: F403
from hri_formal.errors import __all__ as _errors_all
from hri_formal.ltl import *  # noqa: F403
from hri_formal.ltl import __all__ as _ltl_all
from hri_formal.planning.single import *  # noqa: F403
from hri_formal.planning.single import __all__ as _planning_all

__version__ = "0.1.0"

__all__ = [*_errors_all, *_ltl_all, *_planning_all, *_transition_all, *_workspace_all]
