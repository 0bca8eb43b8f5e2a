"""Motion: what each robot means to do, the continuous law, and its abstraction check.

Each decision step, every robot states its :class:`~hri_formal.mission.protocol.Intent`
(the cells of its coming move) and its move: ``protocol.steps_per_move`` references for
the LQR law on :math:`\\dot x = u` (eq. 4.1), the next cell's midpoint in robot mode or
points sliding along the human path. :func:`move` runs the law and checks the
abstraction both ways (sampled, not a bisimulation proof): at every simulation step the
robot is in the cell it leaves or the cells its move names (under a human path, the cells
that path crosses), and at the end of the move it is within
:data:`COMPLETION_TOLERANCE` cells of the move's last reference (the move completed);
else :class:`~hri_formal.errors.SimulationError`. Under a human plan,
a robot that comes within ``operator.release_distance`` of a true obstacle stops, goes
back to the last free cell behind it and returns to robot planning (a fault).
"""

from __future__ import annotations

import math

import numpy as np
from shapely.geometry import LineString
from shapely.ops import substring

from hri_formal.core.workspace import Cell
from hri_formal.errors import SimulationError
from hri_formal.mission.exchange import waiting_robots
from hri_formal.mission.goals import check_goals
from hri_formal.mission.human import crossed_cells
from hri_formal.mission.human_planning import end_human, release
from hri_formal.mission.knowledge import known_map
from hri_formal.mission.protocol import Intent
from hri_formal.mission.replanning import dissolve
from hri_formal.mission.state import MissionState, RobotState
from hri_formal.mission.tasks import advance_task, popped

__all__ = [
    "Move",
    "SAMPLES_PER_MOVE",
    "COMPLETION_TOLERANCE",
    "intents",
    "hold",
    "move",
    "along_path",
    "start_return",
]

Move = tuple[tuple[Cell, ...], list[np.ndarray]]
"""The cells a move crosses (ending in its next cell; empty to stay) and its references."""

SAMPLES_PER_MOVE = 40
"""Points per cell of path at which a human path is looked at for the cells it crosses."""

COMPLETION_TOLERANCE = 0.1
"""How close (a fraction of the cell size) a robot must be to its move's last reference
at the end of the move: the move has completed (the other half of the abstraction check)."""


def along_path(m: MissionState, rb: RobotState, s_to: float) -> Move:
    """Cells crossed and per-step references from the robot's arc length to ``s_to``.

    The LQR law tracks a reference that slides along the operator's polyline, so the
    robot follows the path's bends instead of cutting across them. The cells are those the
    stretch of polyline runs through (:func:`~hri_formal.mission.human.crossed_cells`),
    in the order it enters them, less the robot's own.
    """
    mo = rb.motion
    assert mo.human is not None
    n = m.scenario.protocol.steps_per_move
    s0 = mo.human_s
    refs = [np.array(mo.human.point_at(s0 + (s_to - s0) * (j + 1) / n)) for j in range(n)]
    cells: list[Cell] = []
    lo, hi = min(s0, s_to), max(s0, s_to)
    if hi - lo > 1e-12:
        stretch = substring(LineString(mo.human.points), lo, hi)
        crossed = crossed_cells(m.ws, list(stretch.coords))
        if s_to < s0:
            crossed = crossed[::-1]
    else:
        crossed = (m.ws.cell_at(mo.human.point_at(s0)),)
    for c in crossed:
        if c != mo.cell and (not cells or cells[-1] != c):
            cells.append(c)
    return tuple(cells), refs


def start_return(m: MissionState, rb: RobotState) -> None:
    """After a release: pick the cell to go back to, the last free one behind the robot."""
    mo = rb.motion
    assert mo.human is not None
    known = known_map(m, rb)
    step = m.ws.cell_size / SAMPLES_PER_MOVE
    s = mo.human_s
    mo.return_cell, mo.return_s = mo.human.cells[0], 0.0
    while s > 0:
        s = max(0.0, s - step)
        c = m.ws.cell_at(mo.human.point_at(s))
        if c != mo.cell and c not in known.obstacles:
            mo.return_cell, mo.return_s = c, s
            break
    m.set_mode(rb, "returning")


