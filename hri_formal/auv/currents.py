"""Water-current fields (inertial NED frame, m/s).

A current field is any callable ``current(x, y, z) -> (cx, cy, cz)``. It enters the
kinematics of :func:`hri_formal.auv.vehicle.vehicle_derivative`: the vehicle's velocity
over ground is its velocity through the water plus the current.
"""

from __future__ import annotations

import math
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

    With ``edge > 0`` the current is ramped in smoothly across each edge instead of
    jumping: its strength is :math:`\\tfrac12 (1 + \\cos(\\pi s))` of the full value with
    :math:`s` running from 0 to 1 over the ``edge`` metres centred on the band's edge
    (``d = |x - x_c| - w/2`` from ``-edge/2`` to ``+edge/2``), so half the strength at the
    nominal edge and the same total transport as the sharp band.

    Attributes
    ----------
    center_x : float
        Band centre :math:`x_c` (m).
    width : float
        Band width :math:`w` (m), > 0.
    velocity : tuple of float, shape (3,)
        Current inside the band (m/s).
    edge : float
        Width of the smooth transition at each edge (m), 0 for a sharp edge; at most
        the band width.
    """

    center_x: float = 0.0
    width: float = 200.0
    velocity: tuple[float, float, float] = (0.0, 0.3, 0.0)
    edge: float = 0.0

    def __post_init__(self) -> None:
        if not self.width > 0:
            raise ScenarioError(f"band width must be > 0, got {self.width}", key="current.width_m")
        if not 0.0 <= self.edge <= self.width:
            raise ScenarioError(
                f"edge must be in [0, width = {self.width}], got {self.edge}",
                key="current.edge_m",
            )

    def strength(self, x: float) -> float:
        """Fraction of the full current at ``x`` (1 inside, 0 outside, smooth on the edge)."""
        d = abs(x - self.center_x) - 0.5 * self.width
        if self.edge <= 0.0:
            return 1.0 if d <= 0.0 else 0.0
        h = 0.5 * self.edge
        if d <= -h:
            return 1.0
        if d >= h:
            return 0.0
        return 0.5 * (1.0 + math.cos(math.pi * (d + h) / self.edge))

    def __call__(self, x: float, y: float, z: float) -> tuple[float, float, float]:
        """Return the current at ``(x, y, z)``."""
        f = self.strength(x)
        if f == 1.0:
            return self.velocity
        if f == 0.0:
            return (0.0, 0.0, 0.0)
        vx, vy, vz = self.velocity
        return (f * vx, f * vy, f * vz)

    def contains(self, x: float) -> bool:
        """Whether ``x`` lies within the band's nominal edges."""
        return abs(x - self.center_x) <= 0.5 * self.width
