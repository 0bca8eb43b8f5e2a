"""Operator workload: the utilization ratio of eqs. 2.8-2.9.

.. math::

    \\gamma_{k+1} = \\left(1 - \\frac{\\Delta t}{\\tau_\\gamma}\\right)\\gamma_k
                   + \\frac{\\Delta t}{\\tau_\\gamma} b_\\sigma ,

with :math:`b_\\sigma = 1` while the operator is engaged (manual mode) and 0 otherwise.
For :math:`0 \\le \\Delta t \\le \\tau_\\gamma` the update is a convex combination of
:math:`\\gamma_k` and :math:`b_\\sigma`, so :math:`\\gamma` stays in [0, 1]; the result is
also clipped to guard against round-off.
"""

from __future__ import annotations

import numpy as np

from hri_formal.errors import ScenarioError

__all__ = ["utilization_step", "utilization_matrix", "utilization_series"]


def _check(dt: float, tau: float) -> None:
    if not (tau > 0 and 0 < dt <= tau):
        raise ScenarioError(f"need 0 < dt <= tau, got dt={dt}, tau={tau}", key="workload.tau_s")


def utilization_step(gamma: float, engaged: bool, dt: float, tau: float = 500.0) -> float:
    """One step of eq. 2.8, kept in [0, 1].

    Parameters
    ----------
    gamma : float
        Current utilization ratio.
    engaged : bool
        Whether the operator is in the loop during this step (:math:`b_\\sigma`).
    dt, tau : float
        Time step and operator sensitivity :math:`\\tau_\\gamma` (s).

    Returns
    -------
    float
    """
    _check(dt, tau)
    a = dt / tau
    g = (1.0 - a) * gamma + a * (1.0 if engaged else 0.0)
    return min(1.0, max(0.0, g))


def utilization_matrix(engaged: bool, dt: float, tau: float = 500.0) -> np.ndarray:
    """Return the 2x2 matrix of eq. 2.9 acting on ``[gamma, 1]``.

    Returns
    -------
    ndarray, shape (2, 2)
    """
    _check(dt, tau)
    a = dt / tau
    return np.array([[1.0 - a, a * (1.0 if engaged else 0.0)], [0.0, 1.0]])


def utilization_series(
    engaged: np.ndarray, dt: float, tau: float = 500.0, gamma0: float = 0.0
) -> np.ndarray:
    """Utilization over a whole engagement record.

    Parameters
    ----------
    engaged : array_like of bool, shape (N,)
    dt, tau : float
    gamma0 : float

    Returns
    -------
    ndarray, shape (N + 1,)
        ``gamma[0] = gamma0`` and ``gamma[k+1]`` after step k.
    """
    out = np.empty(len(engaged) + 1)
    out[0] = gamma0
    for k, b in enumerate(engaged):
        out[k + 1] = utilization_step(out[k], bool(b), dt, tau)
    return out
