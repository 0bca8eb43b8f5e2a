"""The domain values of a scenario: goals, robots, parameters and the scenario itself.

Plain frozen dataclasses with their defaults, defined here once; the schema
(:mod:`hri_formal.scenario.schema`) and the loader (:mod:`hri_formal.scenario.load`) build
them from YAML, and every algorithm takes them from here.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from hri_formal.core.messages import clip, excerpt
from hri_formal.core.workspace import Cell, Workspace, parse_cell_prop
from hri_formal.errors import ScenarioError
from hri_formal.ltl.ast import TRUE, Formula

__all__ = ["Goal", "Robot", "TrustParams", "OperatorParams", "ProtocolParams", "Scenario"]


@dataclass(frozen=True)
class Goal:
    """A goal: the proposition that marks it and the cells where it holds.

    Attributes
    ----------
    prop : str
        ``x{X}y{Y}`` for a cell goal, or a region name.
    cells : frozenset of Cell
        Where the goal is reached.
    """

    prop: str
    cells: frozenset[Cell]

    @property
    def cell(self) -> Cell | None:
        """The cell of a single-cell goal, else None."""
        return parse_cell_prop(self.prop)

    def to_json(self) -> Any:
        """Return ``[x, y]`` for a cell goal, the region name otherwise."""
        c = self.cell
        return [c[0], c[1]] if c is not None else self.prop


@dataclass(frozen=True)
class Robot:
    """A robot of a scenario.

    Attributes
    ----------
    id : str
    start : Cell
    goals : tuple of Goal
        Goals fixed for this robot (``F goal``).
    final_goals : tuple of Goal
        Final goals fixed for this robot (``F G goal``).
    sensor_range : float
        Metres within which the robot senses obstacles (default: 3 cells).
    comm_range : float
        Metres within which it exchanges maps and plans (default: its sensor range, as in
        the thesis's section 4.5).
    priority : int
        Collision protocol rank: the higher wins; by default robots listed first rank
        higher.
    initial_trust : float
        The operator's trust in the robot at step 0, in [0, 1].
    spec : Formula
        The robot's own LTL task over the labels (a patrol ``G F a & G F b``, a sequence
        ``F (a & F b)``, ...), conjoined to its goals (``true`` when absent).
    spec_text : str or None
        ``spec`` as written in the file.
    """

    id: str
    start: Cell
    goals: tuple[Goal, ...] = ()
    final_goals: tuple[Goal, ...] = ()
    sensor_range: float = 3.0
    comm_range: float = 3.0
    priority: int = 0
    initial_trust: float = 0.5
    spec: Formula = TRUE
    spec_text: str | None = None


@dataclass(frozen=True)
class TrustParams:
    """Coefficients of the trust model (thesis eqs. 4.3, 4.4 and 4.7).

    ``T(k) = A T(k-1) + B1 P_R(k) - B2 P_R(k-1) + C1 P_H(k) - C2 P_H(k-1)
    + D1 F(k) - D2 F(k-1)``, with ``P_R = C_O N_O + C_G N_G`` and ``F = C_H N_H``. The
    defaults make trust grow by 0.02 per obstacle detected and 0.04 per goal reached,
    follow the operator's performance, and drop by 0.2 per fault, kept in [0, 1].
    """

    A: float = 1.0
    B1: float = 0.02
    B2: float = 0.02
    C1: float = 0.05
    C2: float = 0.05
    D1: float = 0.2
    D2: float = 0.2
    C_O: float = 1.0
    C_G: float = 2.0
    C_H: float = -1.0


@dataclass(frozen=True)
class OperatorParams:
    """The simulated human operator.

    Attributes
    ----------
    consent_threshold : float
        Least trust in a robot for the operator to plan its path.
    tau : float
        Sensitivity of the utilization ratio (eq. 4.5), in decision steps.
    release_distance : float
        The robot drops a human plan when it comes this close to a true obstacle (metres).
    clearance : float
        Clearance the operator keeps from known obstacles at full performance (metres);
        it scales with the operator's performance :math:`P_H`.
    min_gain : int
        Least number of moves a human path must save for the robot to ask for one.
    response_budget : int
        Simulation steps the operator has to answer a request; a request unanswered after
        them counts as declined (the mission never waits for a person).
    model : str
        The simulated operator: ``human`` (seeded reaction delays, path noise and
        occasional declines, below; the run's ``seed`` drives them) or ``ideal`` (answers
        at once, exactly, always consenting above the threshold).
    reaction_time, reaction_spread : float
        Mean and standard deviation (seconds) of the human model's delay before answering a
        consent request (log-normal).
    path_time, path_spread : float
        Mean and standard deviation (seconds) of the time it takes to draw a path
        (log-normal).
    path_noise : float
        Largest displacement of a drawn path's inner points, as a fraction of the path's
        clearance (0 to 1): the hand is unsteady but stays within the clearance.
    decline_rate : float
        Probability that the human model declines a consent it would give.
    """

    consent_threshold: float = 0.6
    tau: float = 50.0
    release_distance: float = 0.15
    clearance: float = 0.3
    min_gain: int = 2
    response_budget: int = 200
    model: str = "human"
    reaction_time: float = 1.0
    reaction_spread: float = 0.5
    path_time: float = 2.0
    path_spread: float = 1.0
    path_noise: float = 0.5
    decline_rate: float = 0.05


@dataclass(frozen=True)
class ProtocolParams:
    """The collision avoidance protocol and the mission loop.

    Attributes
    ----------
    min_separation : float
        Least distance between two robots in continuous space (metres; default half a cell).
    wait_bound : int
        Decision steps a robot may wait on the same conflict before the supervisor steps in.
    replan_bound : int
        Replans for the same conflict before the supervisor steps in.
    local_margin : int
        Margin in cells of the local sub-space a robot plans over.
    steps_per_move : int
        Simulation steps of one move between cell midpoints.
    planning_rounds : int
        How many planning orders to try when several robots plan in one step and some find
        no plan around the others' (each new order puts those robots first).
    lookahead : int
        Cells of its plan, after the coming move, that a robot shows the others (the
        head-on check) and that a robot replanning around it avoids; a robot on a human
        path claims its cell for ``lookahead + 2`` steps.
    retry_after : int
        Decision steps a robot that found no plan waits before it tries again.
    blocked_patience : int or None
        Decision steps a robot blocked by a robot that does not leave its cell waits
        before it replans around it (None: ``max(2, wait_bound // 2)``, see
        :attr:`patience`); it replans at once when the blocking robot has nothing left to do.
    conflict_limit : int
        Most robots of one conflict handed to the supervisor (the robot that cannot go,
        those it gives way to, and so on).
    supervisor_reach : int
        The supervisor's joint plan takes each moving robot this many free cells along its
        own plan (or to its end); a robot with no move left keeps its cell.
    supervisor_margins : tuple of int
        Margins in cells, added to ``local_margin``, of the local sub-spaces the supervisor
        plans over, tried in order until a joint plan fits.
    supervisor_full_map : int
        Conflicts of at most this many robots are also planned over the whole map when no
        sub-space fits (the product of more robots' maps is too large to search in time).
    supervisor_timeout : float
        Time limit of the supervisor's joint plan, seconds (never more than the mission's
        model-checker time limit).
    improve_queries : int
        Single-agent model-checker queries the improvement of the team's joint plan
        (:mod:`hri_formal.mission.improve`, large-neighbourhood search) may make after each
        planning round in which robots planned around each other; 0 (the default) turns it
        off. A number of queries, not a time: the same scenario gives the same plans.
    """

    min_separation: float = 0.5
    wait_bound: int = 6
    replan_bound: int = 3
    local_margin: int = 2
    steps_per_move: int = 10
    planning_rounds: int = 3
    lookahead: int = 3
    retry_after: int = 5
    blocked_patience: int | None = None
    conflict_limit: int = 4
    supervisor_reach: int = 6
    supervisor_margins: tuple[int, ...] = (1, 4)
    supervisor_full_map: int = 2
    supervisor_timeout: float = 20.0
    improve_queries: int = 0

    @property
    def patience(self) -> int:
        """The decision steps a blocked robot waits before replanning (``blocked_patience``)."""
        if self.blocked_patience is not None:
            return self.blocked_patience
        return max(2, self.wait_bound // 2)


@dataclass(frozen=True)
class Scenario:
    """A validated scenario.

    Attributes
    ----------
    name : str
    workspace : Workspace
    robots : tuple of Robot
    goals, final_goals : tuple of Goal
        Team goals, each to be reached (or finally kept) by one robot.
    assignment : mapping of robot id to tuple of Goal, optional
        Which robot takes which team goals (team goals and final goals alike).
    spec : Formula
        Extra specification conjoined to every robot's (``true`` when absent).
    spec_text : str or None
        ``spec`` as written in the file.
    connectivity : int
        4 or 8.
    seed : int
    source : str
        The file the scenario came from (or ``<dict>``).
    obstacles_known : bool
        Whether the robots know every obstacle at the start (the mission loop).
    trust, operator, protocol : TrustParams, OperatorParams, ProtocolParams
    max_steps : int
        Simulation steps after which a mission stops.
    dt : float
        Simulation time step, seconds.
    horizon : int or None
        Loop repetitions after which a robot's recurrent task (a patrol) counts as done
        in a mission (None: it patrols until ``max_steps``).
    """

    name: str
    workspace: Workspace
    robots: tuple[Robot, ...]
    goals: tuple[Goal, ...] = ()
    final_goals: tuple[Goal, ...] = ()
    assignment: Mapping[str, tuple[Goal, ...]] | None = None
    spec: Formula = TRUE
    spec_text: str | None = None
    connectivity: int = 4
    seed: int = 0
    source: str = "<dict>"
    description: str = ""
    obstacles_known: bool = False
    trust: TrustParams = TrustParams()
    operator: OperatorParams = OperatorParams()
    protocol: ProtocolParams = ProtocolParams()
    max_steps: int = 5000
    dt: float = 0.1
    horizon: int | None = None
    raw: Mapping[str, Any] = field(default_factory=dict, repr=False)

    def robot(self, robot_id: str) -> Robot:
        """Return the robot named ``robot_id``.

        Raises
        ------
        ScenarioError
            If no robot has that id.
        """
        for r in self.robots:
            if r.id == robot_id:
                return r
        ids = ", ".join(r.id for r in self.robots)
        raise ScenarioError(
            f"no robot {excerpt(robot_id, 40)} (robots: {clip(ids, 300)})", self.source, "robots"
        )
