"""Builders and recognisers for the specification pattern of the thesis (eq. 4.2).

.. math::

    \\varphi = \\bigwedge_{j \\in Goals} \\Diamond \\pi_j
        \\wedge \\bigwedge_{j \\in Final} \\Diamond\\Box \\pi_j
        \\wedge \\bigwedge_{j \\in Obs} \\Box \\neg \\pi_j
        \\wedge \\bigwedge_{i=1}^{N} \\Box(\\pi_i^c \\wedge \\pi_i^o \\rightarrow \\neg \\pi_i^u)

:func:`reach_avoid_parts` recognises the single-robot part of this pattern (reach, final
goals, invariants, an initial condition) in an arbitrary formula, which is what the
shortest-plan encoding needs.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from hri_formal.ltl.ast import (
    TRUE,
    And,
    Finally,
    Formula,
    Globally,
    Implies,
    Not,
    Prop,
    conj,
)

__all__ = [
    "reach",
    "final",
    "avoid",
    "collision_avoidance",
    "mission_spec",
    "ReachAvoid",
    "reach_avoid_parts",
]


def _prop(p: str | Formula) -> Formula:
    return Prop(p) if isinstance(p, str) else p


def reach(goals: Iterable[str | Formula]) -> Formula:
    """Return ``F g1 & F g2 & ...``: every goal is visited at some step."""
    return conj(Finally(_prop(g)) for g in goals)


def final(goals: Iterable[str | Formula]) -> Formula:
    """Return ``F G g1 & ...``: from some step on, the robot stays in every final goal."""
    return conj(Finally(Globally(_prop(g))) for g in goals)


def avoid(regions: Iterable[str | Formula]) -> Formula:
    """Return ``G !o1 & G !o2 & ...``: the robot never enters any of the regions."""
    return conj(Globally(Not(_prop(o))) for o in regions)


def collision_avoidance(
    communication: str | Formula, observation: str | Formula, control: str | Formula
) -> Formula:
    """Return ``G (c & o -> !u)``, the robot collision avoidance term of eq. 4.2.

    Parameters
    ----------
    communication, observation, control : str or Formula
        The propositions :math:`\\pi^c_i` (another robot within range), :math:`\\pi^o_i`
        (an imminent collision observed in the exchanged plans) and :math:`\\pi^u_i` (the
        nominal LQR law is running; false means wait or replan).
    """
    c, o, u = _prop(communication), _prop(observation), _prop(control)
    return Globally(Implies(conj([c, o]), Not(u)))


def mission_spec(
    goals: Iterable[str | Formula] = (),
    final_goals: Iterable[str | Formula] = (),
    obstacles: Iterable[str | Formula] = (),
    collision_terms: Iterable[Formula] = (),
    extra: Formula = TRUE,
) -> Formula:
    """Return the specification of eq. 4.2 as one conjunction.

    Parameters
    ----------
    goals : iterable
        Propositions of the goals to reach (``F g``).
    final_goals : iterable
        Propositions of the final goals (``F G g``).
    obstacles : iterable
        Propositions to avoid (``G !o``).
    collision_terms : iterable of Formula
        Collision avoidance terms, see :func:`collision_avoidance`.
    extra : Formula
        Any further conjunct.
    """
    return conj([reach(goals), final(final_goals), avoid(obstacles), conj(collision_terms), extra])


@dataclass(frozen=True)
class ReachAvoid:
    """The parts of a reach / avoid / final-goal specification.

    The specification is ``init & G inv_1 & ... & F r_1 & ... & F G f_1 & ...`` where every
    part is propositional.

    Attributes
    ----------
    initial : Formula
        Must hold at the first step.
    invariants : tuple of Formula
        Must hold at every step (``G p``).
    reach : tuple of Formula
        Must each hold at some step (``F p``).
    final : tuple of Formula
        Must hold at every step from some step on (``F G p``).
    """

    initial: Formula
    invariants: tuple[Formula, ...]
    reach: tuple[Formula, ...]
    final: tuple[Formula, ...]


def reach_avoid_parts(formula: Formula) -> ReachAvoid | None:
    """Split ``formula`` into reach / avoid / final-goal parts, or return None.

    Parameters
    ----------
    formula : Formula
        Any LTL formula.

    Returns
    -------
    ReachAvoid or None
        The parts, when ``formula`` is a conjunction of propositional formulas, ``G p``,
        ``F p`` and ``F G p`` (repeats such as ``G G p`` allowed) with ``p``
        propositional; None otherwise.

    Examples
    --------
    >>> from hri_formal.ltl import parse
    >>> parts = reach_avoid_parts(parse("F a & F G b & G !c"))
    >>> [str(p) for p in parts.reach], [str(p) for p in parts.final]
    (['a'], ['b'])
    """
    conjuncts = formula.args if isinstance(formula, And) else (formula,)
    initial: list[Formula] = []
    invariants: list[Formula] = []
    reaches: list[Formula] = []
    finals: list[Formula] = []
    for c in conjuncts:
        if c.is_propositional():
            initial.append(c)
            continue
        core, wrappers = c, []
        while isinstance(core, (Finally, Globally)):
            wrappers.append(type(core))
            core = core.arg
        if not core.is_propositional() or not wrappers:
            return None
        # Collapse idempotent repeats: F F = F, G G = G.
        ops: list[type] = []
        for w in wrappers:
            if not ops or ops[-1] is not w:
                ops.append(w)
        if ops == [Globally]:
            invariants.append(core)
        elif ops == [Finally]:
            reaches.append(core)
        elif ops == [Finally, Globally]:
            finals.append(core)
        else:
            return None
    return ReachAvoid(conj(initial), tuple(invariants), tuple(reaches), tuple(finals))
