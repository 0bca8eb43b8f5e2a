"""Assume-guarantee contracts (thesis section 4.3.2).

The algebra (:mod:`~hri_formal.contracts.algebra`) is written over an abstract assertion
theory; :class:`Contract` instantiates it for LTL, decided by NuSMV over free
propositions (:mod:`~hri_formal.contracts.ltl_backend`).
:mod:`~hri_formal.contracts.decomposition` splits a scenario's team specification
(eq. 4.2) into one contract per robot and checks the proof obligations.
"""

from hri_formal.contracts.algebra import *  # noqa: F403
from hri_formal.contracts.algebra import __all__ as _algebra_all
from hri_formal.contracts.ltl import *  # noqa: F403
from hri_formal.contracts.ltl import __all__ as _ltl_all
from hri_formal.contracts.ltl_backend import is_satisfiable, is_valid
from hri_formal.contracts.result import *  # noqa: F403
from hri_formal.contracts.result import __all__ as _result_all

__all__ = [*_algebra_all, *_ltl_all, *_result_all, "is_valid", "is_satisfiable"]
