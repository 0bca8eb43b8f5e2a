"""Switched LQR: switched Riccati sets, redundancy pruning and the online policy.

Implements section 2.3.3 of the thesis (after Zhang, Hu and Abate, "On the value functions
of the discrete-time switched LQR problem", IEEE TAC 54(11), 2009):

- the switched Riccati set (SRS) recursion of eq. 2.12,
  :math:`\\mathcal H_k = \\{\\rho_\\sigma(P) : \\sigma \\in \\mathbb M, P \\in \\mathcal H_{k+1}\\}`
  with the Riccati map :math:`\\rho_\\sigma` of eq. 2.11 (:func:`hri_formal.auv.lqr.riccati_map`);
- pruning: :math:`P_i` is :math:`\\varepsilon`-redundant in :math:`\\mathcal H` when some
  convex combination of the other matrices lies below :math:`P_i + \\varepsilon I` (the
  thesis's and Zhang et al.'s test, the default; a per-coordinate scaling is an option of
  :func:`prune`),

  .. math::

      \\exists \\lambda \\ge 0,\\ \\textstyle\\sum_j \\lambda_j = 1 :\\quad
      P_i + \\varepsilon I - \\textstyle\\sum_{j \\ne i} \\lambda_j P_j \\succeq 0,

  (algebraic redundancy is :math:`\\varepsilon = 0`); removing it changes the value function
  :math:`V(z) = \\min_{P \\in \\mathcal H} z^T P z` (eq. 2.13) by at most
  :math:`\\varepsilon \\lVert z \\rVert^2`. The test is a small semidefinite program solved
  by cvxpy with Clarabel; problems are compiled once per set size and re-solved with new
  parameter values. Two cheap exact pre-checks avoid most SDPs: a single dominating matrix
  (an eigenvalue test) proves redundancy, and a sample state where :math:`P_i + \\varepsilon I`
  is strictly below every other matrix proves non-redundancy;
- the constant state ("1" in :math:`Z = [X, \\gamma, 1]`) makes the infinite-horizon problem
  ill-posed: the cost grows without bound. Because :math:`\\rho_\\sigma(P + cE) =
  \\rho_\\sigma(P) + cE` for :math:`E = e_n e_n^T` (the constant state maps to itself and no
  input reaches it), subtracting the same :math:`cE` from every matrix changes neither the
  minimizer of eq. 2.13 nor any redundancy verdict (the combination weights sum to one).
  The recursion is therefore run as relative value iteration (the smallest constant entry is
  subtracted after each step) until the pruned set is a fixed point (see
  :func:`switched_riccati_sets`); that set is used online;
- a mode may have a *fixed* gain (a given controller, not one the recursion optimizes): its
  map is then the closed-loop Lyapunov map
  :math:`\\rho_\\sigma(P) = Q_\\sigma + K_\\sigma^T R_\\sigma K_\\sigma
  + (A_\\sigma - B_\\sigma K_\\sigma)^T P (A_\\sigma - B_\\sigma K_\\sigma)`;
- the online policy: mode and matrix from eq. 2.13 plus the anti-chattering term of
  eq. 2.15 added to the cost of the mode other than the current one, input from eq. 2.14.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Literal

import cvxpy as cp
import numpy as np

from hri_formal.errors import ScenarioError

__all__ = [
    "SwitchedLQRProblem",
    "RiccatiSet",
    "SRSResult",
    "RedundancyTester",
    "prune",
    "prune_scale",
    "tolerance_weights",
    "SCALINGS",
    "FIXED_POINT",
    "STEP_LIMIT",
    "switched_riccati_sets",
    "anti_chatter_xi",
    "SwitchedPolicy",
    "Decision",
]


@dataclass(frozen=True)
class SwitchedLQRProblem:
    """Data of a switched LQR problem with modes labelled 1, 2, ...

    Attributes
    ----------
    A : tuple of ndarray, each shape (n, n)
        Mode dynamics :math:`A_\\sigma`.
    B : tuple of ndarray, each shape (n, m)
    Q : tuple of ndarray, each shape (n, n), PSD
    R : tuple of ndarray, each shape (m, m), PD
    Qf : ndarray, shape (n, n)
        Terminal weight, the single matrix of :math:`\\mathcal H_N`.
    constant_state : bool
        Whether the last state is the constant 1 (enables relative value iteration).
    fixed_gains : tuple of (ndarray of shape (m, n) or None), optional
        Per mode, a fixed feedback gain (the mode is a given controller whose cost is
        evaluated, not optimized) or None (the mode's input is optimized, eq. 2.11).
    """

    A: tuple[np.ndarray, ...]
    B: tuple[np.ndarray, ...]
    Q: tuple[np.ndarray, ...]
    R: tuple[np.ndarray, ...]
    Qf: np.ndarray
    constant_state: bool = True
    fixed_gains: tuple[np.ndarray | None, ...] | None = None

    def __post_init__(self) -> None:
        k = len(self.A)
        if not (k == len(self.B) == len(self.Q) == len(self.R)) or k < 1:
            raise ScenarioError("A, B, Q, R need one entry per mode")
        n = self.Qf.shape[0]
        for i in range(k):
            if self.A[i].shape != (n, n) or self.Q[i].shape != (n, n):
                raise ScenarioError(f"mode {i + 1}: A and Q must be {n}x{n}")
            m = self.B[i].shape[1]
            if self.B[i].shape[0] != n or self.R[i].shape != (m, m):
                raise ScenarioError(f"mode {i + 1}: B must be {n}xm and R mxm")
            if np.min(np.linalg.eigvalsh(self.R[i])) <= 0:
                raise ScenarioError(f"mode {i + 1}: R must be positive definite")
        if self.fixed_gains is not None:
            if len(self.fixed_gains) != k:
                raise ScenarioError("fixed_gains needs one entry (a gain or None) per mode")
            for i, g in enumerate(self.fixed_gains):
                if g is not None and g.shape != (self.B[i].shape[1], n):
                    raise ScenarioError(
                        f"mode {i + 1}: fixed gain must be {self.B[i].shape[1]}x{n}"
                    )

    @property
    def n(self) -> int:
        """State dimension."""
        return int(self.Qf.shape[0])

    @property
    def modes(self) -> tuple[int, ...]:
        """Mode labels 1..M."""
        return tuple(range(1, len(self.A) + 1))

    def gain(self, i: int) -> np.ndarray | None:
        """Return the fixed gain of the mode with index ``i`` (0-based), or None."""
        return None if self.fixed_gains is None else self.fixed_gains[i]


@dataclass(frozen=True)
class RiccatiSet:
    """A (pruned) switched Riccati set with the data needed online.

    Attributes
    ----------
    P : ndarray, shape (K, n, n)
        Matrices of the set.
    K : ndarray, shape (K, m, n)
        Gain of eq. 2.14 for each matrix (computed from its successor; the fixed gain for
        a mode that has one).
    mode : ndarray of int, shape (K,)
        Mode :math:`\\sigma` that produced each matrix.
    """

    P: np.ndarray
    K: np.ndarray
    mode: np.ndarray

    def __len__(self) -> int:
        return int(self.P.shape[0])

    def values(self, z: np.ndarray) -> np.ndarray:
        """:math:`z^T P_i z` for every matrix (shape (K,)); ``z`` has shape (n,)."""
        return np.einsum("i,kij,j->k", z, self.P, z)

    def value(self, zs: np.ndarray) -> np.ndarray:
        """Value function of eq. 2.13, :math:`\\min_i z^T P_i z`, on states ``zs`` (S, n)."""
        return np.einsum("si,kij,sj->ks", zs, self.P, zs).min(axis=0)


#: Stop reasons of :func:`switched_riccati_sets`.
FIXED_POINT = "fixed point"
STEP_LIMIT = "step limit"


@dataclass(frozen=True)
class SRSResult:
    """Result of the offline switched-Riccati computation.

    Attributes
    ----------
    final : RiccatiSet
        Pruned set at the fixed point (or at ``max_steps``), used online.
    sizes : tuple of int
        Pruned set size after each backward step.
    steps : int
        Backward steps computed.
    converged : bool
        Whether a fixed point was reached (``stop_reason == "fixed point"``).
    stop_reason : str
        ``"fixed point"`` or ``"step limit"``.
    elapsed_s : float
        Wall time (s).
    sdp_solves : int
        Number of semidefinite programs solved.
    epsilon : float
        Redundancy tolerance used.
    scaling : str
        Coordinates of the redundancy test (see :func:`prune`).
    hold_steps : int
        Samples per backward step.
    value_changes : tuple of float
        Per step, the largest change of the value function on the fixed sample of states,
        relative to its largest magnitude there.
    pruning_loss : tuple of float
        Per step, the largest increase of the value function caused by that step's pruning
        on the fixed sample, divided by :math:`\\lVert z \\rVert^2` (at most epsilon for the
        unscaled test).
    """

    final: RiccatiSet
    sizes: tuple[int, ...]
    steps: int
    converged: bool
    elapsed_s: float
    sdp_solves: int
    epsilon: float
    stop_reason: str = STEP_LIMIT
    scaling: str = "none"
    hold_steps: int = 1
    value_changes: tuple[float, ...] = ()
    pruning_loss: tuple[float, ...] = ()

    @property
    def last_change(self) -> float:
        """Value change of the last step (inf if no step was computed)."""
        return self.value_changes[-1] if self.value_changes else float("inf")


@dataclass
class RedundancyTester:
    """Decides epsilon-redundancy by SDP, reusing compiled cvxpy problems.

    For a candidate :math:`P_0` and others :math:`P_1..P_k` it solves

    .. math::

        t^\\star = \\max_{\\lambda, t}\\ t \\quad \\text{s.t.}\\quad
        P_0 + \\varepsilon I - \\textstyle\\sum_j \\lambda_j P_j \\succeq t I,\\
        \\lambda \\ge 0,\\ \\mathbf 1^T \\lambda = 1,

    on matrices scaled to unit norm, and reports redundancy when
    :math:`t^\\star \\ge -\\text{tol}`. When the solver fails or gives no optimal status
    the matrix counts as not redundant (it is kept, which never changes the value
    function) and ``failures`` is incremented.

    Parameters
    ----------
    tol : float
        Feasibility tolerance on the scaled problem.
    """

    tol: float = 1e-7
    solves: int = 0
    failures: int = 0
    _cache: dict[
        tuple[int, int], tuple[cp.Problem, cp.Parameter, list[cp.Parameter], cp.Variable]
    ] = field(default_factory=dict, repr=False)

    def _problem(
        self, n: int, k: int
    ) -> tuple[cp.Problem, cp.Parameter, list[cp.Parameter], cp.Variable]:
        key = (n, k)
        if key not in self._cache:
            p0 = cp.Parameter((n, n), symmetric=True)
            ps = [cp.Parameter((n, n), symmetric=True) for _ in range(k)]
            lam = cp.Variable(k, nonneg=True)
            t = cp.Variable()
            combo = sum(lam[j] * ps[j] for j in range(k))
            lhs = p0 - combo - t * np.eye(n)
            cons = [0.5 * (lhs + lhs.T) >> 0, cp.sum(lam) == 1, t <= 1.0]
            prob = cp.Problem(cp.Maximize(t), cons)
            self._cache[key] = (prob, p0, ps, lam)
        return self._cache[key]

    def margin(self, p0: np.ndarray, others: Sequence[np.ndarray], eps: float) -> float:
        """Scaled margin :math:`t^\\star` (>= -tol means redundant)."""
        n = p0.shape[0]
        k = len(others)
        if k == 0:
            return -np.inf
        scale = max(np.abs(p0).max(), max(np.abs(o).max() for o in others), 1e-300)
        prob, par0, pars, _ = self._problem(n, k)
        par0.value = (p0 + eps * np.eye(n)) / scale
        for par, o in zip(pars, others, strict=True):
            par.value = o / scale
        self.solves += 1
        try:
            prob.solve(solver=cp.CLARABEL)
        except cp.error.SolverError:
            # no verdict: keeping the matrix is always safe (the value function is exact)
            self.failures += 1
            return -np.inf
        if prob.status not in ("optimal", "optimal_inaccurate"):
            self.failures += 1
            return -np.inf
        return float(prob.value)

    def is_redundant(self, p0: np.ndarray, others: Sequence[np.ndarray], eps: float) -> bool:
        """Whether ``p0`` is eps-redundant with respect to ``others`` (decided by SDP)."""
        return self.margin(p0, others, eps) >= -self.tol


def _sample_bank(n: int, count: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    z = rng.standard_normal((count, n))
    return np.vstack([np.eye(n), z / np.linalg.norm(z, axis=1, keepdims=True)])


Scaling = Literal["none", "diagonal"]
SCALINGS: tuple[str, ...] = ("none", "diagonal")


def prune_scale(mats: np.ndarray) -> np.ndarray:
    """Per-coordinate scale :math:`d` (shape (n,)) of the ``"diagonal"`` scaling of :func:`prune`.

    :math:`d_i` is the largest diagonal entry :math:`|P_{ii}|` over the set, floored at
    ``1e-9`` times the overall largest one so that unweighted coordinates stay finite.
    """
    diag = np.max(np.abs(np.diagonal(mats, axis1=1, axis2=2)), axis=0)
    return np.maximum(diag, 1e-9 * max(float(diag.max()), 1e-300))


def tolerance_weights(mats: np.ndarray, scaling: str, unit_last: bool = False) -> np.ndarray:
    """Diagonal :math:`d` of the tolerance :math:`\\varepsilon z^T D z` (shape (n,)).

    All ones for ``"none"`` (the tolerance is :math:`\\varepsilon \\lVert z \\rVert^2`),
    :func:`prune_scale` for ``"diagonal"``; with ``unit_last`` the last coordinate (the
    constant state) keeps scale 1: its diagonal entry is the accumulated cost of the
    matrix's switching sequence, which grows with the horizon, and a tolerance relative to
    it would merge the matrices that differ exactly by that cost.
    """
    if scaling == "none":
        return np.ones(mats.shape[1])
    if scaling == "diagonal":
        d = prune_scale(mats)
        if unit_last:
            d[-1] = 1.0
        return d
    raise ScenarioError(f"unknown scaling {scaling!r}; expected one of {list(SCALINGS)}")


def prune(
    mats: np.ndarray,
    eps: float,
    tester: RedundancyTester,
    samples: np.ndarray | None = None,
    order: np.ndarray | None = None,
    scaling: str = "none",
    unit_last: bool = False,
) -> np.ndarray:
    """Return the indices of the matrices kept after removing eps-redundant ones.

    Matrices are examined one at a time (largest trace first unless ``order`` is given);
    each is removed if it is eps-redundant with respect to the matrices still kept.

    ``scaling="none"`` (default) is the test as the thesis states it:
    :math:`P_i + \\varepsilon I \\succeq \\sum_j \\lambda_j P_j`. Each removal raises
    the value function by at most :math:`\\varepsilon \\lVert z \\rVert^2` over the set
    it was tested against, and a matrix used in one certificate may be removed later, so
    with :math:`r` removals, for every z,

    .. math::

        \\min_{kept} z^T P z \\le \\min_{all} z^T P z + r \\varepsilon \\lVert z \\rVert^2 ,

    and usually much closer (a bound of :math:`\\varepsilon` alone does not hold in general:
    chains of removals add up).

    ``scaling="diagonal"`` (an option) applies epsilon in scaled coordinates: with
    :math:`D = \\operatorname{diag}(d)` from :func:`prune_scale` the matrices are tested as
    :math:`D^{-1/2} P D^{-1/2}` and the bound reads
    :math:`\\varepsilon z^T D z`, a tolerance relative to the largest diagonal cost of each
    coordinate (so it depends on the units only through the weights).

    Parameters
    ----------
    mats : ndarray, shape (K, n, n)
    eps : float
        Redundancy tolerance (0 for algebraic redundancy).
    tester : RedundancyTester
    samples : ndarray, shape (S, n), optional
        Directions (in the tested coordinates) for the non-redundancy certificate; unit
        vectors plus random directions by default.
    order : ndarray of int, optional
        Examination order.
    scaling : {"none", "diagonal"}
        Coordinates of the test (see above).
    unit_last : bool
        Keep scale 1 on the last coordinate (:func:`tolerance_weights`).

    Returns
    -------
    ndarray of int
        Sorted indices of the kept matrices.
    """
    k, n = mats.shape[0], mats.shape[1]
    w_tol = tolerance_weights(mats, scaling, unit_last)
    if k <= 1:
        return np.arange(k)
    if scaling == "diagonal":
        w = 1.0 / np.sqrt(w_tol)
        mats = mats * w[None, :, None] * w[None, None, :]
    if samples is None:
        samples = _sample_bank(n, 64, 0)
    zs = samples
    vals = np.einsum("si,kij,sj->ks", zs, mats, zs)  # (K, S)
    znorm2 = np.einsum("si,si->s", zs, zs)
    alive = np.ones(k, dtype=bool)
    if order is None:
        order = np.argsort(-np.trace(mats, axis1=1, axis2=2))
    eye = np.eye(n)
    for i in order:
        others = np.flatnonzero(alive)
        others = others[others != i]
        if others.size == 0:
            continue
        # certificate of non-redundancy: a direction where P_i + eps I is below all others
        best_other = vals[others].min(axis=0)
        if np.any(vals[i] + eps * znorm2 < best_other - 1e-9 * np.abs(best_other)):
            continue
        # single dominating matrix: P_i + eps I - P_j >= 0
        diffs = mats[i][None] + eps * eye[None] - mats[others]
        mins = np.linalg.eigvalsh(diffs)[:, 0]
        scale = np.abs(mats[i]).max()
        if np.any(mins >= -1e-12 * scale):
            alive[i] = False
            continue
        if tester.is_redundant(mats[i], list(mats[others]), eps):
            alive[i] = False
    return np.flatnonzero(alive)


def _riccati_hold(
    ps: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    q: np.ndarray,
    r: np.ndarray,
    steps: int,
    gain: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Apply the mode's map ``steps`` times to a stack ``ps`` (K, n, n) at once.

    The Riccati map of eq. 2.11, or with a fixed ``gain`` the closed-loop Lyapunov map.
    Returns the stack after the last application and the gains of eq. 2.14 of the last
    application (computed from the matrices before it), shapes (K, n, n) and (K, m, n).
    """
    if gain is not None:
        acl = a - b @ gain
        qcl = q + gain.T @ r @ gain
        for _ in range(steps):
            nxt = qcl[None] + acl.T[None] @ ps @ acl[None]
            ps = 0.5 * (nxt + np.swapaxes(nxt, 1, 2))
        return ps, np.broadcast_to(gain, (ps.shape[0], *gain.shape)).copy()
    at = a.T
    gains = np.zeros((ps.shape[0], b.shape[1], a.shape[0]))
    for _ in range(steps):
        pa = ps @ a  # (K, n, n)
        bpa = np.einsum("im,kin->kmn", b, pa)  # B^T P A, (K, m, n)
        s = r[None] + np.einsum("im,kij,jl->kml", b, ps, b)
        gains = np.linalg.solve(s, bpa)
        nxt = q[None] + at[None] @ pa - np.einsum("kmi,kmj->kij", bpa, gains)
        ps = 0.5 * (nxt + np.swapaxes(nxt, 1, 2))
    return ps, gains


def _same_set(
    new_p: np.ndarray, new_m: np.ndarray, old_p: np.ndarray, old_m: np.ndarray, rtol: float
) -> bool:
    """Whether two sets hold the same matrices (same modes, each within ``rtol``)."""
    if new_p.shape != old_p.shape or sorted(new_m.tolist()) != sorted(old_m.tolist()):
        return False
    used = np.zeros(len(old_p), dtype=bool)
    for p, m in zip(new_p, new_m, strict=True):
        cand = np.flatnonzero((old_m == m) & ~used)
        if cand.size == 0:
            return False
        dist = np.array([np.linalg.norm(p - old_p[j]) for j in cand])
        j = int(np.argmin(dist))
        if dist[j] > rtol * max(float(np.linalg.norm(p)), 1e-300):
            return False
        used[cand[j]] = True
    return True


def switched_riccati_sets(
    problem: SwitchedLQRProblem,
    epsilon: float = 0.1,
    max_steps: int = 5000,
    min_steps: int = 10,
    rtol: float = 1e-6,
    patience: int = 3,
    tester: RedundancyTester | None = None,
    hold_steps: int = 100,
    scaling: str = "none",
    progress: Callable[[int, int], None] | None = None,
) -> SRSResult:
    """Backward switched-Riccati recursion with pruning until the set is a fixed point.

    Each backward step applies every mode's map to every matrix of the current set
    (eq. 2.12), then prunes eps-redundant matrices (:func:`prune`).

    Mode hold (what ``hold_steps = h`` does): each backward step applies
    :math:`\\rho_\\sigma^{h}` (the mode's map ``h`` times) instead of :math:`\\rho_\\sigma`,
    so the set is the value function of the problem in which the mode may change only
    every ``h`` samples (switching sequences constant over blocks of ``h`` samples),
    evaluated every sample online. ``hold_steps = 1`` is the literal per-sample
    recursion of eq. 2.12. Why a hold: with dt = 0.01 s every possible switching instant
    within the closed-loop time constants (seconds) yields its own matrix, differing from
    its neighbours by one sample's cost, and the set grows with the horizon; with
    :math:`h` = 100 (1 s, no faster than a person can take over or hand back) it stays
    small. The test suite checks this statement against an enumeration of the
    block-constant sequences on a small problem.

    Convergence: the set is declared a **fixed point** when, for ``patience``
    consecutive steps, (a) no matrix was added or removed (the same number of matrices of
    each mode, each within ``rtol`` in Frobenius norm, relative, of one of the previous
    set) and (b) the value function of eq. 2.13 (after the relative-value shift, see the
    module docstring) changed by at most ``rtol`` relative to its largest magnitude on a
    fixed sample of states (the n unit vectors and 256 seeded random unit vectors):

    .. math::

        \\max_z |V_k(z) - V_{k+1}(z)| \\le \\text{rtol}\\, \\max_z |V_k(z)| .

    A run that stops at ``max_steps`` reports ``stop_reason = "step limit"`` and
    ``converged = False``.

    Parameters
    ----------
    problem : SwitchedLQRProblem
    epsilon : float
        Redundancy tolerance (0.1 in the thesis).
    max_steps, min_steps : int
        Bounds on the number of backward steps.
    rtol : float
        Tolerance of the fixed-point test (see above).
    patience : int
        Consecutive unchanged steps required.
    tester : RedundancyTester, optional
        Re-use compiled SDPs across calls.
    hold_steps : int
        Samples per backward step during which the mode is held (see above), >= 1.
    scaling : {"none", "diagonal"}
        Coordinates of the redundancy test (:func:`prune`).
    progress : callable, optional
        Called as ``progress(step, set_size)`` after every step.

    Returns
    -------
    SRSResult
    """
    if hold_steps < 1:
        raise ScenarioError(f"hold_steps must be >= 1, got {hold_steps}", key="control.hold_steps")
    if epsilon < 0:
        raise ScenarioError(f"epsilon must be >= 0, got {epsilon}", key="control.epsilon")
    tolerance_weights(problem.Qf[None], scaling)  # validates the name
    t0 = time.perf_counter()
    tester = tester or RedundancyTester()
    n = problem.n
    samples = _sample_bank(n, 64, 1)
    mats = problem.Qf[None].copy()
    gains = np.zeros((1, problem.B[0].shape[1], n))
    modes = np.array([len(problem.A)])
    sizes: list[int] = []
    quiet = 0
    converged = False
    solves0 = tester.solves
    step = 0
    probe = _sample_bank(n, 256, 2)
    pnorm2 = np.einsum("si,si->s", probe, probe)
    v_old = np.full(probe.shape[0], np.inf)
    changes: list[float] = []
    losses: list[float] = []
    for step in range(1, max_steps + 1):
        new_p: list[np.ndarray] = []
        new_kl: list[np.ndarray] = []
        new_ml: list[np.ndarray] = []
        mode_data = zip(problem.A, problem.B, problem.Q, problem.R, strict=True)
        for s, (a, b, q, r) in enumerate(mode_data):
            ps, ks = _riccati_hold(mats, a, b, q, r, hold_steps, problem.gain(s))
            new_p.append(ps)
            new_kl.append(ks)
            new_ml.append(np.full(len(mats), s + 1))
        cand = np.concatenate(new_p)
        new_k = np.concatenate(new_kl)
        new_m = np.concatenate(new_ml)
        if problem.constant_state:
            cand[:, -1, -1] -= cand[:, -1, -1].min()
        # examination order: switches (a mode other than the parent's) first, so that of
        # two nearly equivalent matrices the continuation of a kept one survives
        parent_mode = np.tile(modes, len(problem.A))
        newborn = new_m != parent_mode
        trace = np.trace(cand, axis1=1, axis2=2)
        order = np.lexsort((-trace, ~newborn))
        keep = prune(
            cand,
            epsilon,
            tester,
            samples,
            order=order,
            scaling=scaling,
            unit_last=problem.constant_state,
        )
        next_p = cand[keep]
        next_k = new_k[keep]
        next_m = new_m[keep]
        v_cand = np.einsum("si,kij,sj->ks", probe, cand, probe).min(axis=0)
        v_new = np.einsum("si,kij,sj->ks", probe, next_p, probe).min(axis=0)
        losses.append(float(np.max((v_new - v_cand) / pnorm2)))
        change = float(np.max(np.abs(v_new - v_old)) / max(float(np.max(np.abs(v_new))), 1e-300))
        changes.append(change)
        same = change <= rtol and _same_set(next_p, next_m, mats, modes, rtol)
        v_old = v_new
        mats, gains, modes = next_p, next_k, next_m
        sizes.append(len(keep))
        if progress is not None:
            progress(step, len(keep))
        quiet = quiet + 1 if same else 0
        if step >= min_steps and quiet >= patience:
            converged = True
            break
    return SRSResult(
        final=RiccatiSet(P=mats, K=gains, mode=modes),
        sizes=tuple(sizes),
        steps=step,
        converged=converged,
        elapsed_s=time.perf_counter() - t0,
        sdp_solves=tester.solves - solves0,
        epsilon=epsilon,
        stop_reason=FIXED_POINT if converged else STEP_LIMIT,
        scaling=scaling,
        hold_steps=hold_steps,
        value_changes=tuple(changes),
        pruning_loss=tuple(losses),
    )


def anti_chatter_xi(time_since_switch: float, t_xi: float) -> float:
    """Anti-chattering variable of eq. 2.15.

    .. math:: \\xi = 1 - \\frac{\\Delta t}{T_\\xi}, \\quad \\Delta t \\in [0, T_\\xi],

    and 0 once :math:`\\Delta t > T_\\xi`.

    Parameters
    ----------
    time_since_switch : float
        Time since the last mode switch (s).
    t_xi : float
        :math:`T_\\xi` (s); 0 disables the term.

    Returns
    -------
    float
        In [0, 1].
    """
    if t_xi <= 0:
        return 0.0
    return float(min(1.0, max(0.0, 1.0 - time_since_switch / t_xi)))


@dataclass(frozen=True)
class Decision:
    """One online SLQR decision.

    Attributes
    ----------
    mode : int
        Chosen mode (1 manual, 2 autonomous).
    index : int
        Index of the minimizing matrix in the set.
    value : float
        :math:`V(Z)` of eq. 2.13 including the anti-chattering penalty.
    input : ndarray, shape (m,)
        :math:`U = -K Z` of eq. 2.14 for the chosen matrix.
    """

    mode: int
    index: int
    value: float
    input: np.ndarray


@dataclass
class SwitchedPolicy:
    """Online mode selection (eq. 2.13 with eq. 2.15) and input (eq. 2.14).

    The cost of every matrix whose mode differs from the current one is increased by
    :math:`Q_\\xi \\xi` with :math:`\\xi` from :func:`anti_chatter_xi`, so a switch is
    taken within :math:`T_\\xi` of the last one only if it saves more than
    :math:`Q_\\xi \\xi`.

    Parameters
    ----------
    riccati : RiccatiSet
    q_xi : float
        Gain :math:`Q_\\xi` of the anti-chattering term.
    t_xi : float
        :math:`T_\\xi` (s).
    mode : int
        Initial mode.
    """

    riccati: RiccatiSet
    q_xi: float = 0.0
    t_xi: float = 0.0
    mode: int = 2
    since_switch: float = 1e9

    def decide(self, z: np.ndarray, dt: float) -> Decision:
        """Pick the mode and input for compound state ``z`` (shape (n,)), then advance time."""
        vals = np.einsum("i,kij,j->k", z, self.riccati.P, z)
        xi = anti_chatter_xi(self.since_switch, self.t_xi)
        if xi > 0.0 and self.q_xi > 0.0:
            vals = vals + self.q_xi * xi * (self.riccati.mode != self.mode)
        i = int(np.argmin(vals))
        mode = int(self.riccati.mode[i])
        if mode != self.mode:
            self.mode = mode
            self.since_switch = 0.0
        else:
            self.since_switch += dt
        return Decision(mode=mode, index=i, value=float(vals[i]), input=-self.riccati.K[i] @ z)
