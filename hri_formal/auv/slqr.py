"""Switched LQR: switched Riccati sets, redundancy pruning and the online policy.

Implements section 2.3.3 of the thesis (after Zhang, Hu and Abate, "On the value functions
of the discrete-time switched LQR problem", IEEE TAC 54(11), 2009):

- the switched Riccati set (SRS) recursion of eq. 2.12,
  :math:`\\mathcal H_k = \\{\\rho_\\sigma(P) : \\sigma \\in \\mathbb M, P \\in \\mathcal H_{k+1}\\}`
  with the Riccati map :math:`\\rho_\\sigma` of eq. 2.11 (:func:`hri_formal.auv.lqr.riccati_map`);
- pruning: :math:`P_i` is :math:`\\varepsilon`-redundant in :math:`\\mathcal H` when some
  convex combination of the other matrices lies below :math:`P_i + \\varepsilon I`,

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
  subtracted after each step) until the pruned set stops changing; that set is used online;
- the online policy: mode and matrix from eq. 2.13 plus the anti-chattering term of
  eq. 2.15 added to the cost of the mode other than the current one, input from eq. 2.14.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import cvxpy as cp
import numpy as np

from hri_formal.errors import ScenarioError, SimulationError

__all__ = [
    "SwitchedLQRProblem",
    "RiccatiSet",
    "SRSResult",
    "RedundancyTester",
    "prune",
    "prune_scale",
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
    """

    A: tuple[np.ndarray, ...]
    B: tuple[np.ndarray, ...]
    Q: tuple[np.ndarray, ...]
    R: tuple[np.ndarray, ...]
    Qf: np.ndarray
    constant_state: bool = True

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

    @property
    def n(self) -> int:
        """State dimension."""
        return int(self.Qf.shape[0])

    @property
    def modes(self) -> tuple[int, ...]:
        """Mode labels 1..M."""
        return tuple(range(1, len(self.A) + 1))


