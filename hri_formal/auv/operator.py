"""Models of the controllers in the loop: the autopilot and the human operator.

Measurement model: velocities are those **through the water** (what a Doppler log in water
track, or the vehicle's own model, gives; the state of the nonlinear model), so a current
does not appear as a jump in the measured sway velocity. The current acts through the
kinematics only: it moves the vehicle across the path (:mod:`hri_formal.auv.guidance`).

Autopilot (autonomous mode): the still-water LQR on the path-following error
:math:`X_e = [X'^T, e]^T` (the thesis's 8 states with the heading error taken against the
segment's direction, plus the cross-track error :math:`e`). It has no integral action and
no knowledge of the current, so in a cross current it settles at a standing offset from the
line, :math:`e_\\infty \\approx (K_\\psi / K_e)\\, c_\\perp / u_0` (about 8 m for 0.3 m/s
with the default weights): it cannot hold the line.

Human model (manual mode, thesis section 2.3.2): an LQR with the manual weights
:math:`Q_1, R_1` on :math:`[X_e^T, \\hat d]^T`, i.e. the operator also sees the drift
:math:`\\hat d` (the current across the path, from the drift observer) and compensates it
by crabbing into the current. Human limits, seeded and optional: the operator acts on
what they perceived ``reaction_time_s`` earlier, and perceives the heading and cross-track
errors with Gaussian noise (held for ``noise_hold_s`` so it is a slowly varying
misjudgement rather than white noise at 100 Hz).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from hri_formal.auv.linearize import Trim
from hri_formal.errors import ScenarioError

__all__ = [
    "wrap_angle",
    "los_heading",
    "error_state",
    "AutonomousPilot",
    "HumanOperator",
    "HumanLimits",
]


def wrap_angle(a: float) -> float:
    """Wrap an angle to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def los_heading(state: np.ndarray, target: np.ndarray) -> float:
    """Line-of-sight heading from the vehicle to ``target`` (eq. 2.4, NED: atan2(dy, dx))."""
    return math.atan2(float(target[1] - state[1]), float(target[0] - state[0]))


def error_state(trim: Trim, state: np.ndarray, z_goal: float, psi_goal: float) -> np.ndarray:
    """Shifted error state :math:`X'` of eqs. 2.4-2.7, velocities through the water.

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

    Returns
    -------
    ndarray, shape (8,)
    """
    return np.array(
        [
            float(state[2]) - z_goal,
            float(state[4]) - trim.theta0,
            wrap_angle(float(state[5]) - psi_goal),
            float(state[6]) - trim.u0,
            float(state[7]),
            float(state[8]) - trim.w0,
            float(state[10]),
            float(state[11]),
        ]
    )


def path_error(
    trim: Trim, state: np.ndarray, z_goal: float, psi_path: float, cross: float
) -> np.ndarray:
    """Path-following error :math:`X_e = [X'^T, e]^T` (shape (9,))."""
    out = np.empty(9)
    out[:8] = error_state(trim, state, z_goal, psi_path)
    out[8] = cross
    return out


@dataclass(frozen=True)
class AutonomousPilot:
    """Still-water LQR autopilot on the path-following error (module docstring).

    Attributes
    ----------
    K : ndarray, shape (3, 9)
        LQR gain, :math:`U = U_0 - K X_e`.
    trim : Trim
    """

    K: np.ndarray
    trim: Trim

    def command(self, x_e: np.ndarray) -> np.ndarray:
        """Absolute input ``[alpha, beta, rpm]`` (shape (3,), before saturation)."""
        return self.trim.inputs - self.K @ x_e


@dataclass(frozen=True)
class HumanLimits:
    """Reaction time and perception noise of the human model (all zero: an ideal operator).

    Attributes
    ----------
    reaction_time_s : float
        Delay between perceiving the situation and acting on it (s), >= 0.
    heading_noise_deg : float
        Standard deviation of the perceived heading error (deg), >= 0.
    cross_track_noise_m : float
        Standard deviation of the perceived cross-track error (m), >= 0.
    noise_hold_s : float
        Each noise draw is held this long (s), > 0.
    seed : int
        Seed of the noise.
    """

    reaction_time_s: float = 0.0
    heading_noise_deg: float = 0.0
    cross_track_noise_m: float = 0.0
    noise_hold_s: float = 2.0
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("reaction_time_s", "heading_noise_deg", "cross_track_noise_m"):
            if getattr(self, name) < 0:
                raise ScenarioError(
                    f"must be >= 0, got {getattr(self, name)}", key=f"operator.{name}"
                )
        if not self.noise_hold_s > 0:
            raise ScenarioError(
                f"must be > 0, got {self.noise_hold_s}", key="operator.noise_hold_s"
            )


@dataclass
class HumanOperator:
    """Manual-mode operator: LQR with manual weights that sees and compensates the drift.

    Parameters
    ----------
    K : ndarray, shape (3, 10)
        Gain of the manual-weight LQR on :math:`[X_e, \\hat d]`.
    trim : Trim
    dt : float
        Sampling time (s).
    limits : HumanLimits
    compensate_current : bool
        If False the operator ignores the drift (its gain on :math:`\\hat d` is dropped).
    """

    K: np.ndarray
    trim: Trim
    dt: float
    limits: HumanLimits = field(default_factory=HumanLimits)
    compensate_current: bool = True

    def __post_init__(self) -> None:
        self._delay = int(round(self.limits.reaction_time_s / self.dt))
        self._buffer: deque[np.ndarray] = deque(maxlen=self._delay + 1)
        self._rng = np.random.default_rng(self.limits.seed)
        self._hold = max(1, int(round(self.limits.noise_hold_s / self.dt)))
        self._count = 0
        self._noise = np.zeros(2)
        self._gain = self.K.copy()
        if not self.compensate_current:
            self._gain[:, 9] = 0.0

    def perceive(self, obs: np.ndarray) -> None:
        """Record this sample's observation :math:`[X_e, \\hat d]` (shape (10,)).

        Call once per sample, whether or not the operator is in control: a person watching
        the vehicle keeps perceiving it.
        """
        lim = self.limits
        if lim.heading_noise_deg > 0 or lim.cross_track_noise_m > 0:
            if self._count % self._hold == 0:
                self._noise = self._rng.standard_normal(2) * (
                    math.radians(lim.heading_noise_deg),
                    lim.cross_track_noise_m,
                )
            self._count += 1
            obs = obs.copy()
            obs[2] += self._noise[0]
            obs[8] += self._noise[1]
        self._buffer.append(obs)

    def command(self) -> np.ndarray:
        """Absolute input ``[alpha, beta, rpm]`` (before saturation) from the delayed percept.

        Until the first ``reaction_time_s`` have been perceived, the oldest percept is used.
        """
        if not self._buffer:
            raise ScenarioError("the operator has perceived nothing yet")
        return self.trim.inputs - self._gain @ self._buffer[0]
