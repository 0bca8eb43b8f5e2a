"""Controller design and waypoint-following missions on the nonlinear model.

:func:`design_controllers` linearizes the vehicle, computes the autonomous and manual LQR
gains and (optionally) the switched Riccati set of the collaborative controller;
:func:`simulate_mission` drives the nonlinear model (RK4, dt = 0.01 s) through waypoints
in one of three modes:

``auto``
    the still-water LQR autopilot only (:class:`~hri_formal.auv.operator.AutonomousPilot`);
``manual``
    the human model only (:class:`~hri_formal.auv.operator.HumanOperator`), operator
    engaged all the time;
``collaborative``
    Algorithm 1: every sample the switched LQR evaluates eq. 2.13 (with the anti-chattering
    term of eq. 2.15) on :math:`Z = [X', \\gamma, 1]`; in mode 1 the operator's input is
    applied, in mode 2 the input of eq. 2.14.

Collaborative problem (section 2.3.3): :math:`Z = [X'^T, \\gamma, 1]^T`,

.. math::

    A_\\sigma = \\begin{bmatrix} A & 0 \\\\ 0 & G_\\sigma \\end{bmatrix},\\quad
    B_\\sigma = \\begin{bmatrix} B \\\\ 0 \\end{bmatrix},\\quad
    Q_\\sigma = \\begin{bmatrix} Q_X & 0 \\\\ 0 & W_\\sigma \\end{bmatrix},

with :math:`G_\\sigma` the utilization matrix of eq. 2.9, :math:`W_1 =
\\operatorname{diag}(q_\\gamma, q_e)` (the manual mode pays :math:`q_\\gamma\\gamma^2 + q_e`
per sample: a cost that grows with the operator's utilization plus a cost of engaging
the operator at all) and :math:`W_2 = 0`. :math:`q_\\gamma` and :math:`q_e` are not given
in the thesis; they are scenario parameters.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from scipy.linalg import block_diag

from hri_formal.auv.currents import NoCurrent
from hri_formal.auv.linearize import LinearModel, linearize
from hri_formal.auv.lqr import LQRResult, dlqr
from hri_formal.auv.operator import AutonomousPilot, HumanOperator
from hri_formal.auv.slqr import (
    RedundancyTester,
    SRSResult,
    SwitchedLQRProblem,
    SwitchedPolicy,
    switched_riccati_sets,
)
from hri_formal.auv.vehicle import VehicleParams, rk4_step, saturate
from hri_formal.auv.workload import utilization_matrix, utilization_step
from hri_formal.errors import ScenarioError

__all__ = [
    "ControlConfig",
    "ControlDesign",
    "MissionResult",
    "Mode",
    "design_controllers",
    "collaborative_problem",
    "initial_state",
    "simulate_mission",
]

Mode = Literal["auto", "manual", "collaborative"]
CurrentFn = Callable[[float, float, float], tuple[float, float, float]]


@dataclass(frozen=True)
class ControlConfig:
    """Weights and parameters of the controllers (defaults: thesis chapter 2).

    Attributes
    ----------
    u0 : float
        Cruise speed of the linearization (m/s).
    dt : float
        Sampling time (s).
    q_auto, r_auto : tuple of float
        Diagonals of Q (8) and R (3) of the autonomous LQR.
    q_manual, r_manual : tuple of float
        Diagonals of :math:`Q_1` and :math:`R_1` (manual mode / human model).
    tau_s : float
        Operator sensitivity :math:`\\tau_\\gamma` (s).
    gamma_weight, engagement_weight : float
        :math:`q_\\gamma` and :math:`q_e` of the manual-mode cost (per sample).
    epsilon : float
        Redundancy tolerance of the pruning.
    hold_steps : int
        Mode hold of the offline recursion (samples), see
        :func:`~hri_formal.auv.slqr.switched_riccati_sets`.
    q_xi, t_xi_s : float
        Anti-chattering gain :math:`Q_\\xi` and time :math:`T_\\xi` (s) of eq. 2.15.
    max_riccati_steps : int
        Bound on the offline recursion.
    """

    u0: float = 2.0
    dt: float = 0.01
    q_auto: tuple[float, ...] = (10, 0, 10, 1, 1, 1, 1, 1)
    r_auto: tuple[float, ...] = (1000, 500, 1)
    q_manual: tuple[float, ...] = (10, 0, 10, 1, 1, 1, 1, 1)
    r_manual: tuple[float, ...] = (1250, 100, 10)
    tau_s: float = 500.0
    gamma_weight: float = 100.0
    engagement_weight: float = 1.0
    epsilon: float = 0.1
    hold_steps: int = 100
    q_xi: float = 200.0
    t_xi_s: float = 10.0
    max_riccati_steps: int = 3000

    def __post_init__(self) -> None:
        if len(self.q_auto) != 8 or len(self.q_manual) != 8:
            raise ScenarioError("Q diagonals need 8 entries", key="control.q_auto")
        if len(self.r_auto) != 3 or len(self.r_manual) != 3:
            raise ScenarioError("R diagonals need 3 entries", key="control.r_auto")
        if min(self.r_auto) <= 0 or min(self.r_manual) <= 0:
            raise ScenarioError("R entries must be > 0", key="control.r_auto")
        if min(self.q_auto) < 0 or min(self.q_manual) < 0:
            raise ScenarioError("Q entries must be >= 0", key="control.q_auto")
        if not 0 < self.dt <= 0.1:
            raise ScenarioError(f"dt must be in (0, 0.1], got {self.dt}", key="control.dt")


@dataclass(frozen=True)
class ControlDesign:
    """Everything the controllers need online (picklable, shipped to Dask workers).

    Attributes
    ----------
    params : VehicleParams
    config : ControlConfig
    model : LinearModel
    auto : LQRResult
        Autonomous LQR (Q, R).
    manual : LQRResult
        Manual-weight LQR (:math:`Q_1, R_1`) used by the human model.
    srs : SRSResult or None
        Switched Riccati set of the collaborative controller.
    """

    params: VehicleParams
    config: ControlConfig
    model: LinearModel
    auto: LQRResult
    manual: LQRResult
    srs: SRSResult | None = None


def collaborative_problem(model: LinearModel, cfg: ControlConfig) -> SwitchedLQRProblem:
    """Build the switched LQR problem on :math:`Z = [X', \\gamma, 1]` (module docstring)."""
    a1 = block_diag(model.A, utilization_matrix(True, cfg.dt, cfg.tau_s))
    a2 = block_diag(model.A, utilization_matrix(False, cfg.dt, cfg.tau_s))
    b = np.vstack([model.B, np.zeros((2, 3))])
    q1 = block_diag(np.diag(cfg.q_manual), np.diag([cfg.gamma_weight, cfg.engagement_weight]))
    q2 = block_diag(np.diag(cfg.q_auto), np.zeros((2, 2)))
    return SwitchedLQRProblem(
        A=(a1, a2), B=(b, b), Q=(q1, q2), R=(np.diag(cfg.r_manual), np.diag(cfg.r_auto)), Qf=q2
    )


def design_controllers(
    params: VehicleParams,
    cfg: ControlConfig | None = None,
    with_slqr: bool = True,
    tester: RedundancyTester | None = None,
) -> ControlDesign:
    """Linearize, design both LQRs and (optionally) the switched Riccati set.

    Parameters
    ----------
    params : VehicleParams
    cfg : ControlConfig, optional
    with_slqr : bool
        Compute the switched Riccati set (needed for ``collaborative``).
    tester : RedundancyTester, optional
        Re-use compiled SDPs.

    Returns
    -------
    ControlDesign
    """
    cfg = cfg or ControlConfig()
    model = linearize(params, cfg.u0, cfg.dt)
    auto = dlqr(model.A, model.B, np.diag(cfg.q_auto), np.diag(cfg.r_auto))
    manual = dlqr(model.A, model.B, np.diag(cfg.q_manual), np.diag(cfg.r_manual))
    srs = None
    if with_slqr:
        srs = switched_riccati_sets(
            collaborative_problem(model, cfg),
            epsilon=cfg.epsilon,
            max_steps=cfg.max_riccati_steps,
            hold_steps=cfg.hold_steps,
            tester=tester,
        )
    return ControlDesign(params=params, config=cfg, model=model, auto=auto, manual=manual, srs=srs)


@dataclass(frozen=True)
class MissionResult:
    """Record of one mission (sampled every ``record_every`` steps).

    Attributes
    ----------
    mode_name : str
        ``auto``, ``manual`` or ``collaborative``.
    t : ndarray, shape (N,)
        Times (s).
    states : ndarray, shape (N, 12)
    inputs : ndarray, shape (N, 3)
        Saturated inputs applied.
    mode : ndarray of int, shape (N,)
        1 manual (operator engaged), 2 autonomous.
    gamma : ndarray, shape (N,)
        Utilization ratio.
    waypoints : ndarray, shape (W, 3)
    reached_time_s : tuple of float
        Time each reached waypoint was reached (only the reached ones, in order).
    closest_m : tuple of float
        Closest 3-D approach to each waypoint over the run (W entries).
    finished : bool
        All waypoints reached before the time limit.
    mission_time_s : float
        Time of the last reached waypoint if finished, else the time limit.
    operator_time_s : float
        Time with the operator engaged.
    max_utilization, final_utilization : float
    riccati_set_sizes : tuple of int
        Pruned set sizes of the offline recursion (empty unless collaborative).
    wall_time_s : float
        Wall time of the simulation.
    """

    mode_name: str
    t: np.ndarray
    states: np.ndarray
    inputs: np.ndarray
    mode: np.ndarray
    gamma: np.ndarray
    waypoints: np.ndarray
    reached_time_s: tuple[float, ...]
    closest_m: tuple[float, ...]
    finished: bool
    mission_time_s: float
    operator_time_s: float
    max_utilization: float
    final_utilization: float
    riccati_set_sizes: tuple[int, ...] = field(default=())
    wall_time_s: float = 0.0

    @property
    def waypoints_reached(self) -> int:
        """Number of waypoints reached."""
        return len(self.reached_time_s)

    @property
    def deviation_m(self) -> list[float | None]:
        """Per-waypoint deviation (closest approach, Table 2.1); None if not reached."""
        return [
            (round(d, 3) if i < self.waypoints_reached else None)
            for i, d in enumerate(self.closest_m)
        ]

    def metrics(self) -> dict[str, object]:
        """JSON-ready summary (the ``metrics.json`` of the CLI)."""
        return {
            "mode": self.mode_name,
            "waypoints_total": int(len(self.waypoints)),
            "waypoints_reached": self.waypoints_reached,
            "finished": self.finished,
            "deviation_m": self.deviation_m,
            "closest_approach_m": [
                round(d, 3) if math.isfinite(d) else None for d in self.closest_m
            ],
            "final_position_m": [round(float(v), 2) for v in self.states[-1, :3]],
            "next_waypoint_distance_m": (
                None
                if self.finished
                else round(
                    float(
                        np.linalg.norm(self.states[-1, :3] - self.waypoints[self.waypoints_reached])
                    ),
                    2,
                )
            ),
            "mission_time_s": round(self.mission_time_s, 2),
            "operator_time_s": round(self.operator_time_s, 2),
            "operator_share": round(self.operator_time_s / max(self.mission_time_s, 1e-9), 4),
            "max_utilization": round(self.max_utilization, 4),
            "final_utilization": round(self.final_utilization, 4),
            "riccati_set_sizes": list(self.riccati_set_sizes),
            "wall_time_s": round(self.wall_time_s, 2),
        }


def initial_state(x: float, y: float, z: float, psi: float, u: float = 0.0) -> np.ndarray:
    """Full 12-state vector at rest (or at forward speed ``u``) with given pose."""
    s = np.zeros(12)
    s[0], s[1], s[2], s[5], s[6] = x, y, z, psi, u
    return s


def simulate_mission(
    design: ControlDesign,
    waypoints: np.ndarray,
    start: np.ndarray,
    mode: Mode = "auto",
    current: CurrentFn | None = None,
    max_time_s: float = 1000.0,
    radius_m: float = 5.0,
    record_every: int = 10,
    compensate_current: bool = True,
) -> MissionResult:
    """Drive the nonlinear model through ``waypoints``.

    The active waypoint's depth is the depth goal and its line-of-sight bearing the heading
    goal (eq. 2.4); a waypoint is reached within ``radius_m`` (3-D) and the next becomes
    active. The run stops when all are reached or at ``max_time_s``.

    Parameters
    ----------
    design : ControlDesign
    waypoints : ndarray, shape (W, 3)
    start : ndarray, shape (12,)
    mode : {"auto", "manual", "collaborative"}
    current : callable, optional
        Current field; still water by default.
    max_time_s : float
    radius_m : float
    record_every : int
        Record one sample every this many steps.
    compensate_current : bool
        Whether the human model compensates the current.

    Returns
    -------
    MissionResult

    Raises
    ------
    ScenarioError
        For an unknown mode, an empty route or a collaborative run without a Riccati set.
    """
    if mode not in ("auto", "manual", "collaborative"):
        raise ScenarioError(f"unknown mode {mode!r}", key="mode")
    wps = np.asarray(waypoints, dtype=float)
    if wps.ndim != 2 or wps.shape[1] != 3 or len(wps) == 0:
        raise ScenarioError("waypoints must be a non-empty list of [x, y, z]", key="waypoints")
    if mode == "collaborative" and design.srs is None:
        raise ScenarioError("collaborative mode needs a design with the switched Riccati set")
    t_wall = time.perf_counter()
    cfg = design.config
    dt = cfg.dt
    params: VehicleParams = design.params
    trim = design.model.trim
    cur = current or NoCurrent()
    pilot = AutonomousPilot(K=design.auto.K, trim=trim)
    human = HumanOperator(K=design.manual.K, trim=trim, compensate_current=compensate_current)
    policy = (
        SwitchedPolicy(design.srs.final, q_xi=cfg.q_xi, t_xi=cfg.t_xi_s, mode=2)
        if mode == "collaborative" and design.srs is not None
        else None
    )
    n_steps = int(round(max_time_s / dt))
    n_rec = n_steps // record_every + 2
    rec_t = np.empty(n_rec)
    rec_s = np.empty((n_rec, 12))
    rec_u = np.empty((n_rec, 3))
    rec_m = np.empty(n_rec, dtype=int)
    rec_g = np.empty(n_rec)
    closest = np.full(len(wps), np.inf)
    reached: list[float] = []
    state = np.asarray(start, dtype=float).copy()
    gamma = 0.0
    max_gamma = 0.0
    op_steps = 0
    k_wp = 0
    j = 0
    z = np.empty(10)
    z[9] = 1.0
    sigma = 1 if mode == "manual" else 2
    step = 0
    for step in range(n_steps + 1):
        x, y, zz = float(state[0]), float(state[1]), float(state[2])
        dists = np.sqrt((wps[:, 0] - x) ** 2 + (wps[:, 1] - y) ** 2 + (wps[:, 2] - zz) ** 2)
        np.minimum(closest, dists, out=closest)
        while k_wp < len(wps) and dists[k_wp] <= radius_m:
            reached.append(step * dt)
            k_wp += 1
        if k_wp >= len(wps) or step == n_steps:
            break
        target = wps[k_wp]
        c = cur(x, y, zz)
        if mode == "auto":
            u_cmd = pilot.command(state, target, c)
            sigma = 2
        elif mode == "manual":
            u_cmd = human.command(state, target, c)
            sigma = 1
        else:
            assert policy is not None
            z[:8] = pilot.error(state, target, c)
            z[8] = gamma
            dec = policy.decide(z, dt)
            sigma = dec.mode
            u_cmd = human.command(state, target, c) if sigma == 1 else trim.inputs + dec.input
        u_sat = saturate(params, u_cmd)
        if step % record_every == 0:
            rec_t[j], rec_s[j], rec_u[j], rec_m[j], rec_g[j] = step * dt, state, u_sat, sigma, gamma
            j += 1
        engaged = sigma == 1
        op_steps += int(engaged)
        state = rk4_step(params, state, u_sat, dt, cur)
        if not np.all(np.isfinite(state)):
            break
        gamma = utilization_step(gamma, engaged, dt, cfg.tau_s)
        max_gamma = max(max_gamma, gamma)
    rec_t[j], rec_s[j], rec_u[j], rec_m[j], rec_g[j] = (
        step * dt,
        state,
        rec_u[max(j - 1, 0)],
        sigma,
        gamma,
    )
    j += 1
    finished = k_wp >= len(wps)
    return MissionResult(
        mode_name=mode,
        t=rec_t[:j].copy(),
        states=rec_s[:j].copy(),
        inputs=rec_u[:j].copy(),
        mode=rec_m[:j].copy(),
        gamma=rec_g[:j].copy(),
        waypoints=wps,
        reached_time_s=tuple(reached),
        closest_m=tuple(float(v) for v in closest),
        finished=finished,
        mission_time_s=reached[-1] if finished else step * dt,
        operator_time_s=op_steps * dt,
        max_utilization=max_gamma,
        final_utilization=gamma,
        riccati_set_sizes=design.srs.sizes if (mode == "collaborative" and design.srs) else (),
        wall_time_s=time.perf_counter() - t_wall,
    )
