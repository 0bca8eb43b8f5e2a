"""Discrete-time LQR: the Riccati map of eq. 2.11 and infinite-horizon gains.

The Riccati map for one mode is

.. math::

    \\rho(P) = Q + A^T P A - A^T P B (R + B^T P B)^{-1} B^T P A,

with gain :math:`K = (R + B^T P B)^{-1} B^T P A` and input :math:`U = -K X` (eq. 2.14).
The infinite-horizon solution is computed with the structure-preserving doubling
algorithm, independently of :func:`scipy.linalg.solve_discrete_are` (which the tests
use as the reference).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hri_formal.errors import SimulationError

__all__ = ["LQRResult", "riccati_map", "lqr_gain", "dlqr"]


@dataclass(frozen=True)
class LQRResult:
    """Infinite-horizon discrete LQR solution.

    Attributes
    ----------
    K : ndarray, shape (m, n)
        Gain, :math:`U = -K X`.
    P : ndarray, shape (n, n)
        Stabilizing solution of the discrete algebraic Riccati equation.
    eigs : ndarray, shape (n,)
        Closed-loop eigenvalues of :math:`A - B K`.
    iterations : int
        Doubling iterations used.
    """

    K: np.ndarray
    P: np.ndarray
    eigs: np.ndarray
    iterations: int


def lqr_gain(P: np.ndarray, A: np.ndarray, B: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Gain :math:`K = (R + B^T P B)^{-1} B^T P A` (shape (m, n)) for cost-to-go ``P``."""
    bp = B.T @ P
    return np.linalg.solve(R + bp @ B, bp @ A)


def riccati_map(
    P: np.ndarray, A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray
) -> np.ndarray:
    """One backward step of the Riccati difference equation (eq. 2.11).

    Parameters
    ----------
    P : ndarray, shape (n, n)
        Cost-to-go at step k+1.
    A : ndarray, shape (n, n)
    B : ndarray, shape (n, m)
    Q : ndarray, shape (n, n)
    R : ndarray, shape (m, m)

    Returns
    -------
    ndarray, shape (n, n)
        Cost-to-go at step k (symmetrized).
    """
    pa = P @ A
    bpa = B.T @ pa
    out = Q + A.T @ pa - bpa.T @ np.linalg.solve(R + B.T @ P @ B, bpa)
    return 0.5 * (out + out.T)


def dlqr(
    A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, tol: float = 1e-12
) -> LQRResult:
    """Infinite-horizon discrete LQR by structure-preserving doubling.

    Solves :math:`P = \\rho(P)` for the stabilizing :math:`P \\succeq 0`.

    Parameters
    ----------
    A : ndarray, shape (n, n)
    B : ndarray, shape (n, m)
    Q : ndarray, shape (n, n), positive semidefinite
    R : ndarray, shape (m, m), positive definite
    tol : float
        Relative convergence tolerance on P.

    Returns
    -------
    LQRResult

    Raises
    ------
    SimulationError
        If the doubling does not converge (e.g. (A, B) not stabilizable).

    References
    ----------
    E. K.-W. Chu et al., "Structure-preserving algorithms for periodic discrete-time
    algebraic Riccati equations", Int. J. Control 77 (2004).
    """
    n = A.shape[0]
    ak = A.copy()
    gk = B @ np.linalg.solve(R, B.T)
    hk = Q.copy()
    eye = np.eye(n)
    for it in range(1, 200):
        w = np.linalg.solve(eye + gk @ hk, np.column_stack([ak, gk]))
        w_a, w_g = w[:, :n], w[:, n:]
        a_new = ak @ w_a
        g_new = gk + ak @ w_g @ ak.T
        h_new = hk + ak.T @ hk @ w_a
        done = np.linalg.norm(h_new - hk) <= tol * max(1.0, float(np.linalg.norm(h_new)))
        ak, gk, hk = a_new, 0.5 * (g_new + g_new.T), 0.5 * (h_new + h_new.T)
        if done:
            k = lqr_gain(hk, A, B, R)
            return LQRResult(K=k, P=hk, eigs=np.linalg.eigvals(A - B @ k), iterations=it)
    raise SimulationError("LQR doubling did not converge; is (A, B) stabilizable?")
