"""Anytime improvement of the team's plans by large-neighbourhood search (LNS).

After a planning round in which robots planned around each other in priority order
(prioritized planning, :func:`hri_formal.mission.replanning.plan_round`), the joint plan
of those robots is often far from the least sum of costs: each robot took *an*
earliest-arriving plan around the robots before it. This module improves it within a
deterministic budget of single-agent model-checker queries
(``protocol.improve_queries``):

1. choose a *neighbourhood* of a few robots (:data:`NEIGHBOURHOOD` of them): the most
   delayed robot and the robots a space-time random walk in its improvement cone meets
   (``agent``), the robots using one bottleneck cell in a time window (``door``), or
   robots at random (``random``); the kind is chosen adaptively, by the gains each kind
   has brought;
2. replan its robots one by one, in random order, each with the model checker around
   every other robot's current plan as reservations (the resident grid query of
   :func:`hri_formal.checker.nusmv.grid_path`, the question
   :func:`hri_formal.planning.single.plan` asks with ``as_data=True``);
3. keep the new plans if their sum of costs is not worse, else restore the old ones.

Three savers spend fewer queries for the same search: a replan stops once its partial
cost plus the shortest distances of the robots still to plan exceeds the old cost
(*LB-abort*); a robot whose old plan is still valid and cannot get better (no delay, or no
cell the other members free lets it arrive earlier: the *cone* test) keeps it without a
query, and a query that answers worse than a still-valid old plan is dropped (*reuse*).

Every candidate plan comes from NuSMV and is checked before it is used: by the
independent LTL evaluator (:func:`hri_formal.planning.single.verify_plan`) and against the
reservations of the other robots. The improved joint plan replaces the old one only after
every changed robot's plan has been checked against the plans of all the others with
:func:`hri_formal.core.reservations.violations` (vertex, swap and parking conflicts). The
sum of costs never gets worse, and every random choice is drawn from a generator seeded
by the mission's seed and decision step: the same scenario gives the same plans.
"""

from __future__ import annotations

import dataclasses
import random
from collections.abc import Generator, Sequence
from dataclasses import dataclass, field
from typing import Any, cast

from hri_formal.checker import nusmv
from hri_formal.checker.nusmv import GridQuery
from hri_formal.core.reservations import from_paths, violations
from hri_formal.core.transition import TransitionSystem, distances
from hri_formal.core.workspace import Cell
from hri_formal.errors import PlanVerificationError
from hri_formal.ltl.ast import Formula
from hri_formal.mission.goals import settled
from hri_formal.mission.knowledge import in_range, known_of
from hri_formal.mission.state import MissionState, RobotState
from hri_formal.planning.grid_data import data_parts, query_for, resident_model
from hri_formal.planning.single import Plan, verify_plan

__all__ = ["NEIGHBOURHOOD", "KINDS", "Improvement", "improvable", "improve_plans", "improve"]

NEIGHBOURHOOD = 4
"""Robots replanned together in one step of the search."""

KINDS = ("agent", "door", "random")
"""The kinds of neighbourhood, chosen adaptively."""

IDLE_LIMIT = 200
"""Neighbourhoods in a row that need no query after which the search stops early."""

Path = tuple[Cell, ...]


@dataclass(frozen=True)
class Improvement:
    """What the improvement of one planning round did.

    Attributes
    ----------
    paths : dict of str to tuple of Cell
        Each improvable robot's timed path from its cell now (step 0), after the search;
        the robot stays in its last cell afterwards.
    changed : tuple of str
        The robots whose path changed, in the mission's order.
    queries : int
        Single-agent model-checker queries made (at most the budget).
    neighbourhoods : int
        Neighbourhoods tried.
    cost_before, cost_after : int
        Sum of costs (each robot's arrival step) of the improvable robots before and after.
    """

    paths: dict[str, Path]
    changed: tuple[str, ...]
    queries: int
    neighbourhoods: int
    cost_before: int
    cost_after: int


