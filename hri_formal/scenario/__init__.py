"""Scenarios: the domain model, the file schema, loading and the Moving AI import.

:mod:`~hri_formal.scenario.model` (the domain values), :mod:`~hri_formal.scenario.schema`
(pydantic), :mod:`~hri_formal.scenario.load` (YAML in, domain values out) and
:mod:`~hri_formal.scenario.movingai`.
"""

from hri_formal.scenario.load import *  # noqa: F403
from hri_formal.scenario.load import __all__ as _load_all
from hri_formal.scenario.model import *  # noqa: F403
from hri_formal.scenario.model import __all__ as _model_all

__all__ = [*_model_all, *_load_all]
