"""Controller design and waypoint-following missions on the nonlinear model.

:func:`design_controllers` linearizes the vehicle, designs the still-water autopilot and
the operator model (two LQRs) and, optionally, the switched Riccati set of the
collaborative controller; :func:`simulate_mission` drives the nonlinear model (RK4,
dt = 0.01 s) along the lines between waypoints (:mod:`hri_formal.auv.guidance`) in one of
three modes:

``auto``
    the still-water LQR autopilot only (:class:`~hri_formal.auv.operator.AutonomousPilot`);
``manual``
    the human model only (:class:`~hri_formal.auv.operator.HumanOperator`), operator
    engaged all the time;
``collaborative``
    Algorithm 1: every sample the switched LQR evaluates eq. 2.13 (with the anti-chattering
    term of eq. 2.15) on :math:`Z`; in mode 1 the operator's input is applied, in mode 2
    the autopilot's.

Collaborative problem: :math:`Z = [X'^T, e, \\hat d, \\gamma, 1]^T` (12 states): the
thesis's 8 error states (heading error against the segment's direction, velocities through
the water), the cross-track error :math:`e`, the drift estimate :math:`\\hat d` of the
observer, the utilization :math:`\\gamma` and the constant 1. The linear model extends
eq. 2.2 with the cross-track channel and a drift that persists with time constant
:math:`T_d`,

.. math::

    \\dot e = u_0 \\Delta\\psi + \\Delta v + d, \\qquad \\dot d = -d / T_d ,

discretized exactly with the vehicle (zero-order hold), and with :math:`G_\\sigma` of
eq. 2.9 on :math:`[\\gamma, 1]`. Costs: :math:`Q_\\sigma = \\operatorname{diag}(Q_X,
q_{ct}, 0, W_\\sigma)` with :math:`W_1 = \\operatorname{diag}(q_\\gamma, q_e)` (manual
pays :math:`q_\\gamma \\gamma^2 + q_e` per sample: a cost growing with utilization plus a
cost of engaging the operator) and :math:`W_2 = 0`.

Modes: mode 1 (manual) is optimized with :math:`R_1` (eq. 2.11; the operator sees the
drift); mode 2 (autonomous) is the autopilot as built, a *fixed* gain (still-water LQR on
:math:`[X', e]`, no drift term), so its cost-to-go is that of the actual autopilot,
including the standing offset it keeps in a current. (In the thesis both modes are
optimized; an optimized mode 2 would see the drift state and compensate it, i.e. credit the
autonomy with knowledge of the current that it does not have.)
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
from scipy.linalg import block_diag

from hri_formal.auv.currents import NoCurrent
from hri_formal.auv.guidance import DriftObserver, RouteProgress, cross_track_current
from hri_formal.auv.linearize import LinearModel, linearize, zoh
from hri_formal.auv.lqr import LQRResult, dlqr
from hri_formal.auv.operator import AutonomousPilot, HumanLimits, HumanOperator, path_error
from hri_formal.auv.slqr import (
    SCALINGS,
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
    "SwitchEvent",
    "Mode",
    "path_model",
    "design_controllers",
    "collaborative_problem",
    "compute_riccati",
    "riccati_cache",
    "initial_state",
    "simulate_mission",
]

Mode = Literal["auto", "manual", "collaborative"]
CurrentFn = Callable[[float, float, float], tuple[float, float, float]]


@dataclass(frozen=True)
class ControlConfig:
    """Weights and parameters of the controllers (defaults: thesis chapter 2 where given).

    Attributes
    ----------
    u0 : float
        Cruise speed of the linearization (m/s).
    dt : float
        Sampling time (s).
    q_auto, r_auto : tuple of float
        Diagonals of Q (8) and R (3) of the autonomous mode.
    q_manual, r_manual : tuple of float
        Diagonals of :math:`Q_1` and :math:`R_1` (manual mode / human model).
    cross_track_weight : float
        :math:`q_{ct}`, cost per sample of :math:`e^2` in both modes (and in the design of
        the operator model); not in the thesis.
    autopilot_cross_track_weight : float
        Cross-track weight the still-water autopilot was designed with.
    drift_persistence_s : float
        :math:`T_d` of the drift model (s).
    observer_time_s : float
        Time constant of the drift observer (s).
    tau_s : float
        Operator sensitivity :math:`\\tau_\\gamma` (s).
    gamma_weight, engagement_weight : float
        :math:`q_\\gamma` and :math:`q_e` of the manual-mode cost (per sample).
    epsilon : float
        Redundancy tolerance of the pruning.
    scaling : {"none", "diagonal"}
        Coordinates of the redundancy test (``"none"``: :math:`\\varepsilon\\lVert z
        \\rVert^2` as in the thesis).
    hold_steps : int
        Mode hold of the offline recursion (samples), see
        :func:`~hri_formal.auv.slqr.switched_riccati_sets`.
    q_xi, t_xi_s : float
        Anti-chattering gain :math:`Q_\\xi` and time :math:`T_\\xi` (s) of eq. 2.15.
    max_riccati_steps : int
        Bound on the offline recursion.
    fixed_point_rtol : float
        Tolerance of the fixed-point test of the recursion.
    """

    u0: float = 2.0
    dt: float = 0.01
    q_auto: tuple[float, ...] = (10, 0, 10, 1, 1, 1, 1, 1)
    r_auto: tuple[float, ...] = (1000, 500, 1)
    q_manual: tuple[float, ...] = (10, 0, 10, 1, 1, 1, 1, 1)
    r_manual: tuple[float, ...] = (1250, 100, 10)
    cross_track_weight: float = 0.1
    autopilot_cross_track_weight: float = 0.005
    drift_persistence_s: float = 100.0
    observer_time_s: float = 5.0
    tau_s: float = 500.0
    gamma_weight: float = 100.0
    engagement_weight: float = 0.01
    epsilon: float = 0.1
    scaling: str = "diagonal"
    hold_steps: int = 1000
    q_xi: float = 2000.0
    t_xi_s: float = 10.0
    max_riccati_steps: int = 40
    fixed_point_rtol: float = 1e-6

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
        if self.scaling not in SCALINGS:
            raise ScenarioError(
                f"unknown scaling {self.scaling!r}; expected one of {list(SCALINGS)}",
                key="control.scaling",
            )
        for name in ("drift_persistence_s", "observer_time_s"):
            if not getattr(self, name) > 0:
                raise ScenarioError(
                    f"must be > 0, got {getattr(self, name)}", key=f"control.{name}"
                )

    def cache_key(self) -> dict[str, Any]:
        """Return the fields that determine the switched Riccati set (plain JSON data)."""
        d = {k: getattr(self, k) for k in self.__dataclass_fields__}
        for k in ("q_xi", "t_xi_s", "observer_time_s"):
            d.pop(k)  # online only
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in d.items()}


@dataclass(frozen=True)
class ControlDesign:
    """Everything the controllers need online (picklable, shipped to Dask workers).

    Attributes
    ----------
    params : VehicleParams
    config : ControlConfig
    model : LinearModel
        The thesis's 8-state model (eq. 2.2).
    path_A, path_B : ndarray, shapes (10, 10) and (10, 3)
        The model on :math:`[X', e, d]` (:func:`path_model`).
    auto : LQRResult
        Still-water autopilot on :math:`[X', e]` (gain shape (3, 9)).
    manual : LQRResult
        Operator model on :math:`[X', e, d]` (gain shape (3, 10)).
    srs : SRSResult or None
        Switched Riccati set of the collaborative controller.
    srs_cached : bool
        Whether the set was loaded from the cache.
    """

    params: VehicleParams
    config: ControlConfig
    model: LinearModel
    path_A: np.ndarray
    path_B: np.ndarray
    auto: LQRResult
    manual: LQRResult
    srs: SRSResult | None = None
    srs_cached: bool = False


def path_model(model: LinearModel, drift_persistence_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Discrete model on :math:`[X', e, d]` (module docstring).

    Returns
    -------
    A : ndarray, shape (10, 10)
    B : ndarray, shape (10, 3)
    """
    ac = np.zeros((10, 10))
    ac[:8, :8] = model.Ac
    ac[8, 2] = model.trim.u0  # e' = u0 dpsi + dv + d
    ac[8, 4] = 1.0
    ac[8, 9] = 1.0
    ac[9, 9] = -1.0 / drift_persistence_s
    bc = np.zeros((10, 3))
    bc[:8] = model.Bc
    return zoh(ac, bc, model.dt)


