r"""First-order robot kinematics (eq. 4.1) and the LQR law that drives a robot between cells.

Each robot obeys :math:`\dot x = u` in the plane. Discretized exactly with step
:math:`\Delta t` (zero-order hold) it is :math:`x_{k+1} = x_k + \Delta t\, u_k`. The LQR law
:math:`u_k = -K (x_k - x^\star)` towards a cell midpoint :math:`x^\star` minimizes
:math:`\sum_k (x_k - x^\star)^T Q (x_k - x^\star) + u_k^T R u_k`; with :math:`Q = qI`,
:math:`R = rI` the gain is :math:`K = kI` and the closed loop
:math:`x_{k+1} - x^\star = (1 - \Delta t\, k)(x_k - x^\star)` with
:math:`0 < 1 - \Delta t\, k < 1`: the robot moves on the straight segment to the midpoint
without overshoot, so from one cell it only ever crosses into the next cell of its plan
(the bisimulation property of section 4.3.1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

__all__ = ["LqrLaw", "lqr_law"]


@dataclass(frozen=True)
class LqrLaw:
    """A discrete LQR law for :math:`x_{k+1} = x_k + \\Delta t\\, u_k` in the plane.

    Attributes
    ----------
    dt : float
        Time step, seconds.
    K : ndarray, shape (2, 2)
        Feedback gain.
    """

    dt: float
    K: np.ndarray

    @property
    def contraction(self) -> float:
        """Largest closed-loop eigenvalue modulus (the error shrinks by it every step)."""
        return float(max(abs(np.linalg.eigvals(np.eye(2) - self.dt * self.K))))

    def step(self, x: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return the next position and the input applied.

        Parameters
        ----------
        x, target : ndarray, shape (2,)
        """
        u = -self.K @ (x - target)
        return x + self.dt * u, u


def lqr_law(dt: float, q: float = 1.0, r: float = 0.01) -> LqrLaw:
    """Return the LQR law of weights :math:`Q = qI`, :math:`R = rI` at time step ``dt``.

    The gain solves the discrete algebraic Riccati equation
    :math:`P = Q + A^T P A - A^T P B (R + B^T P B)^{-1} B^T P A` with :math:`A = I`,
    :math:`B = \\Delta t I`, and :math:`K = (R + B^T P B)^{-1} B^T P A`.

    Examples
    --------
    >>> law = lqr_law(0.1)
    >>> round(law.contraction, 3)
    0.382
    """
    a = np.eye(2)
    b = dt * np.eye(2)
    qm = q * np.eye(2)
    rm = r * np.eye(2)
    p = scipy.linalg.solve_discrete_are(a, b, qm, rm)
    k = np.linalg.solve(rm + b.T @ p @ b, b.T @ p @ a)
    return LqrLaw(dt, k)