@dataclass
class _Robot:
    """One improvable robot: its question to the model checker and its distances."""

    rid: str
    ts: TransitionSystem
    spec: Formula
    base: GridQuery  # the question without reservations
    to_goal: dict[Cell, int]  # fewest moves to a final cell, over the allowed cells
    from_start: dict[Cell, int] | None = None  # filled when the cone test needs it

    @property
    def start(self) -> Cell:
        return self.base.start

    @property
    def bound(self) -> int:
        """The least arrival step (the shortest distance to a final cell)."""
        return self.to_goal[self.start]


@dataclass
class _Table:
    """Reservations of every robot's current path, kept up to date path by path.

    The same claims as :func:`hri_formal.core.reservations.from_paths` (steps from 1 on,
    moves for the swap check, the last cell from the arrival step on for ever), indexed
    for adding and removing one path at a time. Each claim names its owner, so that a
    *view* can leave some owners out (a neighbourhood's own old paths while it replans).
    """

    occ: dict[tuple[Cell, int], list[int]] = field(default_factory=dict)
    moves: dict[tuple[Cell, Cell, int], list[int]] = field(default_factory=dict)
    park: dict[Cell, list[tuple[int, int]]] = field(default_factory=dict)
    times: dict[Cell, dict[int, list[int]]] = field(default_factory=dict)
    claims: dict[int, tuple[tuple[Cell, ...], bool]] = field(default_factory=dict)

    def add(self, who: int, path: Sequence[Cell], parked: bool = True) -> None:
        """Claim ``path`` for ``who`` (parked: its last cell from its arrival on)."""
        self.claims[who] = (tuple(path), parked)
        end = _arrival(path) if parked else len(path)
        for k in range(1, len(path)):
            if k < end:
                self.occ.setdefault((path[k], k), []).append(who)
                self.times.setdefault(path[k], {}).setdefault(k, []).append(who)
            if path[k] != path[k - 1]:
                self.moves.setdefault((path[k], path[k - 1], k - 1), []).append(who)
        if parked:
            self.park.setdefault(path[-1], []).append((max(end, 1), who))

    def remove(self, who: int, path: Sequence[Cell], parked: bool = True) -> None:
        """Drop the claims :meth:`add` made for the same ``who`` and ``path``."""
        del self.claims[who]
        end = _arrival(path) if parked else len(path)
        for k in range(1, len(path)):
            if k < end:
                _drop(self.occ, (path[k], k), who)
                _drop(self.times[path[k]], k, who)
            if path[k] != path[k - 1]:
                _drop(self.moves, (path[k], path[k - 1], k - 1), who)
        if parked:
            _drop(self.park, path[-1], (max(end, 1), who))

    def parked_from(self, cell: Cell, skip: frozenset[int] = frozenset()) -> float:
        """Return the first step from which some owner not in ``skip`` stays in ``cell``."""
        ps = [k for k, w in self.park.get(cell, ()) if w not in skip]
        return min(ps) if ps else float("inf")

    def who(self, cell: Cell, k: int) -> list[int]:
        """Return the owners in ``cell`` at step ``k``."""
        out = list(self.occ.get((cell, k), ()))
        out += [w for s, w in self.park.get(cell, ()) if s <= k]
        return out

    def keeps(self, path: Sequence[Cell], skip: frozenset[int] = frozenset()) -> bool:
        """Whether ``path`` (parked at its end) keeps the claims of the owners not in ``skip``.

        The checks of :func:`~hri_formal.core.reservations.violations`: no cell taken at
        its step, no swap, and no other robot in its last cell after it arrives.
        """
        for k in range(1, len(path)):
            c = path[k]
            if any(w not in skip for w in self.occ.get((c, k), ())):
                return False
            if self.parked_from(c, skip) <= k:
                return False
            if c != path[k - 1] and any(
                w not in skip for w in self.moves.get((path[k - 1], c, k - 1), ())
            ):
                return False
        end, last = len(path) - 1, path[-1]
        if self.parked_from(last, skip) != float("inf"):
            return False
        slot = self.times.get(last, {})
        return all(k <= end or all(w in skip for w in ws) for k, ws in slot.items())

    def query(self, base: GridQuery, skip: frozenset[int] = frozenset()) -> GridQuery:
        """Return ``base`` with the claims of the owners not in ``skip``.

        The question :func:`~hri_formal.planning.grid_data.query_for` makes of the
        reservations ``from_paths`` gives for the same paths.
        """
        gone_occ: set[tuple[Cell, int]] = set()
        gone_moves: set[tuple[Cell, Cell, int]] = set()
        for w in skip:
            path, parked_flag = self.claims[w]
            end = _arrival(path) if parked_flag else len(path)
            for k in range(1, len(path)):
                if k < end and all(o in skip for o in self.occ[(path[k], k)]):
                    gone_occ.add((path[k], k))
                mv = (path[k], path[k - 1], k - 1)
                if path[k] != path[k - 1] and all(o in skip for o in self.moves[mv]):
                    gone_moves.add(mv)
        parked: dict[Cell, int] = {}
        for c, ps in self.park.items():
            ks = [k for k, w in ps if w not in skip]
            if ks:
                parked[c] = min(ks)
        big = 1 << 30
        taken = [ck for ck in self.occ if ck not in gone_occ and ck[1] < parked.get(ck[0], big)]
        moves = [mv for mv in self.moves if mv not in gone_moves]
        last: dict[Cell, int] = {}
        for c, k in taken:
            if c not in parked and k > last.get(c, -1):
                last[c] = k
        horizon = max(
            1,
            max(parked.values(), default=0),
            max((k + 1 for _c, k in taken), default=0),
            max((k + 1 for _a, _b, k in moves), default=0),
        )
        return dataclasses.replace(
            base,
            taken=tuple(taken),
            parked=tuple(parked.items()),
            last=tuple(last.items()),
            moves=tuple(moves),
            horizon=horizon,
        )