def _q_path(q8: tuple[float, ...], q_ct: float) -> np.ndarray:
    return np.diag([*q8, q_ct, 0.0])


def collaborative_problem(
    design_or_model: ControlDesign | LinearModel, cfg: ControlConfig | None = None
) -> SwitchedLQRProblem:
    """Build the switched LQR problem on :math:`Z = [X', e, \\hat d, \\gamma, 1]` (see the module).

    Parameters
    ----------
    design_or_model : ControlDesign or LinearModel
        A design (its autopilot gain is mode 2's fixed gain), or the linear model (the
        autopilot is designed here).
    cfg : ControlConfig, optional
        Needed with a model; a design carries its own.
    """
    if isinstance(design_or_model, ControlDesign):
        cfg = design_or_model.config
        a10, b10 = design_or_model.path_A, design_or_model.path_B
        k_auto = design_or_model.auto.K
    else:
        cfg = cfg or ControlConfig()
        a10, b10 = path_model(design_or_model, cfg.drift_persistence_s)
        k_auto = _autopilot(a10, b10, cfg).K
    a1 = block_diag(a10, utilization_matrix(True, cfg.dt, cfg.tau_s))
    a2 = block_diag(a10, utilization_matrix(False, cfg.dt, cfg.tau_s))
    b = np.vstack([b10, np.zeros((2, 3))])
    q1 = block_diag(
        _q_path(cfg.q_manual, cfg.cross_track_weight),
        np.diag([cfg.gamma_weight, cfg.engagement_weight]),
    )
    q2 = block_diag(_q_path(cfg.q_auto, cfg.cross_track_weight), np.zeros((2, 2)))
    k2 = np.zeros((3, 12))
    k2[:, :9] = k_auto
    return SwitchedLQRProblem(
        A=(a1, a2),
        B=(b, b),
        Q=(q1, q2),
        R=(np.diag(cfg.r_manual), np.diag(cfg.r_auto)),
        Qf=q2,
        fixed_gains=(None, k2),
    )


