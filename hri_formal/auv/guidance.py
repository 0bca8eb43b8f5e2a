"""Line following between waypoints: the path frame, waypoint progress and the drift observer.

The vehicle follows the straight line from the previous waypoint (the start position for
the first) to the active one. In the path frame of that segment, with direction
:math:`\\psi_p` and origin at the previous waypoint :math:`p_0`,

.. math::

    s = (p - p_0) \\cdot [\\cos\\psi_p, \\sin\\psi_p], \\qquad
    e = (p - p_0) \\cdot [-\\sin\\psi_p, \\cos\\psi_p]

are the along-track and cross-track positions (NED: :math:`e > 0` to starboard of the
path). Over ground the cross-track error moves as

.. math::

    \\dot e = u \\sin(\\psi - \\psi_p) + v \\cos(\\psi - \\psi_p) + c_\\perp
            \\approx u_0 \\Delta\\psi + \\Delta v + c_\\perp ,

with velocities through the water and :math:`c_\\perp` the current across the path: this is
the channel through which a cross current acts on the vehicle.

Waypoint progress: a waypoint is *reached* within the acceptance radius (5 m in the
thesis); a vehicle that passes the waypoint's normal plane (:math:`s` beyond the segment's
length) without reaching it has *missed* it and goes on to the next. (The thesis's
autopilot keeps trying and gets stuck circling; recording the miss keeps every mode's
deviation at every waypoint comparable.)

Drift observer: the navigation system knows the velocity over ground (Doppler log in bottom
lock) and through the water (water track, or the vehicle model); their difference is the
current. Its component across the path, low-pass filtered with time constant
:math:`T_o`, is the drift estimate :math:`\\hat d`:

.. math:: \\hat d_{k+1} = \\hat d_k + \\frac{\\Delta t}{T_o} (c_{\\perp,k} - \\hat d_k).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hri_formal.errors import ScenarioError

__all__ = ["PathPoint", "path_point", "cross_track_current", "DriftObserver", "RouteProgress"]


@dataclass(frozen=True)
class PathPoint:
    """The vehicle's position in the frame of one segment.

    Attributes
    ----------
    psi_path : float
        Direction of the segment (rad, NED).
    along : float
        Along-track position :math:`s` from the segment's start (m).
    cross : float
        Cross-track error :math:`e` (m, > 0 to starboard).
    length : float
        Segment length (m).
    """

    psi_path: float
    along: float
    cross: float
    length: float


def path_point(start: np.ndarray, end: np.ndarray, x: float, y: float) -> PathPoint:
    """Position ``(x, y)`` in the frame of the segment ``start`` -> ``end`` (horizontal).

    Parameters
    ----------
    start, end : ndarray, shape (>= 2,)
        Segment ends (x, y first).
    x, y : float

    Returns
    -------
    PathPoint
    """
    dx, dy = float(end[0] - start[0]), float(end[1] - start[1])
    length = math.hypot(dx, dy)
    psi = math.atan2(dy, dx) if length > 1e-9 else 0.0
    rx, ry = x - float(start[0]), y - float(start[1])
    c, s = math.cos(psi), math.sin(psi)
    return PathPoint(psi_path=psi, along=rx * c + ry * s, cross=-rx * s + ry * c, length=length)


def cross_track_current(current: tuple[float, float, float], psi_path: float) -> float:
    """Component of the current across the path (m/s, > 0 pushing to starboard)."""
    return -current[0] * math.sin(psi_path) + current[1] * math.cos(psi_path)


@dataclass
class DriftObserver:
    """First-order filter of the measured cross-path current (module docstring).

    Parameters
    ----------
    time_constant : float
        :math:`T_o` (s), > 0.
    estimate : float
        Current estimate :math:`\\hat d` (m/s).
    """

    time_constant: float = 5.0
    estimate: float = 0.0

    def __post_init__(self) -> None:
        if not self.time_constant > 0:
            raise ScenarioError(
                f"observer time constant must be > 0, got {self.time_constant}",
                key="control.observer_time_s",
            )

    def update(self, measured: float, dt: float) -> float:
        """Advance by ``dt`` with the measured cross-path current; return the new estimate."""
        a = min(1.0, dt / self.time_constant)
        self.estimate += a * (measured - self.estimate)
        return self.estimate


@dataclass
class RouteProgress:
    """Which waypoint is active, and which were reached or missed.

    Parameters
    ----------
    waypoints : ndarray, shape (W, 3)
    start : ndarray, shape (3,)
        Start position (the first segment begins here).
    radius : float
        Acceptance radius (m).
    """

    waypoints: np.ndarray
    start: np.ndarray
    radius: float = 5.0
    active: int = 0
    outcome: list[str | None] | None = None
    event_time: list[float | None] | None = None

    def __post_init__(self) -> None:
        n = len(self.waypoints)
        self.outcome = [None] * n
        self.event_time = [None] * n
        self._prev = np.asarray(self.start, dtype=float)[:3].copy()

    @property
    def done(self) -> bool:
        """Whether every waypoint has been reached or missed."""
        return self.active >= len(self.waypoints)

    @property
    def segment_start(self) -> np.ndarray:
        """Start of the active segment, shape (3,)."""
        return self._prev

    def update(self, pos: np.ndarray, t: float) -> PathPoint | None:
        """Advance past reached or missed waypoints; the path point of the active segment.

        Parameters
        ----------
        pos : ndarray, shape (>= 3,)
            Vehicle position.
        t : float
            Time (s), recorded with each outcome.

        Returns
        -------
        PathPoint or None
            None once the route is done.
        """
        assert self.outcome is not None and self.event_time is not None
        while not self.done:
            wp = self.waypoints[self.active]
            pp = path_point(self._prev, wp, float(pos[0]), float(pos[1]))
            dist = float(np.linalg.norm(np.asarray(pos[:3]) - wp))
            if dist <= self.radius:
                self.outcome[self.active] = "reached"
            elif pp.along > pp.length:
                self.outcome[self.active] = "missed"
            else:
                return pp
            self.event_time[self.active] = t
            self._prev = wp.copy()
            self.active += 1
        return None
