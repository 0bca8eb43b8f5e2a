"""hri-formal: formal methods for human-robot interaction.

Symbolic motion planning with NuSMV over labelled grid transition systems (thesis chapter
4), and a companion AUV control module (:mod:`hri_formal.auv`, chapters 2-3).

The main objects are re-exported here (imported on first use, so the command line starts
quickly)::

    from hri_formal import Workspace, grid_transition_system, parse, plan
"""

from typing import TYPE_CHECKING

from hri_formal._lazy import lazy_exports

__version__ = "0.1.0"

if TYPE_CHECKING:  # pragma: no cover - the names the lazy re-export provides
    from hri_formal.core.transition import *  # noqa: F403
    from hri_formal.core.workspace import *  # noqa: F403
    from hri_formal.errors import *  # noqa: F403
    from hri_formal.ltl import *  # noqa: F403
    from hri_formal.planning.single import *  # noqa: F403

__getattr__, __dir__ = lazy_exports(
    __name__,
    (
        "hri_formal.errors",
        "hri_formal.ltl",
        "hri_formal.planning.single",
        "hri_formal.core.transition",
        "hri_formal.core.workspace",
    ),
    globals(),
)
