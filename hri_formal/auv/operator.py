"""Models of the controllers in the loop: autonomy, the human operator, and measurement.

Measurement model (a modelling choice, documented because it is what makes the cross
current "beyond the design" of the autonomy): the autopilot's velocity feedback is the
velocity **over ground** expressed in the body frame, as a DVL in bottom lock provides.
In the still water the linear model was designed for, this equals the velocity through
the water; in a current it does not, and the autopilot reads the drift as sideslip.

Human model (manual mode, thesis section 2.3.2): an LQR with the manual weights
:math:`Q_1, R_1` acting on the same 8-state error, except that the operator *sees the
current* and compensates it:

- velocities are taken relative to the water (the operator perceives the drift separately);
- the heading goal is the crab angle that makes the velocity over ground point at the
  waypoint. With line-of-sight unit vector :math:`l`, its normal :math:`n`, cruise speed
  :math:`U` and current :math:`c = c_\\parallel l + c_\\perp n`, the commanded heading is
  along :math:`h = -\\tfrac{c_\\perp}{U} n + \\sqrt{1 - (c_\\perp/U)^2}\\, l`
  (straight against the current if :math:`|c_\\perp| \\ge U`).

The operator is deterministic (no noise, no reaction delay): the comparison between modes
is then about the control law, not about a particular random draw.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from hri_formal.auv.linearize import Trim

__all__ = [
    "wrap_angle",
    "los_heading",
    "crab_heading",
    "error_state",
    "AutonomousPilot",
    "HumanOperator",
]

CurrentFn = Callable[[float, float, float], tuple[float, float, float]]


def wrap_angle(a: float) -> float:
    """Wrap an angle to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def los_heading(state: np.ndarray, target: np.ndarray) -> float:
    """Line-of-sight heading from the vehicle to ``target`` (eq. 2.4, NED: atan2(dy, dx))."""
    return math.atan2(float(target[1] - state[1]), float(target[0] - state[0]))


def crab_heading(
    state: np.ndarray, target: np.ndarray, current: tuple[float, float, float], speed: float
) -> float:
    """Heading whose velocity over ground points at ``target`` in a uniform current.

    Parameters
    ----------
    state : ndarray, shape (12,)
    target : ndarray, shape (3,)
    current : tuple of float
        Current at the vehicle (NED, m/s).
    speed : float
        Speed through the water assumed by the operator (m/s).

    Returns
    -------
    float
        Heading (rad).
    """
    dx, dy = float(target[0] - state[0]), float(target[1] - state[1])
    d = math.hypot(dx, dy)
    if d < 1e-9:
        return float(state[5])
    lx, ly = dx / d, dy / d
    nx, ny = -ly, lx
    c_perp = current[0] * nx + current[1] * ny
    ratio = -c_perp / max(speed, 1e-6)
    if abs(ratio) >= 1.0:
        hx, hy = math.copysign(1.0, ratio) * nx, math.copysign(1.0, ratio) * ny
    else:
        along = math.sqrt(1.0 - ratio * ratio)
        hx, hy = ratio * nx + along * lx, ratio * ny + along * ly
    return math.atan2(hy, hx)


def error_state(
    trim: Trim,
    state: np.ndarray,
    z_goal: float,
    psi_goal: float,
    current: tuple[float, float, float] = (0.0, 0.0, 0.0),
    over_ground: bool = True,
) -> np.ndarray:
    """Shifted error state :math:`X'` of eqs. 2.4-2.7.

    .. math::

        X' = [z - z_{goal}, \\theta - \\theta_0, \\psi - \\psi_{goal}, u - u_0, v, w - w_0,
              q, r]^T

    Parameters
    ----------
    trim : Trim
    state : ndarray, shape (12,)
        True state (velocities through the water).
    z_goal, psi_goal : float
        Goal depth (m) and heading (rad).
    current : tuple of float
        Current at the vehicle (NED).
    over_ground : bool
        Use velocities over ground (DVL bottom lock) instead of through the water.

    Returns
    -------
    ndarray, shape (8,)
    """
    phi, th, psi = float(state[3]), float(state[4]), float(state[5])
    u, v, w = float(state[6]), float(state[7]), float(state[8])
    if over_ground and (current[0] or current[1] or current[2]):
        cph, sph = math.cos(phi), math.sin(phi)
        cth, sth = math.cos(th), math.sin(th)
        cps, sps = math.cos(psi), math.sin(psi)
        cx, cy, cz = current
        # R^T c with R the ZYX body-to-NED rotation
        u += cps * cth * cx + sps * cth * cy - sth * cz
        v += (
            (cps * sth * sph - sps * cph) * cx + (cps * cph + sph * sth * sps) * cy + cth * sph * cz
        )
        w += (
            (sps * sph + cps * cph * sth) * cx + (sth * sps * cph - cps * sph) * cy + cth * cph * cz
        )
    return np.array(
        [
            float(state[2]) - z_goal,
            th - trim.theta0,
            wrap_angle(psi - psi_goal),
            u - trim.u0,
            v,
            w - trim.w0,
            float(state[10]),
            float(state[11]),
        ]
    )


def _line_of_sight_error(
    trim: Trim, state: np.ndarray, target: np.ndarray, current: tuple[float, float, float]
) -> np.ndarray:
    """Return the still-water error: line-of-sight heading, velocities over ground."""
    return error_state(
        trim, state, float(target[2]), los_heading(state, target), current, over_ground=True
    )


@dataclass(frozen=True)
class AutonomousPilot:
    """Still-water LQR autopilot: pure line-of-sight heading, velocities over ground.

    Attributes
    ----------
    K : ndarray, shape (3, 8)
        LQR gain (:math:`U = -K X'`).
    trim : Trim
    """

    K: np.ndarray
    trim: Trim

    def error(
        self, state: np.ndarray, target: np.ndarray, current: tuple[float, float, float]
    ) -> np.ndarray:
        """Error state as the autopilot sees it (shape (8,))."""
        return _line_of_sight_error(self.trim, state, target, current)

    def command(
        self, state: np.ndarray, target: np.ndarray, current: tuple[float, float, float]
    ) -> np.ndarray:
        """Absolute input ``[alpha, beta, rpm]`` (shape (3,), before saturation)."""
        return self.trim.inputs - self.K @ self.error(state, target, current)


@dataclass(frozen=True)
class HumanOperator:
    """Manual-mode operator: LQR with manual weights that compensates the current.

    Attributes
    ----------
    K : ndarray, shape (3, 8)
        Gain of the manual-weight LQR (:math:`Q_1, R_1`).
    trim : Trim
    compensate_current : bool
        If False the operator behaves like the autopilot with manual weights.
    """

    K: np.ndarray
    trim: Trim
    compensate_current: bool = True

    def error(
        self, state: np.ndarray, target: np.ndarray, current: tuple[float, float, float]
    ) -> np.ndarray:
        """Error state as the operator sees it (shape (8,))."""
        if self.compensate_current:
            psi_g = crab_heading(state, target, current, self.trim.u0)
            return error_state(
                self.trim, state, float(target[2]), psi_g, current, over_ground=False
            )
        return _line_of_sight_error(self.trim, state, target, current)

    def command(
        self, state: np.ndarray, target: np.ndarray, current: tuple[float, float, float]
    ) -> np.ndarray:
        """Absolute input ``[alpha, beta, rpm]`` (shape (3,), before saturation)."""
        return self.trim.inputs - self.K @ self.error(state, target, current)
