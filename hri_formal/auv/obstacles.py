"""Obstacle avoidance by switching to operator path planning (thesis chapter 3, Algorithm 2).

A forward sensor of range :math:`r_S` measures :math:`r \\le 0`, minus the distance to the
first obstacle straight ahead (eq. 3.1); the shifted reading :math:`r' = r + r_S` is 0 with
nothing in range and grows as the vehicle closes in, :math:`\\dot r' = u` (eq. 3.2). The
switched LQR works on :math:`Z = [X'^T, r', 1]^T` (the constant state carries the cruise
term :math:`u_0` of :math:`\\dot r' = u_0 + \\Delta u`; the augmented continuous model is
discretized exactly like the vehicle), with

.. math::

    Q_\\sigma = \\operatorname{diag}(Q_X, Q_{r_\\sigma}, q_{e,\\sigma}),\\quad
    Q_{r_1} = 0,\\ Q_{r_2} = 10,\\quad R_2 = \\operatorname{diag}(50, 50, 1),\\ R_1 = 10 R_2

(eqs. 3.6-3.8). Modelling choice: with exactly these weights the manual mode is cheaper
at every reading :math:`r' > 0` (it pays nothing for :math:`r'` and needs no input at
:math:`X' = 0`), so the operator would be called the instant an obstacle enters the sensor
range. As in chapter 2 the manual mode therefore also pays a cost per sample of calling
the operator, :math:`q_{e,1}` (scenario key ``engagement_weight``; :math:`q_{e,2} = 0`);
with it the request happens where the autonomy's expected cost of closing in exceeds the
cost of a request.

Algorithm 2: with no (unhandled) obstacle in range the autonomous LQR (:math:`Q_X, R_2`)
follows the route; with one in range the switched policy decides each sample. Mode 1 is
eq. 3.9's :math:`U = 0` with a path request: the propeller off (0 rpm, the lower end of
its 0-2400 rpm range: it cannot reverse) and the fins at their trim, so the vehicle coasts
and its drag slows it; every input stays within the vehicle's limits. After a planning
time the simulated operator's path arrives: a detour planned with shapely (shortest path
through the corners of the obstacles grown by a clearance, a visibility graph) from where
the vehicle is then to the active route waypoint; the obstacle counts as handled until
that route waypoint is reached. (With quadratic drag only, coasting from 2 m/s to rest
takes minutes, so the vehicle does not wait for rest: it is still moving slowly when the
path arrives, ``speed_at_answer_mps`` in the record.)

Convergence of the offline recursion (measured, not assumed): the pruned set's size
settles (6 matrices after 5 steps with the shipped weights) but its value function keeps
changing, by 1.2 % at step 10, 0.53 % per step at step 100 and 0.27 % at step 300,
shrinking only about as 1/step. The sensor state is an integrator fed by the cruise term
(:math:`\\dot r' = u_0 + \\Delta u`, through the constant state, in both modes), so no policy
keeps the cost per sample at zero (the autonomous mode pays :math:`Q_{r_2} r'^2` as the
obstacle closes in, the manual mode its request cost): the cost-to-go grows without bound
with the look-ahead and the set has no fixed point. The recursion therefore stops at
``max_riccati_steps`` (300 steps of 1 s by default) and reports ``"step limit"``; the
request distances it produces are the same (21.54, 21.54, 21.55 m on the shipped route)
at 100 and at 300 steps.
"""

from __future__ import annotations

import heapq
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.linalg import block_diag
from shapely.geometry import LineString, Point, box

from hri_formal.auv.linearize import LinearModel, linearize, zoh
from hri_formal.auv.lqr import LQRResult, dlqr
from hri_formal.auv.operator import error_state, los_heading
from hri_formal.auv.slqr import (
    RedundancyTester,
    SRSResult,
    SwitchedLQRProblem,
    SwitchedPolicy,
    switched_riccati_sets,
)
from hri_formal.auv.vehicle import VehicleParams, rk4_step, saturate
from hri_formal.errors import ScenarioError, SimulationError