def _drop(table: dict[Any, list[Any]], key: Any, item: object) -> None:
    items = table[key]
    items.remove(item)
    if not items:
        del table[key]


def _arrival(path: Sequence[Cell]) -> int:
    """Return the step from which a path stays in its last cell (as ``from_paths`` parks it)."""
    end = len(path) - 1
    while end > 0 and path[end - 1] == path[-1]:
        end -= 1
    return end


def _distances(
    ts: TransitionSystem, sources: Sequence[Cell], allowed: frozenset[Cell]
) -> dict[Cell, int]:
    """Return the fewest moves from ``sources`` to every allowed cell (moves are reversible)."""
    return cast("dict[Cell, int]", distances(ts, sources, allowed))


def improvable(m: MissionState) -> list[str]:
    """Return the robots whose joint plan the improvement may change, in the mission's order.

    Those in robot mode with a plan made around the others (or settled in their final
    goals), no task and no joint plan, whose remaining specification is a final-goal one
    that the resident grid query answers (:func:`~hri_formal.planning.grid_data.data_parts`:
    no reach goal left), all on one grid and each in communication range of the others.
    """
    from hri_formal.mission.replanning import spec_for  # replanning calls this module

    out: list[str] = []
    grid = None
    for rid in m.order:
        rb = m.robots[rid]
        ps = rb.plan
        if rb.motion.mode != "robot" or rb.task is not None or ps.group or ps.needs_plan:
            continue
        if not ps.around_others or not (ps.cells or settled(m, rb)):
            continue
        ts = m.maps.grid(known_of(m, rb), rb.motion.cell)
        if data_parts(ts, spec_for(m, rb)) is None:
            continue
        if grid is None:
            grid = ts.grid
        if ts.grid != grid or not all(in_range(m, rid, o) for o in out):
            continue
        out.append(rid)
    return out


