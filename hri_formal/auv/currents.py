"""Water-current fields (inertial NED frame, m/s).

A current field is any callable ``current(x, y, z) -> (cx, cy, cz)``. It enters the
kinematics of :func:`hri_formal.auv.vehicle.vehicle_derivative`: the vehicle's velocity
over ground is its velocity through the water plus the current.
"""

from __future__ import annotations

from dataclasses import dataclass

from hri_formal.errors import ScenarioError

__all__ = ["NoCurrent", "UniformCurrent", "BandCurrent"]


@dataclass(frozen=True)
class NoCurrent:
    """Still water."""

    def __call__(self, x: float, y: float, z: float) -> tuple[float, float, float]:
        """Return ``(0, 0, 0)``."""
        return (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class UniformCurrent:
    """The same current everywhere.

    Attributes
    ----------
    velocity : tuple of float, shape (3,)
        ``(cx, cy, cz)`` in m/s.
    """

    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __call__(self, x: float, y: float, z: float) -> tuple[float, float, float]:
        """Return the constant velocity."""
        return self.velocity


@dataclass(frozen=True)
class BandCurrent:
    """A current inside the band :math:`|x - x_c| \\le w/2`, still water outside.

    This is the cross current of section 2.4: a band across the route, with the current
    along +y (``velocity = (0, 0.3, 0)``) when the route crosses it along x.

    Attributes
    ----------
    center_x : float
        Band centre :math:`x_c` (m).
    width : float
        Band width :math:`w` (m), > 0.
    velocity : tuple of float, shape (3,)
        Current inside the band (m/s).
    """

    center_x: float = 0.0
    width: float = 200.0
    velocity: tuple[float, float, float] = (0.0, 0.3, 0.0)

    def __post_init__(self) -> None:
        if not self.width > 0:
            raise ScenarioError(f"band width must be > 0, got {self.width}", key="current.width_m")

    def __call__(self, x: float, y: float, z: float) -> tuple[float, float, float]:
        """Return the current at ``(x, y, z)``."""
        if abs(x - self.center_x) <= 0.5 * self.width:
            return self.velocity
        return (0.0, 0.0, 0.0)

    def contains(self, x: float) -> bool:
        """Whether the band covers ``x``."""
        return abs(x - self.center_x) <= 0.5 * self.width
