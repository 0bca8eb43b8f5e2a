r"""Fit the trust model (eqs. 4.3-4.7) to the trust people reported in sessions.

The thesis says the coefficients of eq. 4.3 "can be determined by human subject testing".
A session log (:mod:`hri_formal.mission.session`) records, after every decision step, the
model's inputs for each robot (:math:`N_O`, :math:`N_G`, :math:`N_H` and :math:`P_H`), and
the person's own trust reports (a slider per robot, at any time). This module finds the
coefficients :math:`\theta` that make the model's trust match the reports best:

.. math::

    \min_{\theta \in [\theta_{lo}, \theta_{hi}]} \sum_{s, i, j}
        \bigl(T_{s,i}(k_j; \theta) - y_{s,i,j}\bigr)^2

over sessions :math:`s`, robots :math:`i` and reports :math:`y_{s,i,j}` made at simulation
step :math:`t_j`, where :math:`k_j` is the last decision step at or before :math:`t_j` and
:math:`T(k; \theta)` runs eq. 4.3 (kept in [0, 1], as the mission does) over the recorded
inputs from the robot's initial trust. The bounds (:data:`BOUNDS`) keep the model
meaningful: trust persists but does not grow by itself (:math:`0 \le A \le 1`), performance
and the operator's performance raise trust (:math:`B, C \ge 0`), rewards are positive
(:math:`C_O, C_G \ge 0`) and faults lower it (:math:`D \ge 0`, :math:`C_H \le 0`).

The solver is :func:`scipy.optimize.least_squares` (trust-region reflective, bounds). At
the solution, the Jacobian tells which coefficients the data determine: a coefficient the
reports do not depend on at all (no fault ever happened, so :math:`D_1`, :math:`D_2` do
not matter) or a combination of coefficients that can change without changing the fit
(:math:`B_1` and :math:`C_O` appear only as a product) is reported as *not identifiable*;
one with a large standard error as *poorly determined*.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares

from hri_formal.errors import SessionLogError
from hri_formal.mission.session import Session
from hri_formal.scenario.model import TrustParams

__all__ = [
    "COEFFICIENTS",
    "THESIS_COEFFICIENTS",
    "BOUNDS",
    "TrustSeries",
    "FitQuality",
    "TrustFit",
    "trust_series",
    "simulate_trust",
    "fit_trust",
    "fit_sessions",
    "fit_report",
]

#: Every coefficient of eqs. 4.3, 4.4 and 4.7, in order.
COEFFICIENTS = ("A", "B1", "B2", "C1", "C2", "D1", "D2", "C_O", "C_G", "C_H")
#: The coefficients of eq. 4.3 that the thesis leaves to human-subject testing (fitted by
#: default; the rewards C_O, C_G and the penalty C_H are then held at the session's values).
THESIS_COEFFICIENTS = ("A", "B1", "B2", "C1", "C2", "D1", "D2")
#: Bounds that keep the model meaningful (see the module docstring).
BOUNDS: dict[str, tuple[float, float]] = {
    "A": (0.0, 1.0),
    "B1": (0.0, 1.0),
    "B2": (0.0, 1.0),
    "C1": (0.0, 1.0),
    "C2": (0.0, 1.0),
    "D1": (0.0, 1.0),
    "D2": (0.0, 1.0),
    "C_O": (0.0, 10.0),
    "C_G": (0.0, 10.0),
    "C_H": (-10.0, 0.0),
}
#: What drives each coefficient, for the message when the data do not.
_DRIVERS = {
    "B1": "no obstacle was detected and no goal reached",
    "B2": "no obstacle was detected and no goal reached",
    "C_O": "no obstacle was detected",
    "C_G": "no goal was reached",
    "C1": "the operator's performance P_H never changed",
    "C2": "the operator's performance P_H never changed",
    "D1": "no fault happened",
    "D2": "no fault happened",
    "C_H": "no fault happened",
}
_NULL_RTOL = 1e-7  # singular values below this fraction of the largest: not identifiable
_AT_BOUND = 1e-6  # closer than this fraction of the bound interval: on the bound
_POOR_SE = 0.5  # standard error above this fraction of max(|value|, 0.01): poorly determined


@dataclass(frozen=True)
class TrustSeries:
    """One robot's trust-model inputs and trust reports in one session.

    Attributes
    ----------
    session : str
        Label of the session (its file name).
    robot : str
    initial : float
        Trust before the first decision step.
    steps : ndarray of int, shape (K,)
        Simulation step of each decision step.
    obstacles, goals, faults : ndarray, shape (K,)
        :math:`N_O(k)`, :math:`N_G(k)`, :math:`N_H(k)`: totals so far.
    p_human : ndarray, shape (K,)
        :math:`P_H(k)` (eq. 4.6).
    model_trust : ndarray, shape (K,)
        Trust the mission's own model had (with the session's coefficients).
    report_steps : ndarray of int, shape (R,)
        Simulation step of each trust report.
    reports : ndarray, shape (R,)
        Reported trust, in [0, 1].
    """

    session: str
    robot: str
    initial: float
    steps: NDArray[np.int64]
    obstacles: NDArray[np.float64]
    goals: NDArray[np.float64]
    faults: NDArray[np.float64]
    p_human: NDArray[np.float64]
    model_trust: NDArray[np.float64]
    report_steps: NDArray[np.int64]
    reports: NDArray[np.float64]

    @property
    def report_index(self) -> NDArray[np.int64]:
        """For each report, the index into ``[initial, T(1), ..., T(K)]`` it is compared with."""
        return np.searchsorted(self.steps, self.report_steps, side="right").astype(np.int64)


def trust_series(session: Session) -> list[TrustSeries]:
    """Return the series of every robot of a session that has at least one trust report.

    Raises
    ------
    SessionLogError
        When the session has no ``decision`` records (nothing to fit the model over).
    """
    decisions = session.of_type("decision")
    if not decisions:
        raise SessionLogError(
            "no 'decision' records: the session has no trust-model inputs", session.path, None
        )
    reports = session.of_type("trust_report")
    out: list[TrustSeries] = []
    for rid in session.robots:
        mine = [r for r in reports if r["robot"] == rid]
        if not mine:
            continue
        rows = [d["robots"][rid] for d in decisions if rid in d["robots"]]
        steps = [int(d["step"]) for d in decisions if rid in d["robots"]]

        def col(key: str, rows: list[dict[str, Any]] = rows) -> NDArray[np.float64]:
            return np.array([float(r[key]) for r in rows], dtype=float)

        out.append(
            TrustSeries(
                session=session.path.name,
                robot=rid,
                initial=float(session.header["initial_trust"][rid]),
                steps=np.array(steps, dtype=np.int64),
                obstacles=col("obstacles"),
                goals=col("goals"),
                faults=col("faults"),
                p_human=col("p_human"),
                model_trust=col("trust"),
                report_steps=np.array([int(r["step"]) for r in mine], dtype=np.int64),
                reports=np.array([float(r["trust"]) for r in mine], dtype=float),
            )
        )
    return out


def simulate_trust(
    coef: Mapping[str, float], series: TrustSeries, initial: float | None = None
) -> NDArray[np.float64]:
    """Run eq. 4.3 over a series' recorded inputs.

    Parameters
    ----------
    coef : mapping
        Every name of :data:`COEFFICIENTS`.
    series : TrustSeries
    initial : float, optional
        Trust before the first decision step (default: the series').

    Returns
    -------
    ndarray, shape (K + 1,)
        ``[T(0), T(1), ..., T(K)]``, each kept in [0, 1], exactly as
        :class:`hri_formal.mission.trust.TrustModel` computes it.
    """
    a, b1, b2 = coef["A"], coef["B1"], coef["B2"]
    c1, c2, d1, d2 = coef["C1"], coef["C2"], coef["D1"], coef["D2"]
    pr_all = coef["C_O"] * series.obstacles + coef["C_G"] * series.goals
    f_all = coef["C_H"] * series.faults
    t = float(series.initial if initial is None else initial)
    pr0, ph0, f0 = 0.0, 1.0, 0.0
    out = [t]
    for pr, ph, f in zip(pr_all.tolist(), series.p_human.tolist(), f_all.tolist(), strict=True):
        value = a * t + b1 * pr - b2 * pr0 + c1 * ph - c2 * ph0 + d1 * f - d2 * f0
        t = min(1.0, max(0.0, value))
        pr0, ph0, f0 = pr, ph, f
        out.append(t)
    return np.array(out)


@dataclass(frozen=True)
class FitQuality:
    """How well fitted trust matches reports.

    Attributes
    ----------
    reports : int
    rmse : float
    r2 : float or None
        Coefficient of determination; None when the reports do not vary.
    """

    reports: int
    rmse: float
    r2: float | None

    @staticmethod
    def of(residuals: NDArray[np.float64], reports: NDArray[np.float64]) -> FitQuality:
        """Return the quality of residuals ``fitted - reports``."""
        n = int(reports.size)
        rmse = float(np.sqrt(np.mean(residuals**2))) if n else math.nan
        ss_tot = float(np.sum((reports - reports.mean()) ** 2)) if n else 0.0
        r2 = 1.0 - float(np.sum(residuals**2)) / ss_tot if ss_tot > 1e-12 else None
        return FitQuality(n, rmse, r2)

    def to_json(self) -> dict[str, Any]:
        """Return plain JSON data."""
        return {
            "reports": self.reports,
            "rmse": round(self.rmse, 6),
            "r2": None if self.r2 is None else round(self.r2, 6),
        }


@dataclass(frozen=True)
class TrustFit:
    """The result of :func:`fit_trust`.

    Attributes
    ----------
    params : TrustParams
        Every coefficient: the fitted ones and the ones held fixed.
    free : tuple of str
        The coefficients that were fitted.
    standard_errors : dict
        Per fitted coefficient, its standard error (linearized at the solution; ``inf``
        when the data do not identify it).
    at_bound : tuple of str
        Fitted coefficients that ended on one of their bounds.
    initial : dict
        ``(session, robot) -> initial trust`` used (fitted when asked).
    overall : FitQuality
    per_robot : dict
        ``robot -> FitQuality`` over every session.
    per_series : dict
        ``(session, robot) -> FitQuality``.
    warnings : tuple of str
        Coefficients the data cannot identify or determine well, and why.
    series : tuple of TrustSeries
    fitted : dict
        ``(session, robot) ->`` ndarray (K + 1,) of fitted trust.
    """

    params: TrustParams
    free: tuple[str, ...]
    standard_errors: dict[str, float]
    at_bound: tuple[str, ...]
    initial: dict[tuple[str, str], float]
    overall: FitQuality
    per_robot: dict[str, FitQuality]
    per_series: dict[tuple[str, str], FitQuality]
    warnings: tuple[str, ...]
    series: tuple[TrustSeries, ...] = field(repr=False)
    fitted: dict[tuple[str, str], NDArray[np.float64]] = field(repr=False)

    def coefficients(self) -> dict[str, float]:
        """Return every coefficient by name."""
        return {name: float(getattr(self.params, name)) for name in COEFFICIENTS}


def _start(value: float, name: str) -> float:
    lo, hi = BOUNDS[name]
    span = hi - lo
    return min(hi - 1e-3 * span, max(lo + 1e-3 * span, float(value)))


def fit_trust(
    series: Sequence[TrustSeries],
    start: TrustParams,
    free: Sequence[str] = THESIS_COEFFICIENTS,
    fit_initial: bool = False,
) -> TrustFit:
    """Fit coefficients of eqs. 4.3-4.7 to trust reports by bounded least squares.

    Parameters
    ----------
    series : sequence of TrustSeries
        From :func:`trust_series`, of one or more sessions.
    start : TrustParams
        Starting point; the coefficients not in ``free`` are held at its values.
    free : sequence of str
        Names from :data:`COEFFICIENTS` to fit.
    fit_initial : bool
        Also fit each series' initial trust (in [0, 1]) instead of taking the scenario's.

    Returns
    -------
    TrustFit

    Raises
    ------
    ValueError
        For an unknown coefficient name, no free coefficient, or fewer reports than
        unknowns.
    """
    free = tuple(dict.fromkeys(free))
    unknown = [n for n in free if n not in COEFFICIENTS]
    if unknown:
        raise ValueError(f"unknown coefficient(s) {unknown}; known: {', '.join(COEFFICIENTS)}")
    if not free:
        raise ValueError("no coefficient to fit")
    series = tuple(series)
    n_reports = sum(int(s.reports.size) for s in series)
    n_unknowns = len(free) + (len(series) if fit_initial else 0)
    if n_reports < n_unknowns:
        raise ValueError(
            f"{n_reports} trust report(s) cannot determine {n_unknowns} unknowns: "
            "report trust more often or fit fewer coefficients"
        )
    base = dataclasses.asdict(start)
    x0 = [_start(base[n], n) for n in free]
    lo = [BOUNDS[n][0] for n in free]
    hi = [BOUNDS[n][1] for n in free]
    if fit_initial:
        x0 += [min(0.999, max(0.001, s.initial)) for s in series]
        lo += [0.0] * len(series)
        hi += [1.0] * len(series)
    index = [s.report_index for s in series]

    def unpack(x: NDArray[np.float64]) -> tuple[dict[str, float], list[float]]:
        coef = dict(base)
        coef.update(zip(free, x[: len(free)].tolist(), strict=True))
        inits = x[len(free) :].tolist() if fit_initial else [s.initial for s in series]
        return coef, inits

    def residuals(x: NDArray[np.float64]) -> NDArray[np.float64]:
        coef, inits = unpack(x)
        parts = [
            simulate_trust(coef, s, t0)[i] - s.reports
            for s, t0, i in zip(series, inits, index, strict=True)
        ]
        return np.concatenate(parts)

    result = least_squares(
        residuals,
        np.array(x0),
        bounds=(np.array(lo), np.array(hi)),
        method="trf",
        x_scale="jac",
        xtol=1e-12,
        ftol=1e-12,
        gtol=1e-12,
        max_nfev=2000,
    )
    x = np.asarray(result.x, dtype=float).copy()
    for j, name in enumerate(free):  # a coefficient on its bound is reported as the bound
        lo_j, hi_j = BOUNDS[name]
        for bound in (lo_j, hi_j):
            if abs(x[j] - bound) < _AT_BOUND * (hi_j - lo_j):
                x[j] = bound
    coef, inits = unpack(x)
    res = residuals(x)
    jac = np.asarray(result.jac, dtype=float)[:, : len(free)]
    warnings, unidentified = _identifiability(series, free, jac)
    dof = max(1, res.size - len(result.x))
    sigma2 = float(np.sum(res**2)) / dof
    cov = sigma2 * np.linalg.pinv(jac.T @ jac)
    se: dict[str, float] = {}
    for j, name in enumerate(free):
        se[name] = math.inf if name in unidentified else float(np.sqrt(max(cov[j, j], 0.0)))
    for name in free:
        value = coef[name]
        if name not in unidentified and se[name] > _POOR_SE * max(abs(value), 0.01):
            warnings.append(
                f"{name} is poorly determined: {value:.4g} +/- {se[name]:.2g} "
                "(more reports, or sessions with more of what drives it, would help)"
            )
    at_bound = tuple(n for n in free if coef[n] in BOUNDS[n])
    for name in at_bound:
        warnings.append(
            f"{name} ended on its bound {coef[name]:g}: the reports would take it further, "
            "out of the range that keeps the model meaningful"
        )
    fitted = {
        (s.session, s.robot): simulate_trust(coef, s, t0)
        for s, t0 in zip(series, inits, strict=True)
    }
    per_series = {
        (s.session, s.robot): FitQuality.of(fitted[(s.session, s.robot)][i] - s.reports, s.reports)
        for s, i in zip(series, index, strict=True)
    }
    per_robot: dict[str, FitQuality] = {}
    for rid in dict.fromkeys(s.robot for s in series):
        mine = [(s, i) for s, i in zip(series, index, strict=True) if s.robot == rid]
        r = np.concatenate([fitted[(s.session, s.robot)][i] - s.reports for s, i in mine])
        y = np.concatenate([s.reports for s, _ in mine])
        per_robot[rid] = FitQuality.of(r, y)
    all_y = np.concatenate([s.reports for s in series])
    return TrustFit(
        params=TrustParams(**{n: float(coef[n]) for n in COEFFICIENTS}),
        free=free,
        standard_errors=se,
        at_bound=at_bound,
        initial={(s.session, s.robot): float(t0) for s, t0 in zip(series, inits, strict=True)},
        overall=FitQuality.of(res, all_y),
        per_robot=per_robot,
        per_series=per_series,
        warnings=tuple(warnings),
        series=series,
        fitted=fitted,
    )


def _identifiability(
    series: Sequence[TrustSeries], free: Sequence[str], jac: NDArray[np.float64]
) -> tuple[list[str], set[str]]:
    """Name the coefficients (or combinations) the reports do not determine.

    Returns the warnings and the names found not identifiable.
    """
    warnings: list[str] = []
    faults = any(np.any(s.faults != 0) for s in series)
    obstacles = any(np.any(s.obstacles != 0) for s in series)
    goals = any(np.any(s.goals != 0) for s in series)
    ph_varies = any(np.ptp(np.concatenate([[1.0], s.p_human])) > 1e-12 for s in series)
    absent = {
        "D1": not faults,
        "D2": not faults,
        "C_H": not faults,
        "C_O": not obstacles,
        "C_G": not goals,
        "B1": not (obstacles or goals),
        "B2": not (obstacles or goals),
        "C1": not ph_varies,
        "C2": not ph_varies,
    }
    norms = np.linalg.norm(jac, axis=0)
    scale = float(norms.max()) if norms.size else 0.0
    dead: set[str] = set()
    for j, name in enumerate(free):
        if scale == 0.0 or norms[j] <= _NULL_RTOL * scale:
            why = _DRIVERS.get(name, "the reports do not depend on it")
            if not absent.get(name, False):
                why = "the reports do not depend on it (trust stayed at a bound of [0, 1]?)"
            warnings.append(f"{name} is not identifiable: {why} in these sessions")
            dead.add(name)
    live = [j for j, n in enumerate(free) if n not in dead]
    if len(live) >= 2:
        cols = jac[:, live] / norms[live]
        _, sv, vt = np.linalg.svd(cols, full_matrices=False)
        for s, v in zip(sv, vt, strict=True):
            if s > _NULL_RTOL * sv[0] * math.sqrt(len(live)):
                continue
            names = [free[live[j]] for j in np.argsort(-np.abs(v)) if abs(v[j]) > 0.1]
            names = [n for n in names if n not in dead]
            if len(names) < 2:
                continue
            warnings.append(
                f"{names[0]} is not identifiable apart from {', '.join(names[1:])}: the fit "
                "does not change when they move together (hold one of them fixed)"
            )
            dead.add(names[0])
    return warnings, dead


def fit_sessions(
    sessions: Sequence[Session],
    free: Sequence[str] = THESIS_COEFFICIENTS,
    fit_initial: bool = False,
) -> TrustFit:
    """Fit the trust model to the trust reports of one or more sessions.

    The coefficients not fitted are held at the first session's values (its scenario's
    ``trust`` block), which is also the starting point; sessions whose held coefficients
    differ from the first one's get a warning in the result.

    Raises
    ------
    SessionLogError
        When no session has a trust report, or one has no ``decision`` records.
    ValueError
        See :func:`fit_trust`.
    """
    if not sessions:
        raise ValueError("no session to fit")
    series: list[TrustSeries] = []
    for session in sessions:
        series.extend(trust_series(session))
    if not series:
        raise SessionLogError(
            "no trust reports in the session(s): nothing to fit the model to",
            ", ".join(str(s.path) for s in sessions),
        )
    first = sessions[0].header["trust"]
    try:
        start = TrustParams(**{n: float(first[n]) for n in COEFFICIENTS})
    except (KeyError, TypeError, ValueError) as exc:
        raise SessionLogError(
            f"the session header's trust block is incomplete: {exc}",
            sessions[0].path,
            1,
            key="trust",
        ) from None
    fit = fit_trust(series, start, free=free, fit_initial=fit_initial)
    extra: list[str] = []
    held = [n for n in COEFFICIENTS if n not in fit.free]
    for session in sessions[1:]:
        theirs = session.header["trust"]
        differ = [
            n for n in held if not math.isclose(float(theirs.get(n, math.nan)), float(first[n]))
        ]
        if differ:
            extra.append(
                f"{session.path.name} was run with other values of the held coefficient(s) "
                f"{', '.join(differ)}; the fit holds those of {sessions[0].path.name}"
            )
    return dataclasses.replace(fit, warnings=fit.warnings + tuple(extra)) if extra else fit


def _round(x: float) -> float:
    return float(f"{x:.6g}")


def fit_report(fit: TrustFit) -> dict[str, Any]:
    """Return the fit as plain data: the scenario ``trust`` block and a ``fit`` block.

    ``trust`` holds every coefficient (the scenario's ``trust:`` key takes it as it is);
    ``fit`` the fitted and held names, the quality overall, per robot and per session
    (``reports``, ``rmse``, ``r2``), standard errors, coefficients at a bound, fitted
    initial trust (when asked) and the warnings.
    """
    coef = fit.coefficients()
    per_session: dict[str, dict[str, Any]] = {}
    for (session, robot), q in fit.per_series.items():
        per_session.setdefault(session, {})[robot] = q.to_json()
    fit_block: dict[str, Any] = {
        "fitted": list(fit.free),
        "held": {n: _round(coef[n]) for n in COEFFICIENTS if n not in fit.free},
        "sessions": list(per_session),
        "overall": fit.overall.to_json(),
        "per_robot": {r: q.to_json() for r, q in fit.per_robot.items()},
        "per_session": per_session,
        "standard_errors": {
            n: (None if math.isinf(v) else _round(v)) for n, v in fit.standard_errors.items()
        },
        "at_bound": list(fit.at_bound),
        "warnings": list(fit.warnings),
    }
    if any(
        not math.isclose(t, s.initial)
        for s, t in zip(fit.series, fit.initial.values(), strict=True)
    ):
        fit_block["initial_trust"] = {
            f"{sess}/{rid}": _round(t) for (sess, rid), t in fit.initial.items()
        }
    return {"trust": {n: _round(coef[n]) for n in COEFFICIENTS}, "fit": fit_block}