def intents(m: MissionState) -> tuple[dict[str, Intent], dict[str, Move]]:
    """Every robot's intent for the coming move, and the move itself.

    A robot waiting for the operator's path or arbitration holds still.
    """
    n = m.scenario.protocol.steps_per_move
    lookahead = m.scenario.protocol.lookahead
    size = m.ws.cell_size
    waiting = waiting_robots(m)
    moves: dict[str, Move] = {}
    out: dict[str, Intent] = {}
    for rid in m.order:
        rb = m.robots[rid]
        mo, plan = rb.motion, rb.plan.cells
        if mo.mode == "human" and mo.human is not None:
            path, target = along_path(m, rb, min(mo.human_s + size, mo.human.length))
        elif mo.mode == "returning" and mo.human is not None and mo.human_s > mo.return_s:
            path, target = along_path(m, rb, max(mo.human_s - size, mo.return_s))
        elif mo.mode == "returning" and mo.return_cell is not None:
            path = (mo.return_cell,) if mo.return_cell != mo.cell else ()
            target = [np.array(m.ws.center(mo.return_cell))] * n
        elif plan and plan[0] != mo.cell and rid not in waiting:
            path = (plan[0],)
            target = [np.array(m.ws.center(plan[0]))] * n
        else:
            path, target = (), [np.array(m.ws.center(mo.cell))] * n
        moves[rid] = (path, target)
        moving_on = mo.mode == "robot" and rid not in waiting
        ahead = tuple(plan[1 : 1 + lookahead]) if moving_on else ()
        free = mo.mode in ("human", "returning") and mo.human is not None
        out[rid] = Intent(rid, mo.cell, path, ahead, rb.spec.priority, free)
    return out, moves


def hold(m: MissionState, rb: RobotState) -> Move:
    """Stay: at the cell midpoint, or where it is on a human path."""
    n = m.scenario.protocol.steps_per_move
    mo = rb.motion
    on_path = mo.mode in ("human", "returning") and mo.human is not None
    spot = mo.pos.copy() if on_path else np.array(m.ws.center(mo.cell))
    return (), [spot] * n


def move(m: MissionState, moves: dict[str, Move]) -> None:
    """Run ``steps_per_move`` simulation steps of the LQR law and update every robot.

    Raises
    ------
    SimulationError
        When a robot enters a cell its move did not name (the bisimulation is broken).
    """
    if m.fast and all(m.robots[r].motion.mode == "robot" for r in m.order):
        _move_fast(m, moves)
        return
    n = m.scenario.protocol.steps_per_move
    released: set[str] = set()
    for j in range(n):
        m.step += 1
        t = m.step * m.scenario.dt
        for rid in m.order:
            rb = m.robots[rid]
            mo = rb.motion
            path, target = moves[rid]
            if rid not in released:
                mo.pos, _u = m.law.step(mo.pos, target[j])
            here = m.ws.cell_at((mo.pos[0], mo.pos[1]))
            allowed = {mo.cell, *path}
            if mo.mode in ("human", "returning") and mo.human is not None:
                allowed |= set(mo.human.cells)
            if here not in allowed:
                raise SimulationError(
                    f"robot {rid} entered cell {list(here)} at step {m.step}; its move "
                    f"named only {sorted(list(c) for c in allowed)} (bisimulation broken)"
                )
            log = m.log.robots[rid]
            log.cells.append([m.step, here[0], here[1]])
            log.trajectory.append([round(t, 6), float(mo.pos[0]), float(mo.pos[1])])
            if mo.mode == "human" and rid not in released:
                point = (mo.pos[0], mo.pos[1])
                near = min(o.distance(point) for o in m.truth) if m.truth else math.inf
                if near <= m.scenario.operator.release_distance:
                    released.add(rid)
                    release(m, rb, near, here)
    tol = COMPLETION_TOLERANCE * m.ws.cell_size
    for rid in m.order:
        end = moves[rid][1][-1]
        gap = float(np.linalg.norm(m.robots[rid].motion.pos - end))
        if rid not in released and gap > tol:
            raise SimulationError(
                f"robot {rid}'s move to {[round(float(v), 3) for v in end]} did not complete "
                f"by step {m.step}: {gap:.3f} m away, more than {tol:.3f} m (bisimulation broken)"
            )
    for rid in m.order:
        _after_move(m, m.robots[rid], moves[rid], rid in released)
    m.faulted.extend(sorted(released))


