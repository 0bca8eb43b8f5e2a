"""The discrete world: workspaces, labelled transition systems and space-time reservations.

Nothing here depends on the model checker; everything above builds on it. The names of
``workspace``, ``transition`` and ``reservations`` are re-exported here, imported on first
use (so the command line's light modules, ``core.files`` and ``core.messages``, do not pull
in networkx and shapely).
"""

from typing import TYPE_CHECKING

from hri_formal._lazy import lazy_exports

if TYPE_CHECKING:  # pragma: no cover
    from hri_formal.core.reservations import *  # noqa: F403
    from hri_formal.core.transition import *  # noqa: F403
    from hri_formal.core.workspace import *  # noqa: F403

__getattr__, __dir__ = lazy_exports(
    __name__,
    (
        "hri_formal.core.workspace",
        "hri_formal.core.transition",
        "hri_formal.core.reservations",
    ),
    globals(),
)
