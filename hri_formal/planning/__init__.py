"""Plans from the model checker: single robots, joint plans, team plans, reference planners.

- :mod:`~hri_formal.planning.single`: one robot's plan from a NuSMV counterexample, verified.
- :mod:`~hri_formal.planning.joint`: several robots in one centralized model.
- :mod:`~hri_formal.planning.team`: a scenario's goal assignment and per-robot plans.
- :mod:`~hri_formal.planning.reference`: explicit-state planners the tests compare against.
- :mod:`~hri_formal.planning.report`: ``plan.json``.
- :mod:`~hri_formal.planning.engines`: the engine names (no dependencies, for the CLI).

The names of ``single`` and ``joint`` are re-exported here, imported on first use.
"""

from typing import TYPE_CHECKING

from hri_formal._lazy import lazy_exports

if TYPE_CHECKING:  # pragma: no cover
    from hri_formal.planning.joint import *  # noqa: F403
    from hri_formal.planning.single import *  # noqa: F403

__getattr__, __dir__ = lazy_exports(
    __name__, ("hri_formal.planning.single", "hri_formal.planning.joint"), globals()
)