def _autopilot(a10: np.ndarray, b10: np.ndarray, cfg: ControlConfig) -> LQRResult:
    q9 = np.diag([*cfg.q_auto, cfg.autopilot_cross_track_weight])
    return dlqr(a10[:9, :9], b10[:9], q9, np.diag(cfg.r_auto))


def design_controllers(
    params: VehicleParams,
    cfg: ControlConfig | None = None,
    with_slqr: bool = True,
    tester: RedundancyTester | None = None,
    riccati: Callable[[ControlDesign], tuple[SRSResult, bool]] | None = None,
) -> ControlDesign:
    """Linearize, design the autopilot and the operator model and (optionally) the set.

    Parameters
    ----------
    params : VehicleParams
    cfg : ControlConfig, optional
    with_slqr : bool
        Compute the switched Riccati set (needed for ``collaborative``).
    tester : RedundancyTester, optional
        Re-use compiled SDPs.
    riccati : callable, optional
        Supplies the set for a design without one, returning ``(srs, loaded_from_cache)``
        (see :func:`hri_formal.auv.cache.cached_riccati`); the default computes it.

    Returns
    -------
    ControlDesign
    """
    cfg = cfg or ControlConfig()
    model = linearize(params, cfg.u0, cfg.dt)
    a10, b10 = path_model(model, cfg.drift_persistence_s)
    auto = _autopilot(a10, b10, cfg)
    manual = dlqr(a10, b10, _q_path(cfg.q_manual, cfg.cross_track_weight), np.diag(cfg.r_manual))
    design = ControlDesign(
        params=params, config=cfg, model=model, path_A=a10, path_B=b10, auto=auto, manual=manual
    )
    if not with_slqr:
        return design
    if riccati is not None:
        srs, cached = riccati(design)
    else:
        srs, cached = compute_riccati(design, tester), False
    return ControlDesign(**{**design.__dict__, "srs": srs, "srs_cached": cached})


