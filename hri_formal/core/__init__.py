"""The discrete world: workspaces, labelled transition systems and space-time reservations.

Nothing here depends on the model checker; everything above builds on it.
"""

from hri_formal.core.reservations import *  # noqa: F403
from hri_formal.core.reservations import __all__ as _reservations_all
from hri_formal.core.transition import *  # noqa: F403
from hri_formal.core.transition import __all__ as _transition_all
from hri_formal.core.workspace import *  # noqa: F403
from hri_formal.core.workspace import __all__ as _workspace_all

__all__ = [*_workspace_all, *_transition_all, *_reservations_all]
