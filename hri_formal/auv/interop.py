"""python-control interoperability (optional dependency ``control``).

:func:`to_statespace` returns the linearized model of eq. 2.2 (or the path-following model
on :math:`[X', e, d]`) as a discrete-time :class:`control.StateSpace`, so the usual
analysis tools (``control.dlqr``, ``control.poles``, ``control.step_response`` ...) apply.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hri_formal.auv.linearize import LinearModel
from hri_formal.errors import HriFormalError

__all__ = ["STATE_LABELS", "INPUT_LABELS", "to_statespace"]

#: Names of the reduced states (eq. 2.6) and of the inputs.
STATE_LABELS = ("dz", "dtheta", "dpsi", "du", "dv", "dw", "dq", "dr")
INPUT_LABELS = ("dalpha", "dbeta", "drpm")


def to_statespace(
    model: LinearModel, A: np.ndarray | None = None, B: np.ndarray | None = None
) -> Any:
    """Return the discrete model as a :class:`control.StateSpace` (sampling time ``model.dt``).

    Parameters
    ----------
    model : LinearModel
    A, B : ndarray, optional
        Another discrete model of the same sampling time (e.g. the path-following model
        of :func:`hri_formal.auv.missions.path_model`); default ``model.A, model.B``.

    Returns
    -------
    control.StateSpace
        Outputs are the full state (:math:`C = I`, :math:`D = 0`).

    Raises
    ------
    HriFormalError
        If python-control is not installed (``pip install control``).
    """
    try:
        import control
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise HriFormalError("python-control is not installed: pip install control") from exc
    a = model.A if A is None else np.asarray(A)
    b = model.B if B is None else np.asarray(B)
    n = a.shape[0]
    states = list(STATE_LABELS) + [f"x{i}" for i in range(len(STATE_LABELS), n)]
    if n == 10:
        states[8:10] = ["e", "d"]
    return control.ss(
        a,
        b,
        np.eye(n),
        np.zeros((n, b.shape[1])),
        model.dt,
        states=states[:n],
        inputs=list(INPUT_LABELS),
    )
