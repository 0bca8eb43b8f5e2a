"""LTL validity and satisfiability decided by NuSMV over free propositions.

The decision procedure under the contract algebra for LTL assertions. A batch of queries
becomes one NuSMV model (template ``free_ltl.smv.j2``) in which every proposition is an
unconstrained boolean ``VAR``, so the paths of the model are all infinite words over the
propositions, and one ``LTLSPEC`` per query:

- validity of :math:`\\varphi`: ``LTLSPEC phi``; it holds on the model iff
  :math:`\\varphi` is valid; otherwise NuSMV's counterexample is a lasso violating it;
- satisfiability of :math:`\\varphi`: ``LTLSPEC !(phi)``; a counterexample to it is a
  lasso satisfying :math:`\\varphi` (the witness); when it holds, :math:`\\varphi` is
  unsatisfiable.

Each query is a portfolio: first a quick falsification by NuSMV's SAT-based bounded model
checking with a small, growing bound (most refutations are short lassos, found in
milliseconds); then, when that finds nothing, a complete BDD-based check: the symbolic
tableau of the negated specification (:mod:`hri_formal.checker.tableau`, with its
variables in an order that follows the formula) and the emptiness of its initial fair
states (:func:`hri_formal.checker.nusmv.fair_emptiness`). A bounded search that finds no
counterexample proves nothing, so "holds" only ever comes from the complete check, and is
a proof (or, for a part of a validity query split by :mod:`hri_formal.contracts.split`,
from propositional subsumption, a proof too). A query the tableau refutes without a
bounded trace gets its trace from NuSMV's own LTL algorithm
(:func:`hri_formal.checker.nusmv.check_ltl`), which must agree. Every counterexample and
witness is re-checked with the independent lasso evaluator :func:`hri_formal.ltl.holds`;
a disagreement raises
:class:`~hri_formal.errors.ModelCheckerError`. A time-out gives ``holds=None`` (unknown)
for every query of the batch that needs NuSMV, never True.

Part of the word may be fixed: with ``fixed`` (a lasso of sets of propositions) the
propositions in ``fixed_props`` follow that lasso and only the others are free. This checks
"every behaviour of the free propositions, together with this path, satisfies phi", which
is how a robot's plan is checked against its contract whatever its environment does.
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from typing import Literal, cast

from hri_formal.checker import nusmv
from hri_formal.checker.smv import render
from hri_formal.checker.tableau import tableau
from hri_formal.contracts.result import CheckResult, combine
from hri_formal.contracts.split import split
from hri_formal.errors import CheckTimeout, ModelCheckerError
from hri_formal.ltl.ast import (
    Formula,
    Not,
    rename,
)
from hri_formal.ltl.evaluator import Lasso, holds

__all__ = [
    "Query",
    "check",
    "is_valid",
    "is_satisfiable",
    "free_model",
    "rename",
    "smv_name",
    "NUSMV_RESERVED",
    "BMC_BOUND",
    "BMC_BUDGET",
]

#: Words NuSMV reserves; a proposition with one of these names is renamed in the model.
NUSMV_RESERVED = frozenset(
    """MODULE DEFINE MDEFINE CONSTANTS VAR IVAR FROZENVAR INIT TRANS INVAR SPEC CTLSPEC
    LTLSPEC PSLSPEC COMPUTE NAME INVARSPEC FAIRNESS JUSTICE COMPASSION ISA ASSIGN CONSTRAINT
    SIMPWFF CTLWFF LTLWFF PSLWFF COMPWFF IN MIN MAX MIRROR PRED PREDICATES process array of
    boolean integer real word word1 bool signed unsigned extend resize sizeof uwconst
    swconst EX AX EF AF EG AG E F O G H X Y Z A U S V T BU EBF ABF EBG ABG case esac mod
    next init union in xor xnor self TRUE FALSE count abs max min toint""".split()
)

Kind = Literal["validity", "satisfiability"]

#: Largest bound of the quick falsification by bounded model checking (see :func:`check`):
#: lassos of up to 4 states. Most refutations are that short; each further bound costs more
#: (all loop-backs) and, on a valid formula, is wasted (bound 12 doubled the time of
#: proving the valid chains of ``benchmarks/bench_contracts.py``; bound 4 adds 5-20 %).
BMC_BOUND = 4
#: Seconds of quick falsification per query at most.
BMC_BUDGET = 0.1


@dataclass(frozen=True)
class Query:
    """One question for :func:`check`.

    Attributes
    ----------
    formula : Formula
    kind : {"validity", "satisfiability"}
    question : str
        How the verdict names it (default: ``"valid: <formula>"`` or ``"satisfiable: ..."``).
    """

    formula: Formula
    kind: Kind = "validity"
    question: str = ""

    def text(self) -> str:
        """Return the question as shown in results."""
        if self.question:
            return self.question
        word = "valid" if self.kind == "validity" else "satisfiable"
        return f"{word}: {self.formula}"


def smv_name(prop: str) -> str:
    """Return the SMV variable name of a proposition (reserved words get a prefix)."""
    if prop in NUSMV_RESERVED or prop.startswith("hri_"):
        return f"hri_p_{prop}"
    return prop


def _steps_expr(steps: Sequence[int]) -> str:
    if not steps:
        return "FALSE"
    return "hri_step in {" + ", ".join(str(s) for s in steps) + "}"


def _context(
    queries: Sequence[Query], fixed: Lasso | None, fixed_props: Iterable[str]
) -> tuple[dict[str, str], dict[str, str], list[dict[str, str]], dict[str, object] | None]:
    """Return the names, free variables and fixed word shared by the models of a batch."""
    fixed_set = frozenset(fixed_props) if fixed is not None else frozenset()
    props = sorted(set().union(*(q.formula.propositions() for q in queries)) | fixed_set)
    to_smv = {p: smv_name(p) for p in props}
    names = {v: k for k, v in to_smv.items()}
    variables = [
        {
            "name": to_smv[p],
            "comment": f"proposition {p}" if to_smv[p] == p else f"proposition {p} (renamed)",
        }
        for p in props
        if p not in fixed_set
    ]
    word = None
    if fixed is not None:
        labels = []
        for p in sorted(fixed_set):
            steps = [k for k, s in enumerate(fixed.states) if p in s]
            labels.append(
                {
                    "name": to_smv[p],
                    "expr": _steps_expr(steps),
                    "comment": f"fixed proposition {p}: true at steps {steps if steps else 'none'}",
                }
            )
        word = {
            "length": len(fixed.states),
            "loop_start": fixed.loop_start,
            "labels": labels,
            "comment": f"{len(fixed.states)} steps, loop from step {fixed.loop_start}",
        }
    return to_smv, names, variables, word


def _spec(q: Query) -> Formula:
    """Return the formula whose validity on the model answers the query."""
    return q.formula if q.kind == "validity" else Not(q.formula)


def tableau_model(
    q: Query,
    fixed: Lasso | None = None,
    fixed_props: Iterable[str] = (),
    title: str = "contract check",
) -> str:
    """Return the tableau model of one query (template ``tableau_ltl.smv.j2``).

    The model's initial fair states are empty exactly when the query's specification
    (:func:`free_model`'s ``LTLSPEC``) holds: it is the tableau of the negated
    specification (:mod:`hri_formal.checker.tableau`), over the same free and fixed
    propositions as :func:`free_model`.
    """
    to_smv, _, _, word = _context([q], fixed, fixed_props)
    fixed_set = frozenset(fixed_props) if fixed is not None else frozenset()
    tab = tableau(rename(Not(_spec(q)), to_smv), defined=frozenset(to_smv[p] for p in fixed_set))
    meaning = (
        "empty: valid; not empty: not valid"
        if q.kind == "validity"
        else "empty: unsatisfiable; not empty: satisfiable"
    )
    return render(
        "tableau_ltl.smv.j2", title=title, question=q.text(), meaning=meaning, word=word, tab=tab
    )


def free_model(
    queries: Sequence[Query],
    fixed: Lasso | None = None,
    fixed_props: Iterable[str] = (),
    title: str = "contract check",
) -> tuple[str, dict[str, str]]:
    """Return the NuSMV model of a batch of queries and its variable-to-proposition map.

    Parameters
    ----------
    queries : sequence of Query
    fixed : Lasso, optional
        A fixed path for the propositions of ``fixed_props``.
    fixed_props : iterable of str
        Propositions that follow ``fixed`` (their value at step ``k`` is membership in
        ``fixed.states[k]``); every other proposition is free.
    title : str
        Shown in the model's header comment.

    Returns
    -------
    text : str
        The model.
    names : dict of str to str
        SMV name of each proposition to the proposition.
    """
    to_smv, names, variables, word = _context(queries, fixed, fixed_props)
    specs = []
    for q in queries:
        comment = (
            "valid?"
            if q.kind == "validity"
            else "satisfiable? (negated: a counterexample is a witness)"
        )
        smv = rename(_spec(q), to_smv).to_smv()
        specs.append({"smv": smv, "text": str(q.formula), "comment": comment})
    text = render("free_ltl.smv.j2", title=title, variables=variables, word=word, specs=specs)
    return text, names


def _decode(
    states: Sequence[dict[str, str]],
    names: dict[str, str],
    fixed: Lasso | None,
    fixed_set: frozenset[str],
) -> list[frozenset[str]]:
    out = []
    for values in states:
        true = {names[v] for v, val in values.items() if v in names and val == "TRUE"}
        if fixed is not None:
            # NuSMV drops a variable with a single value (a one-step word) from traces.
            k = int(values["hri_step"]) if len(fixed.states) > 1 else 0
            true |= fixed.states[k] & fixed_set
        out.append(frozenset(true))
    return out


def _continuations(
    result: nusmv.LtlResult, fixed: Lasso | None
) -> list[tuple[tuple[dict[str, str], ...], int]]:
    """Return the lassos of the model that a bounded counterexample may stand for.

    The loops the bounded path closes (:func:`hri_formal.checker.nusmv.bmc_lassos`), then,
    for a finite witness (every continuation violates the specification), one
    continuation in the model: the free propositions keep their last values, the fixed
    ones follow their path, until the state repeats.
    """
    assert result.states is not None
    candidates = nusmv.bmc_lassos(result)
    states = list(result.states)
    if fixed is None or len(fixed.states) == 1:
        # Free propositions, or a one-step fixed word (NuSMV drops its step variable):
        # the last state may repeat for ever.
        candidates.append((tuple(states), len(states) - 1))
        return candidates
    last = states[-1]
    step = int(last["hri_step"])
    seen = {step: len(states) - 1}
    while True:
        step = step + 1 if step + 1 < len(fixed.states) else fixed.loop_start
        if step in seen:
            candidates.append((tuple(states), seen[step]))
            return candidates
        seen[step] = len(states)
        states.append({**last, "hri_step": str(step)})


def check(
    queries: Sequence[Query],
    timeout: float | None = nusmv.DEFAULT_TIMEOUT,
    fixed: Lasso | None = None,
    fixed_props: Iterable[str] = (),
    title: str = "contract check",
    bmc_bound: int = BMC_BOUND,
    bmc_budget: float = BMC_BUDGET,
) -> list[CheckResult]:
    """Decide a batch of validity / satisfiability queries with one NuSMV call.

    A portfolio: each query's specification is first falsified by bounded model checking
    with a small, growing bound (0, 1, ..., ``bmc_bound``, for at most ``bmc_budget``
    seconds); a trace found so is a real counterexample (a path of the model, re-checked
    by the evaluator). Otherwise NuSMV's complete BDD-based check decides it, and only
    that check can conclude that a specification holds.

    Parameters
    ----------
    queries : sequence of Query
    timeout : float or None
        Time limit of the whole batch, seconds (None: no limit).
    fixed, fixed_props
        A fixed path for some propositions, see :func:`free_model`.
    title : str
        Shown in the model's header comment.
    bmc_bound : int
        Largest bound of the quick falsification (0: none, straight to the BDD check).
    bmc_budget : float
        Seconds of quick falsification per query at most.

    Returns
    -------
    list of CheckResult
        One per query, in order. A validity query that fails carries a counterexample, a
        satisfiability query that holds carries a witness, both re-checked with the
        evaluator (over the fixed path too, when there is one). ``method`` says which
        engine gave the verdict (``"bmc"`` or ``"bdd"``; see the notes for a query checked
        part by part). On a time-out every verdict that needs NuSMV is None.

    Raises
    ------
    ModelCheckerError
        When NuSMV fails, or a trace it returns does not do what it should (a bug).

    Notes
    -----
    A validity query ``A -> C1 & ... & Cm`` is checked part by part
    (:func:`hri_formal.contracts.split.split`): ``A -> Ci`` for each conjunct, each with
    only the conjuncts of ``A`` it needs, a part refuted so checked again with all of
    ``A``; parts shared by several queries of the batch are checked once. A part whose
    ``Ci`` is a conjunct of ``A`` holds without a model checker (``method``
    ``"subsumption"``). The query holds when every part does (``method`` the engines of
    its parts, e.g. ``"bdd+subsumption"``), fails with the counterexample of a part
    (re-checked against the whole query), and is unknown otherwise.
    """
    if not queries:
        return []
    t0 = time.perf_counter()
    fixed_props = tuple(fixed_props)  # read by every batch below
    plans = [split(q.formula) if q.kind == "validity" else None for q in queries]
    if all(p is None for p in plans):
        return _check_batch(queries, timeout, fixed, fixed_props, title, bmc_bound, bmc_budget)
    # Every query that is not split, and every part, once.
    batch: list[Query] = []
    seen: dict[tuple[str, Formula], int] = {}

    def slot(q: Query) -> int:
        key = (q.kind, q.formula)
        if key not in seen:
            seen[key] = len(batch)
            batch.append(q)
        return seen[key]

    slots: list[int | list[int | None]] = []
    for q, parts in zip(queries, plans, strict=True):
        if parts is None:
            slots.append(slot(q))
        else:
            slots.append([None if pt.subsumed else slot(Query(pt.formula)) for pt in parts])
    results = _check_batch(batch, timeout, fixed, fixed_props, title, bmc_bound, bmc_budget)
    # Parts refuted with a smaller antecedent: again, each with its own whole antecedent
    # (queries sharing a reduced part may differ in the conjuncts it dropped).
    again: dict[Formula, int] = {}
    for parts, where in zip(plans, slots, strict=True):
        if parts is None:
            continue
        for pt, i in zip(parts, cast("list[int | None]", where), strict=True):
            if i is not None and pt.reduced and results[i].holds is False:
                again.setdefault(pt.full, len(again))
    full: list[CheckResult] = []
    if again:
        left = None if timeout is None else max(0.0, timeout - (time.perf_counter() - t0))
        redo = [Query(f) for f in again]
        full = _check_batch(redo, left, fixed, fixed_props, title, bmc_bound, bmc_budget)
    out = []
    for q, parts, where in zip(queries, plans, slots, strict=True):
        if parts is None:
            r = results[cast(int, where)]
            out.append(replace(r, question=q.text()) if r.question != q.text() else r)
            continue
        checked = []
        for pt, i in zip(parts, cast("list[int | None]", where), strict=True):
            if i is None:
                checked.append(_subsumed(pt.formula))
            elif pt.reduced and results[i].holds is False:
                checked.append(full[again[pt.full]])
            else:
                checked.append(results[i])
        out.append(_assemble(q, checked, fixed, fixed_set=fixed_props))
    return out


def _subsumed(part: Formula) -> CheckResult:
    return CheckResult(
        f"valid: {part}",
        True,
        0.0,
        tuple(sorted(part.propositions())),
        message="the conjunct is one of the antecedent's",
        method="subsumption",
    )


def _assemble(
    q: Query, parts: Sequence[CheckResult], fixed: Lasso | None, fixed_set: Iterable[str]
) -> CheckResult:
    """Return a split query's verdict from its parts' (a refutation re-checked on the query).

    The conjunction of the parts' verdicts (:func:`~hri_formal.contracts.result.combine`),
    over the query's propositions, with a note on how it was reached.
    """
    props = tuple(
        sorted(q.formula.propositions() | (frozenset(fixed_set) if fixed is not None else set()))
    )
    r = combine(q.text(), parts)
    if r.holds is False:
        p = next(p for p in parts if p.holds is False)  # the part combine took
        if r.counterexample is None or holds(q.formula, r.counterexample):
            raise ModelCheckerError(
                f"the refutation of the part '{p.question}' does not refute '{q.text()}' (a bug)"
            )
        note = f"refuted by its part '{p.question}'"
        message = f"{note}: {p.message}" if p.message else note
    elif r.holds is None:
        message = next(p.message for p in parts if p.holds is None)
    else:
        by = sum(p.method == "subsumption" for p in parts)
        message = f"proved part by part: {len(parts)} implications, {by} of them by subsumption"
    method = "" if r.holds is None else r.method
    return replace(r, propositions=props, message=message, parts=(), method=method)


def _check_batch(
    queries: Sequence[Query],
    timeout: float | None,
    fixed: Lasso | None,
    fixed_props: Iterable[str],
    title: str,
    bmc_bound: int,
    bmc_budget: float,
) -> list[CheckResult]:
    """Decide a batch of queries with one portfolio (:func:`check` without the splitting)."""
    if not queries:
        return []
    fixed_set = frozenset(fixed_props) if fixed is not None else frozenset()
    names = _context(queries, fixed, fixed_set)[1]
    t0 = time.perf_counter()
    try:
        raw = _decide(queries, fixed, fixed_set, title, timeout, bmc_bound, bmc_budget)
    except CheckTimeout as exc:
        wall = time.perf_counter() - t0
        return [
            CheckResult(
                q.text(),
                None,
                wall / len(queries),
                tuple(sorted(q.formula.propositions())),
                message=str(exc),
            )
            for q in queries
        ]
    wall = time.perf_counter() - t0
    overhead = max(0.0, wall - sum(r.seconds for r in raw)) / len(queries)
    out = []
    for q, r in zip(queries, raw, strict=True):
        props = tuple(
            sorted(q.formula.propositions() | (fixed_set if fixed is not None else set()))
        )
        seconds = r.seconds + overhead
        word = None
        message = ""
        if not r.holds:
            word = _refutation(q, r, frozenset(props), names, fixed, fixed_set)
            if r.method == "bmc":
                message = f"trace found by bounded model checking at bound {r.bound}"
        if q.kind == "validity":
            out.append(
                CheckResult(
                    q.text(),
                    r.holds,
                    seconds,
                    props,
                    counterexample=word,
                    message=message,
                    method=r.method,
                )
            )
        else:
            out.append(
                CheckResult(
                    q.text(),
                    not r.holds,
                    seconds,
                    props,
                    witness=word,
                    message=message,
                    method=r.method,
                )
            )
    return out


def _left(timeout: float | None, t0: float) -> float | None:
    if timeout is None:
        return None
    left = timeout - (time.perf_counter() - t0)
    if left <= 0:
        raise CheckTimeout(f"the contract check did not finish within {timeout:g} s")
    return left


def _decide(
    queries: Sequence[Query],
    fixed: Lasso | None,
    fixed_set: frozenset[str],
    title: str,
    timeout: float | None,
    bmc_bound: int,
    bmc_budget: float,
) -> list[nusmv.LtlResult]:
    """Return NuSMV's verdict on each query's specification: the portfolio of :func:`check`.

    1. Bounded model checking of the batch model (:func:`free_model`; on the resident
       pool of free variables when no proposition is fixed) with a small, growing bound:
       a counterexample found so settles its query.
    2. Every other query: two complete BDD-based checks race
       (:func:`hri_formal.checker.nusmv.check_ltl_race`): NuSMV's own LTL algorithm on
       the batch model of the open queries, and the tableau of each negated
       specification with the emptiness of its initial fair states. NuSMV's verdicts
       (with counterexamples) settle them; the tableaux do when every one is empty
       (every specification holds: a proof).
    """
    t0 = time.perf_counter()
    if bmc_bound > 0 and fixed is None:
        raw = _falsify_free(queries, timeout, bmc_bound, bmc_budget)
    elif bmc_bound > 0:
        raw = nusmv.check_ltl(
            free_model(queries, fixed, fixed_set, title)[0],
            timeout=timeout,
            reorder=True,
            bmc_bound=bmc_bound,
            bmc_budget=bmc_budget,
            bdd=False,
        )
    else:
        raw = [
            nusmv.LtlResult(spec="", holds=None, states=None, loop_start=None, seconds=0.0)
            for _ in queries
        ]
    if len(raw) != len(queries):
        raise ModelCheckerError(f"NuSMV checked {len(raw)} specifications, {len(queries)} expected")
    open_ = [i for i, r in enumerate(raw) if r.holds is None]
    if not open_:
        return raw
    batch = [queries[i] for i in open_]
    sub, _ = free_model(batch, fixed, fixed_set, title)
    models = [tableau_model(q, fixed, fixed_set, title) for q in batch]
    decided = nusmv.check_ltl_race(sub, models, timeout=_left(timeout, t0))
    if len(decided) != len(open_):
        raise ModelCheckerError(f"NuSMV decided {len(decided)} specifications, {len(open_)} asked")
    for i, r in zip(open_, decided, strict=True):
        raw[i] = replace(r, seconds=r.seconds + raw[i].bmc_seconds, bmc_seconds=raw[i].bmc_seconds)
    return raw


def _falsify_free(
    queries: Sequence[Query], timeout: float | None, bmc_bound: int, bmc_budget: float
) -> list[nusmv.LtlResult]:
    """Bounded model checking of queries over free propositions, on the resident pool.

    The propositions are renamed to the pool's variables (:func:`nusmv.pool_name`, in
    sorted order), and the counterexamples' states back to the names of the batch model
    (:func:`free_model`), so that the rest of :func:`check` reads them as that model's.
    """
    props = sorted(set().union(*(q.formula.propositions() for q in queries)))
    to_pool = {p: nusmv.pool_name(i) for i, p in enumerate(props)}
    back = {v: smv_name(p) for p, v in to_pool.items()}
    specs = [rename(_spec(q), to_pool).to_smv() for q in queries]
    raw = nusmv.falsify(specs, len(props), bmc_bound, bmc_budget, timeout)
    return [
        r
        if r.states is None
        else replace(r, states=tuple({back[v]: x for v, x in st.items()} for st in r.states))
        for r in raw
    ]


def _refutation(
    q: Query,
    r: nusmv.LtlResult,
    keep: frozenset[str],
    names: dict[str, str],
    fixed: Lasso | None,
    fixed_set: frozenset[str],
) -> Lasso:
    """Return the word refuting a query's specification, re-checked by the evaluator.

    Raises
    ------
    ModelCheckerError
        When NuSMV gave no trace, or no lasso of its trace passes the evaluator (a bug).
    """
    if r.states is None or not r.states:
        raise ModelCheckerError(f"NuSMV refuted '{q.text()}' without a trace")
    if r.method == "bmc":
        candidates = _continuations(r, fixed)
    elif r.loop_start is None:
        raise ModelCheckerError(f"NuSMV refuted '{q.text()}' without a loop")
    else:
        candidates = [(r.states, r.loop_start)]
    expected = q.kind == "satisfiability"
    word = None
    for states, loop_start in candidates:
        word = Lasso(tuple(s & keep for s in _decode(states, names, fixed, fixed_set)), loop_start)
        if holds(q.formula, word) == expected:
            return word
    role = "witness" if expected else "counterexample"
    shown = f"{[sorted(s) for s in word.states]}, loop from {word.loop_start}" if word else "none"
    raise ModelCheckerError(
        f"NuSMV's {role} ({r.method}) for '{q.text()}' does not pass the evaluator (a bug): {shown}"
    )


def is_valid(formula: Formula, timeout: float | None = nusmv.DEFAULT_TIMEOUT) -> CheckResult:
    """Decide whether an LTL formula holds on every infinite word.

    Examples
    --------
    >>> from hri_formal.ltl import parse
    >>> is_valid(parse("G a -> F a")).holds
    True
    >>> r = is_valid(parse("F a -> G a"))
    >>> r.holds, r.counterexample is not None
    (False, True)
    """
    return check([Query(formula, "validity")], timeout)[0]


def is_satisfiable(formula: Formula, timeout: float | None = nusmv.DEFAULT_TIMEOUT) -> CheckResult:
    """Decide whether some infinite word satisfies an LTL formula (witness when it does).

    Examples
    --------
    >>> from hri_formal.ltl import parse
    >>> is_satisfiable(parse("G a & F !a")).holds
    False
    """
    return check([Query(formula, "satisfiability")], timeout)[0]