def _robot(m: MissionState, rb: RobotState) -> _Robot:
    from hri_formal.mission.replanning import spec_for

    ts = m.maps.grid(known_of(m, rb), rb.motion.cell)
    spec = spec_for(m, rb)
    parts = data_parts(ts, spec)
    assert parts is not None
    base = query_for(ts, parts)
    allowed = frozenset(ts.graph.nodes) - frozenset(base.forbidden)
    return _Robot(rb.id, ts, spec, base, _distances(ts, base.final, allowed))


def _fixed_claims(m: MissionState, ids: set[str]) -> list[tuple[list[Cell], bool]]:
    """Return the claims of the robots not improved (as ``reservations_for`` makes them).

    A robot in robot mode claims its plan and then its cell for ever; any other, its cell
    for ``protocol.lookahead + 2`` steps. Robots out of range are claimed too.
    """
    out = []
    for oid in m.order:
        o = m.robots[oid]
        if oid in ids:
            continue
        if o.motion.mode != "robot":
            out.append(([o.motion.cell] * (m.scenario.protocol.lookahead + 2), False))
        else:
            out.append(([o.motion.cell, *o.plan.cells], True))
    return out


class _Search:
    """The state of one improvement: paths, reservations, budget and the random choices.

    Two disjoint neighbourhoods are replanned side by side, their queries asked two at a
    time (:func:`hri_formal.checker.nusmv.grid_paths`, one resident worker each). While
    they replan, both the old and the new paths of each stay claimed, and each plans
    around the other's old and new paths: whichever of the two is kept, or both, the
    joint plan has no conflict. The answers to two queries asked together did not see
    each other: the second is checked against the first and asked again if they meet.
    """

    def __init__(
        self,
        robots: list[_Robot],
        paths: list[Path],
        fixed: list[tuple[list[Cell], bool]],
        budget: int,
        seed: str,
        timeout: float | None,
    ):
        self.robots, self.paths, self.budget, self.timeout = robots, paths, budget, timeout
        self.rng = random.Random(seed)
        self.queries = self.tried = 0
        self.table = _Table()
        n = len(robots)
        for j, (path, parked) in enumerate(fixed):
            self.table.add(n + j, path, parked)
        for i, p in enumerate(paths):
            self.table.add(i, p)
        self.weights = [1.0] * len(KINDS)
        self.tabu: set[int] = set()
        self.model = resident_model(robots[0].ts.grid) if robots else None
        self.doors = self._bottlenecks()

    def cost(self, i: int) -> int:
        return len(self.paths[i]) - 1

    def delay(self, i: int) -> int:
        return self.cost(i) - self.robots[i].bound

    # --- neighbourhoods -------------------------------------------------------------

    def _bottlenecks(self) -> list[Cell]:
        """Return the cells with exactly two neighbours, opposite each other (doors)."""
        if not self.robots:
            return []
        r0 = self.robots[0]
        out = []
        for c in sorted(r0.to_goal):
            nb = [n for n in r0.ts.graph.succ[c] if n != c and n in r0.to_goal]
            if len(nb) == 2 and (nb[0][0] == nb[1][0] or nb[0][1] == nb[1][1]):
                out.append(c)
        return out

    def _agent(self) -> list[int]:
        """Return the most delayed robot (not tabu) and robots a walk in its cone meets."""
        n = len(self.robots)
        cand = [(self.delay(i), i) for i in range(n) if i not in self.tabu and self.delay(i) > 0]
        if not cand:
            self.tabu.clear()
            return []
        a = max(cand)[1]
        self.tabu.add(a)
        chosen = [a]
        h, p = self.robots[a].to_goal, self.paths[a]
        end = len(p) - 1
        succ = self.robots[a].ts.graph.succ
        for _ in range(10 * NEIGHBOURHOOD):
            if len(chosen) >= NEIGHBOURHOOD or end < 1:
                break
            t = self.rng.randrange(end)
            c = p[t]
            for _step in range(end):
                opts = sorted(x for x in succ[c] if x in h and t + 1 + h[x] < end)
                if not opts:
                    break
                c = self.rng.choice(opts)
                t += 1
                for x in sorted(self.table.who(c, t)):
                    if 0 <= x < n and x not in chosen:
                        chosen.append(x)
                if len(chosen) >= NEIGHBOURHOOD:
                    break
        return chosen[:NEIGHBOURHOOD]

    def _door(self) -> list[int]:
        """Return the robots using one bottleneck cell (and cells near it) near one time."""
        if not self.doors:
            return []
        table, n = self.table, len(self.robots)
        weights = [len(table.times.get(b, ())) + 5 * (b in table.park) + 0.1 for b in self.doors]
        b = self.rng.choices(self.doors, weights)[0]
        uses = sorted(table.times.get(b, {}))
        uses += [k for k, _ in table.park.get(b, ())]
        if not uses:
            return []
        t0 = self.rng.choice(uses)
        score: dict[int, int] = {}
        for (c, k), who in table.occ.items():
            d = abs(c[0] - b[0]) + abs(c[1] - b[1])
            if d <= 2:
                for w in who:
                    if 0 <= w < n:
                        score[w] = min(score.get(w, 1 << 30), abs(k - t0) + d)
        return [w for w, _ in sorted(score.items(), key=lambda x: (x[1], x[0]))][:NEIGHBOURHOOD]

    def _random(self) -> list[int]:
        return self.rng.sample(range(len(self.robots)), min(NEIGHBOURHOOD, len(self.robots)))

    def _choose(self, avoid: set[int]) -> tuple[int, list[int]]:
        """Return a kind of neighbourhood (adaptively) and its robots, none in ``avoid``."""
        k = self.rng.choices(range(len(KINDS)), self.weights)[0]
        members = [self._agent, self._door, self._random][k]()
        return k, [i for i in members if i not in avoid]

    # --- replanning -----------------------------------------------------------------

    def _may_improve(self, i: int, members: list[int], old: dict[int, Path]) -> bool:
        """Whether freeing the other members' old paths could let ``i`` arrive earlier."""
        r = self.robots[i]
        if r.from_start is None:
            r.from_start = _distances(r.ts, [r.start], frozenset(r.to_goal))
        ds, h, end = r.from_start, r.to_goal, self.cost(i)
        far = 1 << 30
        for j in members:
            if j == i:
                continue
            p = old[j]
            for t, c in enumerate(p[:-1]):
                if ds.get(c, far) <= t and t + h.get(c, far) < end:
                    return True
            c = p[-1]
            if max(len(p) - 1, ds.get(c, far)) + h.get(c, far) < end:
                return True
        return False

    def _answer(
        self,
        i: int,
        found: bool,
        states: Sequence[dict[str, str]],
        seconds: float,
        skip: frozenset[int],
    ) -> Path | None:
        """Return the model checker's path for ``i``, verified, or None if it breaks a claim.

        Raises
        ------
        PlanVerificationError
            When the path does not satisfy the robot's specification (a bug).
        """
        if not found:
            return None
        assert self.model is not None
        r = self.robots[i]
        path = tuple(cast(Cell, self.model.decode(s)) for s in states)
        verify_plan(r.ts, Plan(path, len(path) - 1, "timed", r.spec, seconds, self.model))
        return path if self.table.keeps(path, skip) else None

    def _replan(self, members: list[int]) -> Generator[int, Path | None, int]:
        """Replan ``members`` in random order (a coroutine).

        Yields the robot it needs a query for, and receives its path (None: no path);
        returns the gain kept (-1 when the neighbourhood is given up). The old paths stay
        claimed (owners ``i``) and the new ones are claimed as owners ``-1 - i`` until
        :meth:`_settle`.
        """
        skip = frozenset(members)
        old = {i: self.paths[i] for i in members}
        old_cost = sum(len(p) - 1 for p in old.values())
        order = list(members)
        self.rng.shuffle(order)
        new: dict[int, Path] = {}
        cost = 0
        ok = True
        for n_done, i in enumerate(order):
            r = self.robots[i]
            valid = self.table.keeps(old[i], skip)
            p: Path | None
            if valid and (len(old[i]) - 1 == r.bound or not self._may_improve(i, members, old)):
                p = old[i]  # it cannot get better: no query
            else:
                try:
                    p = yield i
                except _OutOfBudget:
                    ok = False
                    break
                if valid and (p is None or len(p) > len(old[i])):
                    p = old[i]  # the answer is worse than the old plan, still valid
            if p is None:
                ok = False
                break
            new[i] = p
            self.table.add(-1 - i, p)
            cost += len(p) - 1
            rest = sum(self.robots[j].bound for j in order[n_done + 1 :])
            if cost + rest > old_cost:  # LB-abort: this replan cannot be kept
                ok = False
                break
        self._settle(members, old, new, ok)
        return old_cost - cost if ok else -1

    def _settle(
        self, members: list[int], old: dict[int, Path], new: dict[int, Path], keep: bool
    ) -> None:
        """Keep the new paths (all members planned) or the old ones."""
        for i, p in new.items():
            self.table.remove(-1 - i, p)
        if keep:
            for i in members:
                self.table.remove(i, old[i])
                self.paths[i] = new[i]
                self.table.add(i, new[i])

    def _ask(self, asks: list[tuple[int, frozenset[int]]]) -> list[Path | None]:
        """Ask the model checker for each robot's earliest plan in its view, side by side."""
        assert self.model is not None
        self.queries += len(asks)
        queries = [self.table.query(self.robots[i].base, skip) for i, skip in asks]
        if len(queries) == 1:
            results = [nusmv.grid_path(self.model.text, queries[0], self.timeout)]
        else:
            results = nusmv.grid_paths(self.model.text, queries, self.timeout, workers=2)
        return [
            self._answer(i, res.found, res.states, res.seconds, skip)
            for (i, skip), res in zip(asks, results, strict=True)
        ]

    def pair(self) -> None:
        """Replan two disjoint neighbourhoods side by side (one when the second is empty)."""
        runs: list[tuple[int, list[int], Generator[int, Path | None, int]]] = []
        busy: set[int] = set()
        for _ in range(2):
            kind, members = self._choose(busy)
            if len(members) >= 2:
                busy.update(members)
                runs.append((kind, members, self._replan(members)))
        self.tried += len(runs)
        pending: dict[int, int | None] = {}
        gains: dict[int, int] = {}
        for j, (_k, _m, gen) in enumerate(runs):
            self._advance(j, gen, None, pending, gains, first=True)
        while pending:
            jobs = sorted(j for j, i in pending.items() if i is not None)
            if self.queries + len(jobs) > self.budget:
                for j in jobs:  # out of budget: give these up
                    self._advance(j, runs[j][2], None, pending, gains, stop=True)
                continue
            answers = self._ask([(cast(int, pending[j]), frozenset(runs[j][1])) for j in jobs])
            for n_j, (j, p) in enumerate(zip(jobs, answers, strict=True)):
                i = cast(int, pending[j])
                skip = frozenset(runs[j][1])
                if p is not None and n_j > 0 and not self.table.keeps(p, skip):
                    p = None  # it meets the path answered with it: ask again, alone
                    if self.queries < self.budget:
                        p = self._ask([(i, skip)])[0]
                self._advance(j, runs[j][2], p, pending, gains)
        for j, (k, members, _gen) in enumerate(runs):
            gain = max(gains.get(j, 0), 0)
            self.weights[k] = 0.9 * self.weights[k] + 0.1 * max(gain / len(members), 0.02)

    @staticmethod
    def _advance(
        j: int,
        gen: Generator[int, Path | None, int],
        answer: Path | None,
        pending: dict[int, int | None],
        gains: dict[int, int],
        first: bool = False,
        stop: bool = False,
    ) -> None:
        """Send ``answer`` to run ``j`` and note its next request, or its gain when done."""
        try:
            if stop:
                gen.throw(_OutOfBudget)
            pending[j] = next(gen) if first else gen.send(answer)
        except StopIteration as done:
            pending.pop(j, None)
            gains[j] = done.value
        except _OutOfBudget:
            pending.pop(j, None)
            gains[j] = -1