__all__ = [
    "BoxObstacle",
    "ObstacleConfig",
    "ObstacleDesign",
    "PathRequest",
    "ObstacleResult",
    "forward_range",
    "plan_detour",
    "obstacle_problem",
    "design_obstacle_controller",
    "simulate_obstacle_mission",
]


@dataclass(frozen=True)
class BoxObstacle:
    """Axis-aligned box obstacle spanning the water column.

    Attributes
    ----------
    center : tuple of float, shape (2,)
        (x, y) of the centre (m).
    size : tuple of float, shape (2,)
        Extent along x and y (m), > 0.
    """

    center: tuple[float, float]
    size: tuple[float, float]

    def __post_init__(self) -> None:
        if min(self.size) <= 0:
            raise ScenarioError(f"obstacle size must be > 0, got {self.size}", key="obstacles")

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax)."""
        cx, cy = self.center
        hx, hy = 0.5 * self.size[0], 0.5 * self.size[1]
        return (cx - hx, cy - hy, cx + hx, cy + hy)

    def polygon(self, grow: float = 0.0):  # noqa: ANN201 - shapely Polygon
        """Return the box as a shapely polygon, optionally grown by ``grow`` (mitred corners)."""
        poly = box(*self.bounds)
        return poly.buffer(grow, join_style=2) if grow > 0 else poly

    def distance(self, x: float, y: float) -> float:
        """Horizontal distance from (x, y) to the box (0 inside)."""
        x0, y0, x1, y1 = self.bounds
        dx = max(x0 - x, 0.0, x - x1)
        dy = max(y0 - y, 0.0, y - y1)
        return math.hypot(dx, dy)


def forward_range(
    x: float,
    y: float,
    psi: float,
    obstacles: Sequence[BoxObstacle],
    r_s: float,
    skip: frozenset[int] = frozenset(),
) -> tuple[float, int]:
    """Distance to the first obstacle along the heading within range (slab method).

    Parameters
    ----------
    x, y, psi : float
        Position (m) and heading (rad).
    obstacles : sequence of BoxObstacle
    r_s : float
        Sensor range (m).
    skip : frozenset of int
        Obstacles to ignore (already handled).

    Returns
    -------
    distance : float
        Distance (m), ``r_s`` if nothing is in range.
    index : int
        Index of the obstacle seen, -1 if none.
    """
    dx, dy = math.cos(psi), math.sin(psi)
    best, idx = r_s, -1
    for i, ob in enumerate(obstacles):
        if i in skip:
            continue
        x0, y0, x1, y1 = ob.bounds
        tmin, tmax = -math.inf, math.inf
        for o, d, lo, hi in ((x, dx, x0, x1), (y, dy, y0, y1)):
            if abs(d) < 1e-12:
                if o < lo or o > hi:
                    tmin, tmax = 1.0, 0.0
                    break
            else:
                t1, t2 = (lo - o) / d, (hi - o) / d
                tmin, tmax = max(tmin, min(t1, t2)), min(tmax, max(t1, t2))
        if tmax >= max(tmin, 0.0):
            dist = max(tmin, 0.0)
            if dist < best:
                best, idx = dist, i
    return best, idx


def plan_detour(
    start: tuple[float, float],
    goal: tuple[float, float],
    obstacles: Sequence[BoxObstacle],
    clearance: float,
) -> list[tuple[float, float]]:
    """Shortest horizontal path around the obstacles grown by ``clearance``.

    A visibility graph over ``start``, ``goal`` and the corners of the grown boxes; an edge
    is allowed if it does not enter any box grown by 0.9 ``clearance`` (edges that start or
    end inside such a grown box, e.g. a goal close to an obstacle, are checked against the
    box grown by 0.2 ``clearance`` instead).

    Parameters
    ----------
    start, goal : tuple of float
    obstacles : sequence of BoxObstacle
    clearance : float
        Wanted distance from the obstacles (m).

    Returns
    -------
    list of tuple of float
        Intermediate waypoints (excluding start and goal); empty if the straight line is free.

    Raises
    ------
    SimulationError
        If no path exists.
    """
    grown = [ob.polygon(0.9 * clearance) for ob in obstacles]
    tight = [ob.polygon(0.2 * clearance) for ob in obstacles]
    nodes: list[tuple[float, float]] = [tuple(start), tuple(goal)]  # type: ignore[list-item]
    for ob in obstacles:
        corners = list(ob.polygon(clearance).exterior.coords)[:-1]
        nodes.extend((float(cx), float(cy)) for cx, cy in corners)
    inside = [any(g.contains(Point(n)) for g in grown) for n in nodes]

    def free(i: int, j: int) -> bool:
        line = LineString([nodes[i], nodes[j]])
        polys = tight if (inside[i] or inside[j]) else grown
        return all(line.intersection(p).length < 1e-6 for p in polys)

    n = len(nodes)
    dist = [math.inf] * n
    prev = [-1] * n
    dist[0] = 0.0
    heap = [(0.0, 0)]
    while heap:
        d, i = heapq.heappop(heap)
        if d > dist[i]:
            continue
        if i == 1:
            break
        for j in range(n):
            if j == i or (inside[j] and j > 1):
                continue
            nd = d + math.dist(nodes[i], nodes[j])
            if nd < dist[j] and free(i, j):
                dist[j], prev[j] = nd, i
                heapq.heappush(heap, (nd, j))
    if math.isinf(dist[1]):
        raise SimulationError(f"no detour from {start} to {goal}")
    path = []
    k = prev[1]
    while k > 0:
        path.append(nodes[k])
        k = prev[k]
    return path[::-1]


@dataclass(frozen=True)
class ObstacleConfig:
    """Parameters of the chapter-3 controller (defaults: thesis values where given).

    Attributes
    ----------
    u0, dt : float
    q_x : tuple of float
        :math:`Q_X` (8 entries; eq. 3.6 prints 7, the 8-state weights of chapter 2 are used).
    q_r_auto, q_r_manual : float
        :math:`Q_{r_2}` and :math:`Q_{r_1}` (eq. 3.7).
    r_auto : tuple of float
        :math:`R_2`.
    manual_factor : float
        :math:`R_1 = \\text{manual\\_factor}\\, R_2`.
    engagement_weight : float
        Per-sample cost :math:`q_{e,1}` of the manual mode (module docstring).
    sensor_range_m : float
        :math:`r_S`.
    clearance_m : float
        Distance the operator keeps from obstacles.
    planning_time_s : float
        Time the operator needs to send a new path (the vehicle coasts meanwhile).
    epsilon : float
    scaling : {"none", "diagonal"}
        Coordinates of the redundancy test (:func:`~hri_formal.auv.slqr.prune`).
    hold_steps : int
    max_riccati_steps : int
    """

    u0: float = 2.0
    dt: float = 0.01
    q_x: tuple[float, ...] = (10, 0, 10, 1, 1, 1, 1, 1)
    q_r_auto: float = 10.0
    q_r_manual: float = 0.0
    r_auto: tuple[float, ...] = (50, 50, 1)
    manual_factor: float = 10.0
    engagement_weight: float = 200.0
    sensor_range_m: float = 25.0
    clearance_m: float = 10.0
    planning_time_s: float = 5.0
    epsilon: float = 0.1
    scaling: str = "diagonal"
    hold_steps: int = 100
    max_riccati_steps: int = 300


@dataclass(frozen=True)
class ObstacleDesign:
    """Controllers of chapter 3.

    Attributes
    ----------
    params : VehicleParams
    config : ObstacleConfig
    model : LinearModel
    auto : LQRResult
        LQR (:math:`Q_X, R_2`) used with nothing in range.
    srs : SRSResult
        Switched Riccati set on :math:`[X', r', 1]`.
    """

    params: VehicleParams
    config: ObstacleConfig
    model: LinearModel
    auto: LQRResult
    srs: SRSResult


def obstacle_problem(model: LinearModel, cfg: ObstacleConfig) -> SwitchedLQRProblem:
    """Switched LQR problem on :math:`Z = [X', r', 1]` (module docstring)."""
    ac = np.zeros((10, 10))
    ac[:8, :8] = model.Ac
    ac[8, 3] = 1.0  # d r'/dt = delta u + u0 * 1
    ac[8, 9] = model.trim.u0
    bc = np.zeros((10, 3))
    bc[:8] = model.Bc
    a, b = zoh(ac, bc, cfg.dt)
    qx = np.diag(cfg.q_x)
    q1 = block_diag(qx, cfg.q_r_manual, cfg.engagement_weight)
    q2 = block_diag(qx, cfg.q_r_auto, 0.0)
    r2 = np.diag(cfg.r_auto)
    return SwitchedLQRProblem(A=(a, a), B=(b, b), Q=(q1, q2), R=(cfg.manual_factor * r2, r2), Qf=q2)


def design_obstacle_controller(
    params: VehicleParams,
    cfg: ObstacleConfig | None = None,
    tester: RedundancyTester | None = None,
) -> ObstacleDesign:
    """Linearize and compute the chapter-3 switched Riccati set."""
    cfg = cfg or ObstacleConfig()
    model = linearize(params, cfg.u0, cfg.dt)
    auto = dlqr(model.A, model.B, np.diag(cfg.q_x), np.diag(cfg.r_auto))
    srs = switched_riccati_sets(
        obstacle_problem(model, cfg),
        epsilon=cfg.epsilon,
        max_steps=cfg.max_riccati_steps,
        hold_steps=cfg.hold_steps,
        scaling=cfg.scaling,
        tester=tester,
    )
    return ObstacleDesign(params=params, config=cfg, model=model, auto=auto, srs=srs)


@dataclass(frozen=True)
class PathRequest:
    """One request for a path update.

    Attributes
    ----------
    time_s : float
    position : tuple of float, shape (2,)
        Where the request was made.
    obstacle : int
        Index of the obstacle in range.
    distance_m : float
        Sensor distance to the obstacle at the request.
    stop_distance_m : float
        Distance to the obstacle when the operator's path arrives (the vehicle has coasted
        with the propeller off since the request).
    detour : tuple of tuple of float
        Waypoints supplied by the operator (x, y).
    speed_at_answer_mps : float
        Surge speed when the path arrives.
    answer_position : tuple of float, shape (2,)
        Where the vehicle was when the path arrived (the detour starts there).
    """

    time_s: float
    position: tuple[float, float]
    obstacle: int
    distance_m: float
    stop_distance_m: float
    detour: tuple[tuple[float, float], ...]
    speed_at_answer_mps: float = 0.0
    answer_position: tuple[float, float] = (0.0, 0.0)


@dataclass(frozen=True)
class ObstacleResult:
    """Record of an obstacle mission.

    Attributes
    ----------
    t : ndarray, shape (N,)
    states : ndarray, shape (N, 12)
    inputs : ndarray, shape (N, 3)
    mode : ndarray of int, shape (N,)
        1 stopped / waiting for the operator, 2 autonomous.
    sensor : ndarray, shape (N,)
        Reading r (<= 0; -r_S with nothing in range).
    waypoints : ndarray, shape (W, 3)
        Route waypoints.
    reached_time_s : tuple of float
        Times the route waypoints were reached.
    requests : tuple of PathRequest
    min_clearance_m : float
        Smallest horizontal distance to any obstacle over the run.
    finished : bool
    mission_time_s : float
    collided : bool
    riccati_set_sizes : tuple of int
    riccati_stop_reason : str
        ``"fixed point"`` or ``"step limit"``.
    riccati_value_changes : tuple of float
        Per backward step, the relative change of the value function (see
        :class:`~hri_formal.auv.slqr.SRSResult`).
    wall_time_s : float
    """

    t: np.ndarray
    states: np.ndarray
    inputs: np.ndarray
    mode: np.ndarray
    sensor: np.ndarray
    waypoints: np.ndarray
    reached_time_s: tuple[float, ...]
    requests: tuple[PathRequest, ...]
    min_clearance_m: float
    finished: bool
    mission_time_s: float
    collided: bool
    riccati_set_sizes: tuple[int, ...] = field(default=())
    riccati_stop_reason: str = "step limit"
    riccati_value_changes: tuple[float, ...] = field(default=())
    wall_time_s: float = 0.0

    def metrics_requests(self) -> list[dict[str, Any]]:
        """Return the requests as JSON-ready dictionaries."""
        return [
            {
                "time_s": round(r.time_s, 2),
                "position": [round(r.position[0], 2), round(r.position[1], 2)],
                "obstacle": r.obstacle,
                "distance_m": round(r.distance_m, 2),
                "stop_distance_m": round(r.stop_distance_m, 2),
                "detour": [[round(a, 2), round(b, 2)] for a, b in r.detour],
                "speed_at_answer_mps": round(r.speed_at_answer_mps, 3),
                "answer_position": [round(r.answer_position[0], 2), round(r.answer_position[1], 2)],
            }
            for r in self.requests
        ]

    def metrics(self) -> dict[str, object]:
        """JSON-ready summary."""
        return {
            "waypoints_total": int(len(self.waypoints)),
            "waypoints_reached": len(self.reached_time_s),
            "finished": self.finished,
            "collided": self.collided,
            # null when no obstacle was ever in range (standard JSON has no Infinity)
            "min_clearance_m": round(self.min_clearance_m, 3)
            if math.isfinite(self.min_clearance_m)
            else None,
            "mission_time_s": round(self.mission_time_s, 2),
            "max_rpm": round(float(self.inputs[:, 2].max()), 1) if len(self.inputs) else 0.0,
            "min_rpm": round(float(self.inputs[:, 2].min()), 1) if len(self.inputs) else 0.0,
            "requests": self.metrics_requests(),
            "riccati_set_sizes": list(self.riccati_set_sizes),
            "riccati_stop_reason": self.riccati_stop_reason,
            "riccati_value_changes": [float(f"{v:.3g}") for v in self.riccati_value_changes[-12:]],
            "wall_time_s": round(self.wall_time_s, 2),
        }


def simulate_obstacle_mission(
    design: ObstacleDesign,
    waypoints: np.ndarray,
    obstacles: Sequence[BoxObstacle],
    start: np.ndarray,
    max_time_s: float = 1000.0,
    radius_m: float = 5.0,
    record_every: int = 10,
) -> ObstacleResult:
    """Run Algorithm 2 on the nonlinear model (module docstring).

    Parameters
    ----------
    design : ObstacleDesign
    waypoints : ndarray, shape (W, 3)
    obstacles : sequence of BoxObstacle
    start : ndarray, shape (12,)
    max_time_s, radius_m : float
    record_every : int

    Returns
    -------
    ObstacleResult
    """
    wps = np.asarray(waypoints, dtype=float)
    if wps.ndim != 2 or wps.shape[1] != 3 or len(wps) == 0:
        raise ScenarioError("waypoints must be a non-empty list of [x, y, z]", key="waypoints")
    t_wall = time.perf_counter()
    cfg = design.config
    dt = cfg.dt
    params = design.params
    trim = design.model.trim
    r_s = cfg.sensor_range_m
    policy = SwitchedPolicy(design.srs.final, mode=2)
    n_steps = int(round(max_time_s / dt))
    rec: dict[str, list] = {"t": [], "s": [], "u": [], "m": [], "r": []}
    state = np.asarray(start, dtype=float).copy()
    k_route = 0
    detour: list[np.ndarray] = []
    handled: set[int] = set()
    requests: list[PathRequest] = []
    reached: list[float] = []
    min_clear = math.inf
    stopping: dict[str, float] | None = None
    z = np.zeros(10)
    z[9] = 1.0
    sigma = 2
    step = 0
    stop_inputs = saturate(params, np.array([trim.alpha0, 0.0, 0.0]))
    for step in range(n_steps + 1):
        x, y, zz, psi = float(state[0]), float(state[1]), float(state[2]), float(state[5])
        clear = min((ob.distance(x, y) for ob in obstacles), default=math.inf)
        min_clear = min(min_clear, clear)
        if clear <= 0.0:
            break
        if detour and math.dist((x, y, zz), detour[0]) <= radius_m:
            detour.pop(0)
        if not detour and math.dist((x, y, zz), wps[k_route]) <= radius_m:
            reached.append(step * dt)
            k_route += 1
            handled.clear()
            if k_route >= len(wps):
                break
        if step == n_steps:
            break
        target = detour[0] if detour else wps[k_route]
        dist, idx = forward_range(x, y, psi, obstacles, r_s, frozenset(handled))
        if stopping is not None:
            # eq. 3.9: U = 0 while the operator plans, read as the propeller off (the
            # vehicle's propeller cannot reverse) with the fins at their trim; the vehicle
            # coasts, slowed by its drag
            sigma = 1
            u_sat = stop_inputs
            if step * dt >= stopping["until"]:
                ob = int(stopping["obstacle"])
                goal = (float(wps[k_route][0]), float(wps[k_route][1]))
                path = plan_detour((x, y), goal, obstacles, cfg.clearance_m)
                detour = [np.array([px, py, wps[k_route][2]]) for px, py in path]
                handled.add(ob)
                requests.append(
                    PathRequest(
                        time_s=stopping["time"],
                        position=(stopping["x"], stopping["y"]),
                        obstacle=ob,
                        distance_m=stopping["dist"],
                        stop_distance_m=obstacles[ob].distance(x, y),
                        detour=tuple(path),
                        speed_at_answer_mps=float(state[6]),
                        answer_position=(x, y),
                    )
                )
                stopping = None
                policy.mode = 2
                sigma = 2
        else:
            xerr = error_state(trim, state, float(target[2]), los_heading(state, target))
            if idx < 0:
                sigma = 2
                u_cmd = trim.inputs - design.auto.K @ xerr
            else:
                z[:8] = xerr
                z[8] = r_s - dist  # r' = r + r_S with r = -dist
                dec = policy.decide(z, dt)
                sigma = dec.mode
                u_cmd = trim.inputs + dec.input
                if sigma == 1:
                    stopping = {
                        "until": step * dt + cfg.planning_time_s,
                        "obstacle": float(idx),
                        "time": step * dt,
                        "x": x,
                        "y": y,
                        "dist": dist,
                    }
                    u_cmd = stop_inputs
            u_sat = saturate(params, u_cmd)
        if step % record_every == 0:
            rec["t"].append(step * dt)
            rec["s"].append(state.copy())
            rec["u"].append(u_sat)
            rec["m"].append(sigma)
            rec["r"].append(-dist)
        state = rk4_step(params, state, u_sat, dt)
    return ObstacleResult(
        t=np.array(rec["t"]),
        states=np.array(rec["s"]),
        inputs=np.array(rec["u"]),
        mode=np.array(rec["m"], dtype=int),
        sensor=np.array(rec["r"]),
        waypoints=wps,
        reached_time_s=tuple(reached),
        requests=tuple(requests),
        min_clearance_m=float(min_clear),
        finished=k_route >= len(wps),
        mission_time_s=reached[-1] if k_route >= len(wps) else step * dt,
        collided=min_clear <= 0.0,
        riccati_set_sizes=design.srs.sizes,
        riccati_stop_reason=design.srs.stop_reason,
        riccati_value_changes=design.srs.value_changes,
        wall_time_s=time.perf_counter() - t_wall,
    )