def _move_fast(m: MissionState, moves: dict[str, Move]) -> None:
    """:func:`move` for a team in robot mode that records only the decision steps.

    The same LQR law, run on every robot at once (one array operation per simulation
    step instead of one call per robot), and the same abstraction check at every
    simulation step (each sample in the cell left or the cell entered) and at the end
    (the move completed); but the record (``cells``, ``trajectory``) gets only the last
    sample of the move, the one at the decision step. No human path is followed here
    (a robot on one takes :func:`move`), so nothing can be released.
    """
    n = m.scenario.protocol.steps_per_move
    size = m.ws.cell_size
    robots = [m.robots[rid] for rid in m.order]
    pos = np.array([rb.motion.pos for rb in robots], dtype=float).reshape(-1, 2)
    refs = np.array([moves[rid][1] for rid in m.order], dtype=float).reshape(-1, n, 2)
    here_x = np.array([rb.motion.cell[0] for rb in robots])
    here_y = np.array([rb.motion.cell[1] for rb in robots])
    ends = [moves[rb.id][0][-1] if moves[rb.id][0] else rb.motion.cell for rb in robots]
    to_x = np.array([c[0] for c in ends])
    to_y = np.array([c[1] for c in ends])
    gain = m.law.K
    for j in range(n):
        m.step += 1
        pos = pos + m.law.dt * -((pos - refs[:, j]) @ gain.T)
        cx = np.clip(np.floor_divide(pos[:, 0], size).astype(int), 0, m.ws.cols - 1)
        cy = np.clip(np.floor_divide(pos[:, 1], size).astype(int), 0, m.ws.rows - 1)
        bad = ~(((cx == here_x) & (cy == here_y)) | ((cx == to_x) & (cy == to_y)))
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            rid, allowed = m.order[i], {robots[i].motion.cell, *moves[m.order[i]][0]}
            raise SimulationError(
                f"robot {rid} entered cell {[int(cx[i]), int(cy[i])]} at step {m.step}; its "
                f"move named only {sorted(list(c) for c in allowed)} (bisimulation broken)"
            )
    t = m.step * m.scenario.dt
    tol = COMPLETION_TOLERANCE * size
    for i, (rid, rb) in enumerate(zip(m.order, robots, strict=True)):
        rb.motion.pos = pos[i].copy()
        log = m.log.robots[rid]
        log.cells.append([m.step, int(cx[i]), int(cy[i])])
        log.trajectory.append([round(t, 6), float(pos[i, 0]), float(pos[i, 1])])
        end = refs[i, -1]
        gap = float(np.linalg.norm(pos[i] - end))
        if gap > tol:
            raise SimulationError(
                f"robot {rid}'s move to {[round(float(v), 3) for v in end]} did not complete "
                f"by step {m.step}: {gap:.3f} m away, more than {tol:.3f} m (bisimulation broken)"
            )
    for rid in m.order:
        _after_move(m, m.robots[rid], moves[rid], False)


def _reached(m: MissionState, rb: RobotState, end: np.ndarray, s: float) -> bool:
    """Whether the move ended at the human path's point at arc length ``s``."""
    assert rb.motion.human is not None
    point = np.array(rb.motion.human.point_at(s))
    return float(np.linalg.norm(end - point)) <= 1e-9 * max(1.0, m.ws.cell_size)


def _after_move(m: MissionState, rb: RobotState, mv: Move, released: bool) -> None:
    """Update a robot's cell, human path and plan after a move.

    On a human path (or the way back) the robot advances along it whenever its move was the
    path's next stretch, also when that stretch stays inside its cell.
    """
    path, refs = mv
    mo = rb.motion
    size = m.ws.cell_size
    if released:
        mo.cell = m.ws.cell_at((mo.pos[0], mo.pos[1]))
        start_return(m, rb)
        return
    if mo.mode == "human" and mo.human is not None:
        mo.cell = m.ws.cell_at((mo.pos[0], mo.pos[1]))
        ahead = min(mo.human_s + size, mo.human.length)
        if _reached(m, rb, refs[-1], ahead):
            mo.human_s = ahead
        if mo.human_s >= mo.human.length - 1e-9:
            mo.cell = mo.human.cells[-1]
            end_human(m, rb, "human_plan_end", cell=list(mo.cell))
            _back_to_robot(m, rb)
    elif mo.mode == "returning":
        mo.cell = m.ws.cell_at((mo.pos[0], mo.pos[1]))
        back = max(mo.human_s - size, mo.return_s)
        if mo.human is not None and mo.human_s > mo.return_s and _reached(m, rb, refs[-1], back):
            mo.human_s = back
        elif (
            mo.return_cell is not None
            and mo.cell == mo.return_cell
            and (mo.human is None or mo.human_s <= mo.return_s + 1e-9)
            and not path
        ):
            _back_to_robot(m, rb)
        elif path and mo.return_cell == path[-1]:
            mo.cell = mo.return_cell
            _back_to_robot(m, rb)
    else:
        if path:
            mo.cell = path[-1]
        plan = rb.plan.cells
        if plan and plan[0] == mo.cell:  # a move made, or a wait the plan named
            plan.pop(0)
            popped(m, rb)
        group = rb.plan.group
        if group and not any(m.robots[r].plan.cells for r in group):
            dissolve(m, group)
    check_goals(m, rb)
    advance_task(m, rb)


def _back_to_robot(m: MissionState, rb: RobotState) -> None:
    rb.motion.human = None
    m.set_mode(rb, "robot")
    rb.plan.needs_plan = True
