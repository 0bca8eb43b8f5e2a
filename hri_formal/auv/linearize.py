"""Steady-cruise trim, numerical Jacobians and exact ZOH discretization (eqs. 2.2-2.7).

The reduced model keeps the thesis's 8 states and 3 inputs (eq. 2.6, Appendix B)

.. math::

    X = [\\Delta z, \\Delta\\theta, \\Delta\\psi, \\Delta u, \\Delta v, \\Delta w,
         \\Delta q, \\Delta r]^T, \\qquad
    U = [\\Delta\\alpha, \\Delta\\beta, \\Delta rpm]^T,

obtained by differentiating the nonlinear model of :mod:`hri_formal.auv.vehicle` about a
trim at forward speed ``u0`` with :math:`\\phi = p = v = \\beta = 0` (roll is assumed
self-stabilized and is held at zero, as in the thesis), and discretizing exactly with a
zero-order hold,

.. math::

    \\exp\\left(\\begin{bmatrix} A_c & B_c \\\\ 0 & 0 \\end{bmatrix} \\Delta t\\right)
    = \\begin{bmatrix} A & B \\\\ 0 & I \\end{bmatrix}.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm
from scipy.optimize import least_squares

from hri_formal.auv.vehicle import VehicleParams, vehicle_derivative
from hri_formal.errors import SimulationError

__all__ = [
    "Trim",
    "LinearModel",
    "REDUCED_STATES",
    "trim_cruise",
    "full_state",
    "reduce_state",
    "continuous_jacobians",
    "zoh",
    "linearize",
]

#: Indices of the 8 reduced states in the 12-state vector: z, theta, psi, u, v, w, q, r.
REDUCED_STATES = (2, 4, 5, 6, 7, 8, 10, 11)


@dataclass(frozen=True)
class Trim:
    """Steady straight-line cruise at constant depth.

    Attributes
    ----------
    u0, w0, theta0 : float
        Forward and heave velocity relative to the water (m/s), pitch angle (rad).
    alpha0, rpm0 : float
        Stern-plane angle (rad) and propeller speed (rpm) that hold the trim.
    state : ndarray, shape (12,)
        Full nonlinear state at the trim (x = y = z = psi = 0).
    inputs : ndarray, shape (3,)
        ``[alpha0, 0, rpm0]``.
    """

    u0: float
    w0: float
    theta0: float
    alpha0: float
    rpm0: float
    state: np.ndarray
    inputs: np.ndarray


@dataclass(frozen=True)
class LinearModel:
    """Discrete linear model :math:`X_{k+1} = A X_k + B U_k` (eq. 2.2).

    Attributes
    ----------
    A : ndarray, shape (8, 8)
    B : ndarray, shape (8, 3)
    Ac : ndarray, shape (8, 8)
        Continuous-time Jacobian.
    Bc : ndarray, shape (8, 3)
    dt : float
        Sampling time (s).
    trim : Trim
    """

    A: np.ndarray
    B: np.ndarray
    Ac: np.ndarray
    Bc: np.ndarray
    dt: float
    trim: Trim


def trim_cruise(params: VehicleParams, u0: float) -> Trim:
    """Solve for the steady-cruise trim at forward speed ``u0``.

    Unknowns ``[w0, theta0, alpha0, rpm0]`` make :math:`\\dot u = \\dot w = \\dot q = 0`
    and :math:`\\dot z = 0` with :math:`v = p = q = r = \\phi = \\beta = 0`.

    Parameters
    ----------
    params : VehicleParams
    u0 : float
        Cruise speed relative to the water (m/s), > 0.

    Returns
    -------
    Trim

    Raises
    ------
    SimulationError
        If no trim within the input limits exists at this speed.
    """

    def make(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        s = np.zeros(12)
        s[4], s[6], s[8] = x[1], u0, x[0]
        return s, np.array([x[2], 0.0, x[3]])

    def resid(x: np.ndarray) -> np.ndarray:
        s, uin = make(x)
        d = vehicle_derivative(params, s, uin)
        return np.array([d[6], d[8], d[10] * 10.0, d[2]])

    guess = np.array([0.0, 0.0, 0.0, np.sqrt(-params.coeffs["X_uu"] * u0 * u0 / params.c_thrust)])
    sol = least_squares(resid, guess, x_scale=[0.1, 0.1, 0.1, 1000.0], xtol=1e-14, ftol=1e-14)
    if not sol.success or np.max(np.abs(sol.fun)) > 1e-8:
        raise SimulationError(f"no steady cruise trim at u0={u0}: residual {sol.fun}")
    w0, th0, a0, n0 = (float(v) for v in sol.x)
    if abs(a0) > params.fin_max or not params.rpm_min <= n0 <= params.rpm_max:
        raise SimulationError(f"trim at u0={u0} needs alpha={a0:.3f} rad, rpm={n0:.0f}")
    s, uin = make(sol.x)
    return Trim(u0=u0, w0=w0, theta0=th0, alpha0=a0, rpm0=n0, state=s, inputs=uin)


def full_state(trim: Trim, x_red: np.ndarray) -> np.ndarray:
    """Embed a reduced deviation ``X`` (shape (8,)) into a full 12-state vector."""
    s = trim.state.copy()
    s[list(REDUCED_STATES)] += np.asarray(x_red, dtype=float)
    return s


def reduce_state(trim: Trim, state: np.ndarray) -> np.ndarray:
    """Deviation ``X`` (eqs. 2.5-2.6, shape (8,)) of a full state from the trim."""
    return np.asarray(state, dtype=float)[list(REDUCED_STATES)] - trim.state[list(REDUCED_STATES)]


def continuous_jacobians(
    params: VehicleParams, trim: Trim, rel_step: float = 1e-6
) -> tuple[np.ndarray, np.ndarray]:
    """Central-difference Jacobians of the reduced dynamics at the trim.

    Parameters
    ----------
    params : VehicleParams
    trim : Trim
    rel_step : float
        Step relative to the typical magnitude of each variable.

    Returns
    -------
    Ac : ndarray, shape (8, 8)
    Bc : ndarray, shape (8, 3)
    """
    idx = list(REDUCED_STATES)
    xs = np.array([1.0, 0.1, 0.1, 1.0, 1.0, 1.0, 0.1, 0.1]) * rel_step * 1e2
    us = np.array([0.1, 0.1, 1000.0]) * rel_step * 1e2
    ac = np.zeros((8, 8))
    bc = np.zeros((8, 3))
    for j in range(8):
        e = np.zeros(8)
        e[j] = xs[j]
        fp = vehicle_derivative(params, full_state(trim, e), trim.inputs)[idx]
        fm = vehicle_derivative(params, full_state(trim, -e), trim.inputs)[idx]
        ac[:, j] = (fp - fm) / (2 * xs[j])
    for j in range(3):
        e = np.zeros(3)
        e[j] = us[j]
        fp = vehicle_derivative(params, trim.state, trim.inputs + e)[idx]
        fm = vehicle_derivative(params, trim.state, trim.inputs - e)[idx]
        bc[:, j] = (fp - fm) / (2 * us[j])
    return ac, bc


def zoh(ac: np.ndarray, bc: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretization.

    Parameters
    ----------
    ac : ndarray, shape (n, n)
    bc : ndarray, shape (n, m)
    dt : float

    Returns
    -------
    A : ndarray, shape (n, n)
    B : ndarray, shape (n, m)
    """
    n, m = bc.shape
    big = np.zeros((n + m, n + m))
    big[:n, :n] = ac
    big[:n, n:] = bc
    e = expm(big * dt)
    return e[:n, :n], e[:n, n:]


def linearize(params: VehicleParams, u0: float = 2.0, dt: float = 0.01) -> LinearModel:
    """Trim, linearize and discretize the vehicle (eqs. 2.2-2.3).

    Parameters
    ----------
    params : VehicleParams
    u0 : float
        Cruise speed (m/s). Default 2 m/s as in the thesis (REMUS 100 top speed ~2.5 m/s).
    dt : float
        Sampling time (s), 0.01 in the thesis.

    Returns
    -------
    LinearModel
    """
    trim = trim_cruise(params, u0)
    ac, bc = continuous_jacobians(params, trim)
    a, b = zoh(ac, bc, dt)
    return LinearModel(A=a, B=b, Ac=ac, Bc=bc, dt=dt, trim=trim)