class _OutOfBudget(Exception):
    """Thrown into a replan when the budget cannot pay for its next query."""


def _check_joint(
    paths: dict[str, Path], changed: list[str], fixed: list[tuple[list[Cell], bool]]
) -> None:
    """Check every changed path against all the other claims (``violations``); raise if any."""
    others_fixed = [p for p, _ in fixed]
    flags = [f for _, f in fixed]
    for rid in changed:
        others = [list(p) for o, p in paths.items() if o != rid]
        res = from_paths(others + others_fixed, [True] * len(others) + flags)
        broken = violations(paths[rid], res)
        if broken:
            raise PlanVerificationError(f"improved plan of {rid}: {'; '.join(broken)}")


def improve(m: MissionState, budget: int) -> Improvement:
    """Improve the joint plan of the :func:`improvable` robots with at most ``budget`` queries.

    Parameters
    ----------
    m : MissionState
    budget : int
        Most single-agent model-checker queries.

    Returns
    -------
    Improvement
        The robots' plans are not changed here (see :func:`improve_plans`).

    Raises
    ------
    PlanVerificationError
        When a plan of the model checker, or the joint plan, breaks a check (a bug).
    """
    robots = [_robot(m, m.robots[rid]) for rid in improvable(m)]
    robots = [r for r in robots if r.start in r.to_goal]  # not stopped in a blocked cell
    ids = [r.rid for r in robots]
    paths: list[Path] = [(m.robots[r].motion.cell, *m.robots[r].plan.cells) for r in ids]
    fixed = _fixed_claims(m, set(ids))
    before = sum(len(p) - 1 for p in paths)
    search = _Search(robots, list(paths), fixed, budget, f"improve {m.seed} {m.k}", m.timeout)
    if len(robots) >= 2:
        idle = 0  # neighbourhoods in a row that asked nothing
        while search.queries < budget and idle < IDLE_LIMIT:
            q = search.queries
            search.pair()
            idle = idle + 1 if search.queries == q else 0
    new = dict(zip(ids, search.paths, strict=True))
    changed = [rid for rid, p in zip(ids, paths, strict=True) if new[rid] != p]
    _check_joint(new, changed, fixed)
    after = sum(len(p) - 1 for p in search.paths)
    if after > before:
        raise PlanVerificationError(
            f"the improvement made the sum of costs worse ({before} -> {after})"
        )
    return Improvement(new, tuple(changed), search.queries, search.tried, before, after)


def improve_plans(m: MissionState) -> Improvement | None:
    """Run :func:`improve` with ``protocol.improve_queries`` and apply its plans.

    Does nothing (returns None) when the budget is 0 or fewer than two robots are
    improvable. The robots whose plan changed follow it from now on; an ``improve``
    event records the queries, the sums of costs and the new plans.
    """
    budget = m.scenario.protocol.improve_queries
    if budget <= 0:
        return None
    out = improve(m, budget)
    if len(out.paths) < 2:
        return None
    for rid in out.changed:
        m.robots[rid].plan.cells = list(out.paths[rid][1:])
    m.event(
        None,
        "improve",
        robots=len(out.paths),
        queries=out.queries,
        neighbourhoods=out.neighbourhoods,
        cost_before=out.cost_before,
        cost_after=out.cost_after,
        plans={rid: [list(c) for c in out.paths[rid][1:]] for rid in out.changed},
    )
    return out