@dataclass(frozen=True)
class RiccatiSet:
    """A (pruned) switched Riccati set with the data needed online.

    Attributes
    ----------
    P : ndarray, shape (K, n, n)
        Matrices of the set.
    K : ndarray, shape (K, m, n)
        Gain of eq. 2.14 for each matrix (computed from its successor).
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


@dataclass(frozen=True)
class SRSResult:
    """Result of the offline switched-Riccati computation.

    Attributes
    ----------
    final : RiccatiSet
        Pruned set at convergence (or at ``max_steps``), used online.
    sizes : tuple of int
        Pruned set size after each backward step.
    steps : int
        Backward steps computed.
    converged : bool
        Whether the stopping rule was met before ``max_steps``.
    elapsed_s : float
        Wall time (s).
    sdp_solves : int
        Number of semidefinite programs solved.
    epsilon : float
        Redundancy tolerance used.
    last_change : float
        Largest change of the value function on the probe states in the last step beyond
        the epsilon band, relative to its largest magnitude (see
        :func:`switched_riccati_sets`).
    changes : tuple of float
        The same measure after every step.
    """

    final: RiccatiSet
    sizes: tuple[int, ...]
    steps: int
    converged: bool
    elapsed_s: float
    sdp_solves: int
    epsilon: float
    last_change: float = float("inf")
    changes: tuple[float, ...] = ()


@dataclass
class RedundancyTester:
    """Decides epsilon-redundancy by SDP, reusing compiled cvxpy problems.

    For a candidate :math:`P_0` and others :math:`P_1..P_k` it solves

    .. math::

        t^\\star = \\max_{\\lambda, t}\\ t \\quad \\text{s.t.}\\quad
        P_0 + \\varepsilon I - \\textstyle\\sum_j \\lambda_j P_j \\succeq t I,\\
        \\lambda \\ge 0,\\ \\mathbf 1^T \\lambda = 1,

    on matrices scaled to unit norm, and reports redundancy when
    :math:`t^\\star \\ge -\\text{tol}`.

    Parameters
    ----------
    tol : float
        Feasibility tolerance on the scaled problem.
    """

    tol: float = 1e-7
    solves: int = 0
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
        except cp.error.SolverError as exc:  # pragma: no cover - solver failure
            raise SimulationError(f"SDP solver failed: {exc}") from exc
        if prob.status not in ("optimal", "optimal_inaccurate"):
            raise SimulationError(f"SDP status {prob.status}")
        return float(prob.value)

    def is_redundant(self, p0: np.ndarray, others: Sequence[np.ndarray], eps: float) -> bool:
        """Whether ``p0`` is eps-redundant with respect to ``others`` (decided by SDP)."""
        return self.margin(p0, others, eps) >= -self.tol


def _sample_bank(n: int, count: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    z = rng.standard_normal((count, n))
    return np.vstack([np.eye(n), z / np.linalg.norm(z, axis=1, keepdims=True)])


def prune_scale(mats: np.ndarray) -> np.ndarray:
    """Per-coordinate scale :math:`d` (shape (n,)) used by :func:`prune`.

    :math:`d_i` is the largest diagonal entry :math:`|P_{ii}|` over the set, floored at
    ``1e-9`` times the overall largest one so that unweighted coordinates stay finite.
    """
    diag = np.max(np.abs(np.diagonal(mats, axis1=1, axis2=2)), axis=0)
    return np.maximum(diag, 1e-9 * max(float(diag.max()), 1e-300))


def prune(
    mats: np.ndarray,
    eps: float,
    tester: RedundancyTester,
    samples: np.ndarray | None = None,
    order: np.ndarray | None = None,
    scaled: bool = True,
) -> np.ndarray:
    """Return the indices of the matrices kept after removing eps-redundant ones.

    Matrices are examined one at a time (largest trace first unless ``order`` is given);
    each is removed if it is eps-redundant with respect to the matrices still kept.

    Epsilon is applied in scaled coordinates when ``scaled`` (default): with
    :math:`D = \\operatorname{diag}(d)` from :func:`prune_scale`, matrices are tested as
    :math:`D^{-1/2} P D^{-1/2}`. Redundancy is coordinate dependent; an absolute
    :math:`\\varepsilon I` is meaningless when entries span 1e-2..1e5 as here (the cost
    is summed over 100 samples per second). The guarantee then reads, for every z,

    .. math::

        \\min_{kept} z^T P z \\le \\min_{all} z^T P z + \\varepsilon\\, z^T D z ,

    i.e. a relative error of at most epsilon on the largest diagonal cost of each
    coordinate (Zhang, Hu and Abate's bound in the scaled coordinates). ``scaled=False``
    gives the literal :math:`P + \\varepsilon I` test.

    Parameters
    ----------
    mats : ndarray, shape (K, n, n)
    eps : float
        Redundancy tolerance (0 for algebraic redundancy).
    tester : RedundancyTester
    samples : ndarray, shape (S, n), optional
        Directions (in scaled coordinates) for the non-redundancy certificate; unit vectors
        plus random directions by default.
    order : ndarray of int, optional
        Examination order.
    scaled : bool
        Apply epsilon in scaled coordinates (see above).

    Returns
    -------
    ndarray of int
        Sorted indices of the kept matrices.
    """
    k, n = mats.shape[0], mats.shape[1]
    if k <= 1:
        return np.arange(k)
    if scaled:
        w = 1.0 / np.sqrt(prune_scale(mats))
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
    ps: np.ndarray, a: np.ndarray, b: np.ndarray, q: np.ndarray, r: np.ndarray, steps: int
) -> tuple[np.ndarray, np.ndarray]:
    """Apply the Riccati map ``steps`` times to a stack ``ps`` (K, n, n) at once.

    Returns the stack after the last application and the gains of eq. 2.14 of the last
    application (computed from the matrices before it), shapes (K, n, n) and (K, m, n).
    """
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


def switched_riccati_sets(
    problem: SwitchedLQRProblem,
    epsilon: float = 0.1,
    max_steps: int = 5000,
    min_steps: int = 50,
    rtol: float = 1e-6,
    patience: int = 20,
    tester: RedundancyTester | None = None,
    hold_steps: int = 100,
) -> SRSResult:
    """Backward switched-Riccati recursion with pruning until the set stops changing.

    Modelling choice (a deviation from a per-sample recursion): the mode is held for
    ``hold_steps`` samples in the offline recursion, i.e. each backward step of eq. 2.12
    applies :math:`\\rho_\\sigma^{h}` (``h = hold_steps``) instead of :math:`\\rho_\\sigma`.
    With dt = 0.01 s and a per-sample recursion every possible switching instant within the
    closed-loop time constants (seconds, i.e. hundreds of samples) yields a distinct matrix
    that differs from its neighbours by one sample's cost, far more than epsilon = 0.1,
    so the pruned set grows with the horizon instead of settling. A hold of 1 s (a human
    cannot take over or hand back faster) keeps the set small; the online policy still
    evaluates eq. 2.13 every sample. ``hold_steps=1`` gives the literal recursion.

    Each step applies every mode's Riccati map to every matrix of the current set
    (eq. 2.12), then prunes eps-redundant matrices. The set is declared converged when,
    for ``patience`` consecutive steps, the value function it represents (eq. 2.13, after
    the relative-value shift, see module docstring) changes, beyond the pruning tolerance,
    by less than ``rtol`` relative to its largest magnitude on a fixed bank of 256 random
    and n unit states z:

    .. math::

        \\max_z \\big(|V_k(z) - V_{k+1}(z)| - \\varepsilon z^T D z\\big)_+
        \\le \\text{rtol} \\max_z |V_k(z)| .

    The value function, not the list of matrices, is the criterion, and changes within
    the epsilon band are not counted: the pruned set is only determined up to that band
    (which of two nearly equivalent matrices survives depends on the examination order),
    and in practice it can cycle between such alternatives.

    Parameters
    ----------
    problem : SwitchedLQRProblem
    epsilon : float
        Redundancy tolerance (0.1 in the thesis).
    max_steps, min_steps : int
        Bounds on the number of backward steps.
    rtol : float
        Per-step relative change of the value function below which the set counts as
        unchanged.
    patience : int
        Consecutive unchanged steps required.
    tester : RedundancyTester, optional
        Re-use compiled SDPs across calls.
    hold_steps : int
        Samples per backward step during which the mode is held (see above).

    Returns
    -------
    SRSResult
    """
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
    last_change = float("inf")
    probe = _sample_bank(n, 256, 2)
    v_old = np.full(probe.shape[0], np.inf)
    changes: list[float] = []
    for step in range(1, max_steps + 1):
        new_p: list[np.ndarray] = []
        new_kl: list[np.ndarray] = []
        new_ml: list[np.ndarray] = []
        mode_data = zip(problem.A, problem.B, problem.Q, problem.R, strict=True)
        for s, (a, b, q, r) in enumerate(mode_data):
            ps, ks = _riccati_hold(mats, a, b, q, r, hold_steps)
            new_p.append(ps)
            new_kl.append(ks)
            new_ml.append(np.full(len(mats), s + 1))
        cand = np.concatenate(new_p)
        new_k = np.concatenate(new_kl)
        new_m = np.concatenate(new_ml)
        if problem.constant_state:
            cand[:, -1, -1] -= cand[:, -1, -1].min()
        keep = prune(cand, epsilon, tester, samples)
        next_p = cand[keep]
        next_k = new_k[keep]
        next_m = new_m[keep]
        # value function (eq. 2.13) on the probe states, change beyond the epsilon band
        v_new = np.einsum("si,kij,sj->ks", probe, next_p, probe).min(axis=0)
        band = epsilon * np.einsum("si,i,si->s", probe, prune_scale(cand), probe)
        excess = np.maximum(np.abs(v_new - v_old) - band, 0.0)
        last_change = float(np.max(excess) / max(float(np.max(np.abs(v_new))), 1e-300))
        same = last_change < rtol
        changes.append(last_change)
        v_old = v_new
        mats, gains, modes = next_p, next_k, next_m
        sizes.append(len(keep))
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
        last_change=last_change,
        changes=tuple(changes),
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