def compute_riccati(design: ControlDesign, tester: RedundancyTester | None = None) -> SRSResult:
    """Compute the switched Riccati set of a design's collaborative problem."""
    cfg = design.config
    return switched_riccati_sets(
        collaborative_problem(design),
        epsilon=cfg.epsilon,
        max_steps=cfg.max_riccati_steps,
        hold_steps=cfg.hold_steps,
        scaling=cfg.scaling,
        rtol=cfg.fixed_point_rtol,
        tester=tester,
    )


@dataclass(frozen=True)
class SwitchEvent:
    """One mode switch of a collaborative run.

    Attributes
    ----------
    time_s : float
    position : tuple of float, shape (3,)
    cross_track_m : float
        Cross-track error at the switch.
    drift_mps : float
        Drift estimate at the switch.
    to_mode : int
        The mode switched to (1 manual, 2 autonomous).
    waypoint : int
        Index of the active waypoint.
    """

    time_s: float
    position: tuple[float, float, float]
    cross_track_m: float
    drift_mps: float
    to_mode: int
    waypoint: int

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready record."""
        return {
            "time_s": round(self.time_s, 2),
            "position_m": [round(v, 2) for v in self.position],
            "cross_track_m": round(self.cross_track_m, 3),
            "drift_mps": round(self.drift_mps, 4),
            "mode": "manual" if self.to_mode == 1 else "auto",
            "waypoint": self.waypoint + 1,
        }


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
    cross_track : ndarray, shape (N,)
        Cross-track error from the active segment (m).
    drift : ndarray, shape (N,)
        Drift estimate of the observer (m/s).
    waypoints : ndarray, shape (W, 3)
    outcomes : tuple of str
        Per waypoint ``"reached"``, ``"missed"`` or ``"pending"`` (not got to in time).
    event_time_s : tuple of (float or None)
        Per waypoint, when it was reached or missed.
    closest_m : tuple of float
        Closest 3-D approach to each waypoint over the run (W entries).
    mission_time_s : float
        Time the route was completed, else the time limit.
    operator_time_s : float
        Time with the operator engaged.
    max_utilization, final_utilization : float
    switches : tuple of SwitchEvent
    srs : SRSResult or None
        The switched Riccati set used (collaborative only).
    wall_time_s : float
        Wall time of the simulation.
    """

    mode_name: str
    t: np.ndarray
    states: np.ndarray
    inputs: np.ndarray
    mode: np.ndarray
    gamma: np.ndarray
    cross_track: np.ndarray
    drift: np.ndarray
    waypoints: np.ndarray
    outcomes: tuple[str, ...]
    event_time_s: tuple[float | None, ...]
    closest_m: tuple[float, ...]
    mission_time_s: float
    operator_time_s: float
    max_utilization: float
    final_utilization: float
    switches: tuple[SwitchEvent, ...] = field(default=())
    srs: SRSResult | None = None
    wall_time_s: float = 0.0

    @property
    def waypoints_reached(self) -> int:
        """Number of waypoints reached (within the acceptance radius)."""
        return sum(o == "reached" for o in self.outcomes)

    @property
    def finished(self) -> bool:
        """Every waypoint reached."""
        return all(o == "reached" for o in self.outcomes)

    @property
    def route_completed(self) -> bool:
        """Every waypoint reached or missed (the vehicle got to the end of the route)."""
        return all(o != "pending" for o in self.outcomes)

    @property
    def reached_time_s(self) -> tuple[float, ...]:
        """Times of the reached waypoints, in order."""
        return tuple(
            float(t)
            for o, t in zip(self.outcomes, self.event_time_s, strict=True)
            if o == "reached" and t is not None
        )

    @property
    def deviation_m(self) -> list[float | None]:
        """Per-waypoint deviation (closest approach, Table 2.1); None unless reached."""
        return [
            (round(d, 3) if o == "reached" else None)
            for o, d in zip(self.outcomes, self.closest_m, strict=True)
        ]

    def cross_track_stats(self) -> dict[str, float]:
        """Statistics of the cross-track error over the run (m)."""
        e = np.abs(self.cross_track)
        return {
            "mean_abs_m": round(float(e.mean()), 3),
            "rms_m": round(float(np.sqrt(np.mean(e**2))), 3),
            "p95_abs_m": round(float(np.percentile(e, 95)), 3),
            "max_abs_m": round(float(e.max()), 3),
        }

    def metrics(self) -> dict[str, object]:
        """JSON-ready summary (the ``metrics.json`` of the CLI)."""
        pending = [i for i, o in enumerate(self.outcomes) if o == "pending"]
        nxt = pending[0] if pending else None
        out: dict[str, object] = {
            "mode": self.mode_name,
            "waypoints_total": int(len(self.waypoints)),
            "waypoints_reached": self.waypoints_reached,
            "waypoints_missed": [i + 1 for i, o in enumerate(self.outcomes) if o == "missed"],
            "waypoint_outcomes": list(self.outcomes),
            "finished": self.finished,
            "route_completed": self.route_completed,
            "deviation_m": self.deviation_m,
            "closest_approach_m": [
                round(d, 3) if math.isfinite(d) else None for d in self.closest_m
            ],
            "final_position_m": [round(float(v), 2) for v in self.states[-1, :3]],
            "next_waypoint_distance_m": (
                None
                if nxt is None
                else round(float(np.linalg.norm(self.states[-1, :3] - self.waypoints[nxt])), 2)
            ),
            "mission_time_s": round(self.mission_time_s, 2),
            "operator_time_s": round(self.operator_time_s, 2),
            "operator_share": round(self.operator_time_s / max(self.mission_time_s, 1e-9), 4),
            "max_utilization": round(self.max_utilization, 4),
            "final_utilization": round(self.final_utilization, 4),
            "cross_track": self.cross_track_stats(),
            "switches": len(self.switches),
            "switch_log": [s.as_dict() for s in self.switches],
            "wall_time_s": round(self.wall_time_s, 2),
        }
        if self.srs is not None:
            out["riccati"] = {
                "set_size": len(self.srs.final),
                "set_sizes": list(self.srs.sizes),
                "steps": self.srs.steps,
                "stop_reason": self.srs.stop_reason,
                "epsilon": self.srs.epsilon,
                "scaling": self.srs.scaling,
                "hold_steps": self.srs.hold_steps,
                "sdp_solves": self.srs.sdp_solves,
            }
        return out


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
    human: HumanLimits | None = None,
) -> MissionResult:
    """Drive the nonlinear model along the route.

    The active segment runs from the previous waypoint (the start for the first) to the
    active one; the waypoint's depth is the depth goal and the segment's direction the
    heading reference, with the cross-track error in the error state
    (:mod:`hri_formal.auv.guidance`). A waypoint is reached within ``radius_m`` (3-D) or
    missed when passed; the run stops when the route is done or at ``max_time_s``.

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
        Whether the human model compensates the drift.
    human : HumanLimits, optional
        Reaction time and noise of the human model (none by default).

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
    operator = HumanOperator(
        K=design.manual.K,
        trim=trim,
        dt=dt,
        limits=human or HumanLimits(),
        compensate_current=compensate_current,
    )
    policy = (
        SwitchedPolicy(design.srs.final, q_xi=cfg.q_xi, t_xi=cfg.t_xi_s, mode=2)
        if mode == "collaborative" and design.srs is not None
        else None
    )
    observer = DriftObserver(cfg.observer_time_s)
    state = np.asarray(start, dtype=float).copy()
    route = RouteProgress(wps, state[:3], radius_m)
    n_steps = int(round(max_time_s / dt))
    n_rec = n_steps // record_every + 2
    rec_t = np.empty(n_rec)
    rec_s = np.empty((n_rec, 12))
    rec_u = np.empty((n_rec, 3))
    rec_m = np.empty(n_rec, dtype=int)
    rec_g = np.empty(n_rec)
    rec_e = np.empty(n_rec)
    rec_d = np.empty(n_rec)
    closest = np.full(len(wps), np.inf)
    switches: list[SwitchEvent] = []
    gamma = 0.0
    max_gamma = 0.0
    op_steps = 0
    j = 0
    z = np.empty(12)
    z[11] = 1.0
    obs = np.empty(10)
    sigma = 1 if mode == "manual" else 2
    u_sat = trim.inputs.copy()
    cross = 0.0
    step = 0
    for step in range(n_steps + 1):
        x, y, zz = float(state[0]), float(state[1]), float(state[2])
        dists = np.sqrt((wps[:, 0] - x) ** 2 + (wps[:, 1] - y) ** 2 + (wps[:, 2] - zz) ** 2)
        np.minimum(closest, dists, out=closest)
        pp = route.update(state, step * dt)
        if pp is None or step == n_steps:
            break
        target = wps[route.active]
        cross = pp.cross
        c = cur(x, y, zz)
        d_hat = observer.update(cross_track_current(c, pp.psi_path), dt)
        obs[:9] = path_error(trim, state, float(target[2]), pp.psi_path, cross)
        obs[9] = d_hat
        operator.perceive(obs)
        if mode == "auto":
            u_cmd = pilot.command(obs[:9])
        elif mode == "manual":
            u_cmd = operator.command()
        else:
            assert policy is not None
            z[:10] = obs
            z[10] = gamma
            dec = policy.decide(z, dt)
            if dec.mode != sigma:
                switches.append(
                    SwitchEvent(step * dt, (x, y, zz), cross, d_hat, dec.mode, route.active)
                )
            sigma = dec.mode
            u_cmd = operator.command() if sigma == 1 else pilot.command(obs[:9])
        u_sat = saturate(params, u_cmd)
        if step % record_every == 0:
            rec_t[j], rec_s[j], rec_u[j], rec_m[j], rec_g[j] = step * dt, state, u_sat, sigma, gamma
            rec_e[j], rec_d[j] = cross, d_hat
            j += 1
        engaged = sigma == 1
        op_steps += int(engaged)
        state = rk4_step(params, state, u_sat, dt, cur)
        if not np.all(np.isfinite(state)):
            break
        gamma = utilization_step(gamma, engaged, dt, cfg.tau_s)
        max_gamma = max(max_gamma, gamma)
    rec_t[j], rec_s[j], rec_u[j], rec_m[j], rec_g[j] = step * dt, state, u_sat, sigma, gamma
    rec_e[j], rec_d[j] = cross, observer.estimate
    j += 1
    assert route.outcome is not None and route.event_time is not None
    outcomes = tuple(o or "pending" for o in route.outcome)
    done = route.done
    return MissionResult(
        mode_name=mode,
        t=rec_t[:j].copy(),
        states=rec_s[:j].copy(),
        inputs=rec_u[:j].copy(),
        mode=rec_m[:j].copy(),
        gamma=rec_g[:j].copy(),
        cross_track=rec_e[:j].copy(),
        drift=rec_d[:j].copy(),
        waypoints=wps,
        outcomes=outcomes,
        event_time_s=tuple(route.event_time),
        closest_m=tuple(float(v) for v in closest),
        mission_time_s=float(route.event_time[-1] or step * dt) if done else step * dt,
        operator_time_s=op_steps * dt,
        max_utilization=max_gamma,
        final_utilization=gamma,
        switches=tuple(switches),
        srs=design.srs if mode == "collaborative" else None,
        wall_time_s=time.perf_counter() - t_wall,
    )


def riccati_cache(
    cache_dir: Path | None = None, use_cache: bool = True
) -> Callable[[ControlDesign], tuple[SRSResult, bool]]:
    """Return a ``riccati`` supplier for :func:`design_controllers` backed by the ``.npz`` cache.

    Parameters
    ----------
    cache_dir : Path, optional
        Default :func:`hri_formal.auv.cache.default_cache_dir`.
    use_cache : bool
        False: recompute (and refresh the cached file).
    """
    from hri_formal.auv.cache import cached_riccati

    def get(design: ControlDesign) -> tuple[SRSResult, bool]:
        cfg = design.config
        params = {
            "epsilon": cfg.epsilon,
            "scaling": cfg.scaling,
            "hold_steps": cfg.hold_steps,
            "max_steps": cfg.max_riccati_steps,
            "rtol": cfg.fixed_point_rtol,
        }
        srs, loaded, _ = cached_riccati(
            lambda: compute_riccati(design),
            collaborative_problem(design),
            params,
            cache_dir,
            use_cache,
        )
        return srs, loaded

    return get
