r"""The dynamic trust model of the thesis (section 4.2.2, eqs. 4.3-4.7).

Per robot :math:`i` and decision step :math:`k`:

.. math::

    T_i(k) = A T_i(k-1) + B_1 P_{R_i}(k) - B_2 P_{R_i}(k-1) + C_1 P_H(k) - C_2 P_H(k-1)
             + D_1 F_i(k) - D_2 F_i(k-1)                                        \quad (4.3)

    P_{R_i}(k) = C_O N_{O_i}(k) + C_G N_{G_i}(k)                                \quad (4.4)

    \gamma(k) = \gamma(k-1) + \frac{\sum_i m_i(k) - \gamma(k-1)}{\tau}          \quad (4.5)

    P_H(k) = 1 - \gamma(k)^{S_{o_i}(k) + 1} \text{ if } m_i(k) = 1,
             \quad 1 - \gamma(k) \text{ otherwise}                              \quad (4.6)

    F_i(k) = C_H N_{H_i}(k)                                                     \quad (4.7)

with :math:`N_O`, :math:`N_G` the obstacles detected and goals reached by robot :math:`i`
so far, :math:`m_i` whether the operator works with robot :math:`i`, :math:`S_{o_i}` the
obstacles within its sensing range, and :math:`N_H` its faults so far. Trust is kept in
[0, 1] (a clipping the thesis leaves implicit).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from hri_formal.scenario.model import TrustParams

__all__ = ["utilization", "human_performance", "robot_performance", "TrustState", "TrustModel"]


def utilization(previous: float, collaborating: int, tau: float) -> float:
    """Return :math:`\\gamma(k)` of eq. 4.5, kept in [0, 1].

    Parameters
    ----------
    previous : float
        :math:`\\gamma(k-1)`.
    collaborating : int
        :math:`\\sum_i m_i(k)`: robots the operator works with now (0 or 1).
    tau : float
        Sensitivity :math:`\\tau \\geq 1`.
    """
    value = previous + (collaborating - previous) / tau
    return min(1.0, max(0.0, value))


def human_performance(gamma: float, collaborating: bool, obstacles_in_range: int) -> float:
    """Return :math:`P_H(k)` of eq. 4.6.

    Examples
    --------
    >>> human_performance(0.5, True, 2)
    0.875
    >>> human_performance(0.5, False, 2)
    0.5
    """
    if collaborating:
        return 1.0 - gamma ** (obstacles_in_range + 1)
    return 1.0 - gamma


def robot_performance(params: TrustParams, obstacles_detected: int, goals_reached: int) -> float:
    """Return :math:`P_R(k)` of eq. 4.4."""
    return params.C_O * obstacles_detected + params.C_G * goals_reached


@dataclass
class TrustState:
    """One robot's trust and the previous values eq. 4.3 needs."""

    trust: float
    p_robot: float = 0.0
    p_human: float = 1.0
    fault: float = 0.0


@dataclass
class TrustModel:
    """Trust in every robot, updated once per decision step.

    Parameters
    ----------
    params : TrustParams
    initial : mapping of robot id to float
        Trust at step 0.
    """

    params: TrustParams
    initial: Mapping[str, float]
    states: dict[str, TrustState] = field(init=False)

    def __post_init__(self) -> None:
        self.states = {rid: TrustState(float(t)) for rid, t in self.initial.items()}

    def trust(self, robot: str) -> float:
        """Return the current trust in ``robot``."""
        return self.states[robot].trust

    def update(
        self,
        robot: str,
        obstacles_detected: int,
        goals_reached: int,
        p_human: float,
        faults: int,
    ) -> float:
        """Advance ``robot``'s trust one step (eq. 4.3) and return it.

        Parameters
        ----------
        robot : str
        obstacles_detected, goals_reached : int
            :math:`N_O(k)`, :math:`N_G(k)`: totals so far.
        p_human : float
            :math:`P_H(k)` (eq. 4.6).
        faults : int
            :math:`N_H(k)`: faults so far.
        """
        p = self.params
        s = self.states[robot]
        pr = robot_performance(p, obstacles_detected, goals_reached)
        f = p.C_H * faults
        value = (
            p.A * s.trust
            + p.B1 * pr
            - p.B2 * s.p_robot
            + p.C1 * p_human
            - p.C2 * s.p_human
            + p.D1 * f
            - p.D2 * s.fault
        )
        s.trust = min(1.0, max(0.0, value))
        s.p_robot, s.p_human, s.fault = pr, p_human, f
        return s.trust
