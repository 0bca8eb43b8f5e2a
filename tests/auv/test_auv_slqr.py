import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hri_formal.auv.lqr import riccati_map
from hri_formal.auv.slqr import (
    RedundancyTester,
    RiccatiSet,
    SwitchedLQRProblem,
    SwitchedPolicy,
    anti_chatter_xi,
    prune,
    prune_scale,
    switched_riccati_sets,
)

TESTER = RedundancyTester()  # compiled SDPs are reused across tests


def _pd(rng, n, lo=0.5):
    a = rng.standard_normal((n, n))
    return a @ a.T + lo * np.eye(n)


# --- SDP verdicts on constructed cases ------------------------------------------------


def test_convex_combination_below_is_redundant():
    p1 = np.diag([1.0, 4.0])
    p2 = np.diag([4.0, 1.0])
    # neither p1 nor p2 is below p0, but their average (2.5, 2.5) is
    p0 = np.diag([2.6, 2.6])
    assert np.linalg.eigvalsh(p0 - p1).min() < 0 and np.linalg.eigvalsh(p0 - p2).min() < 0
    assert TESTER.is_redundant(p0, [p1, p2], eps=0.0)


def test_matrix_below_every_combination_is_not_redundant():
    p1 = np.diag([1.0, 4.0])
    p2 = np.diag([4.0, 1.0])
    p0 = np.diag([2.4, 2.4])  # at z = (1, 1) p0 gives 4.8 < 5 = any convex combination
    assert not TESTER.is_redundant(p0, [p1, p2], eps=0.0)
    # ... but it is 0.1-redundant: p0 + 0.1 I = 2.5 I is above the average
    assert TESTER.is_redundant(p0, [p1, p2], eps=0.1)
    assert not TESTER.is_redundant(p0, [p1, p2], eps=0.05)


def test_sdp_agrees_with_exact_two_matrix_criterion():
    """For commuting (diagonal) matrices the SDP reduces to a scalar check we can do by hand."""
    rng = np.random.default_rng(7)
    for _ in range(20):
        d1, d2, d0 = rng.uniform(0.5, 5, 3), rng.uniform(0.5, 5, 3), rng.uniform(0.5, 5, 3)
        lams = np.linspace(0, 1, 2001)
        exact = any(np.all(d0 - (lam * d1 + (1 - lam) * d2) >= 1e-9) for lam in lams)
        clear = max(np.min(d0 - (lam * d1 + (1 - lam) * d2)) for lam in lams)
        if abs(clear) < 1e-3:
            continue  # too close to the boundary to call
        assert TESTER.is_redundant(np.diag(d0), [np.diag(d1), np.diag(d2)], 0.0) == exact


def test_compiled_problems_are_reused():
    t = RedundancyTester()
    rng = np.random.default_rng(1)
    for _ in range(3):
        t.is_redundant(_pd(rng, 3), [_pd(rng, 3), _pd(rng, 3)], 0.0)
    assert len(t._cache) == 1 and t.solves == 3


# --- pruning properties ---------------------------------------------------------------


@st.composite
def matrix_sets(draw):
    n = draw(st.integers(2, 4))
    k = draw(st.integers(2, 9))
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    base = _pd(rng, n, 1.0)
    mats = [base + 0.3 * _pd(rng, n, 0.0) * draw(st.floats(0.0, 1.0)) for _ in range(k)]
    return np.array(mats), seed


@settings(max_examples=40, deadline=None)
@given(matrix_sets(), st.sampled_from([0.0, 0.1, 0.5]), st.sampled_from(["none", "diagonal"]))
def test_pruning_keeps_value_within_epsilon(data, eps, scaling):
    mats, seed = data
    keep = prune(mats, eps, TESTER, scaling=scaling)
    assert len(keep) >= 1
    d = prune_scale(mats) if scaling == "diagonal" else np.ones(mats.shape[1])
    rng = np.random.default_rng(seed + 1)
    z = rng.standard_normal((500, mats.shape[1]))
    v_all = np.einsum("si,kij,sj->ks", z, mats, z).min(axis=0)
    v_keep = np.einsum("si,kij,sj->ks", z, mats[keep], z).min(axis=0)
    # each of the r removals adds at most eps z'Dz (they can chain, see prune's docstring)
    removed = len(mats) - len(keep)
    bound = removed * eps * np.einsum("si,i,si->s", z, d, z)
    assert np.all(v_keep >= v_all - 1e-9 * np.abs(v_all))
    assert np.all(v_keep <= v_all + bound + 1e-6 * np.abs(v_all))


@settings(max_examples=40, deadline=None)
@given(matrix_sets())
def test_pruning_never_drops_a_unique_minimizer(data):
    mats, seed = data
    keep = set(prune(mats, 0.0, TESTER).tolist())
    rng = np.random.default_rng(seed + 2)
    z = rng.standard_normal((2000, mats.shape[1]))
    vals = np.einsum("si,kij,sj->ks", z, mats, z)
    order = np.sort(vals, axis=0)
    strict = order[1] - order[0] > 1e-6 * np.abs(order[0])
    for s in np.flatnonzero(strict):
        assert int(np.argmin(vals[:, s])) in keep


def test_exact_duplicates_and_dominated_are_removed():
    p = np.diag([1.0, 2.0])
    mats = np.array([p, p.copy(), p + np.eye(2), np.diag([2.0, 1.0])])
    keep = prune(mats, 0.0, TESTER)
    assert len(keep) == 2 and 2 not in keep


# --- the recursion ---------------------------------------------------------------------


def test_constant_shift_commutes_with_each_mode_map(model):
    """rho(P + cE) = rho(P) + cE for the constant state: the basis of relative value iteration.

    Both for the optimized manual mode (Riccati map) and the fixed-gain autonomous mode
    (closed-loop Lyapunov map).
    """
    from hri_formal.auv.missions import ControlConfig, collaborative_problem
    from hri_formal.auv.slqr import _riccati_hold

    prob = collaborative_problem(model, ControlConfig())
    n = prob.n
    rng = np.random.default_rng(0)
    p = _pd(rng, n)[None]
    e = np.zeros((n, n))
    e[-1, -1] = 1.0
    for i, (a, b, q, r) in enumerate(zip(prob.A, prob.B, prob.Q, prob.R, strict=True)):
        g = prob.gain(i)
        lhs, _ = _riccati_hold(p + 7.5 * e, a, b, q, r, 1, g)
        rhs, _ = _riccati_hold(p, a, b, q, r, 1, g)
        assert np.allclose(lhs[0], rhs[0] + 7.5 * e, rtol=1e-10, atol=1e-8)
    # the fixed-gain map with steps=1 is one Riccati-free closed-loop step
    k = prob.gain(1)
    acl = prob.A[1] - prob.B[1] @ k
    want = prob.Q[1] + k.T @ prob.R[1] @ k + acl.T @ p[0] @ acl
    got, _ = _riccati_hold(p, prob.A[1], prob.B[1], prob.Q[1], prob.R[1], 1, k)
    assert np.allclose(got[0], want)
    assert np.allclose(
        riccati_map(p[0], *[prob.A[0], prob.B[0], prob.Q[0], prob.R[0]]),
        _riccati_hold(p, prob.A[0], prob.B[0], prob.Q[0], prob.R[0], 1)[0][0],
    )


def test_single_mode_set_converges_to_lqr():
    a = np.array([[1.0, 0.1], [0.0, 1.0]])
    b = np.array([[0.0], [0.1]])
    q, r = np.eye(2), np.eye(1)
    prob = SwitchedLQRProblem(A=(a,), B=(b,), Q=(q,), R=(r,), Qf=q, constant_state=False)
    res = switched_riccati_sets(prob, epsilon=0.0, hold_steps=10, max_steps=500, rtol=1e-10)
    from scipy.linalg import solve_discrete_are

    assert res.converged and len(res.final) == 1
    assert np.allclose(res.final.P[0], solve_discrete_are(a, b, q, r), rtol=1e-6)


def test_collaborative_set_reports_its_stop_reason(design):
    srs = design.srs
    # the utilization has a 500 s time constant: 40 steps of 10 s are no fixed point, and
    # the result says so instead of claiming convergence
    assert srs.stop_reason == "step limit" and not srs.converged
    assert srs.steps == design.config.max_riccati_steps == len(srs.sizes)
    assert 2 <= len(srs.final) <= 30
    assert set(srs.final.mode.tolist()) == {1, 2}
    # mode 2 is the autopilot as built: its gains in the set are the autopilot's
    auto = srs.final.mode == 2
    assert np.allclose(srs.final.K[auto][:, :, :9], design.auto.K)
    assert np.allclose(srs.final.K[auto][:, :, 9:], 0.0)


def test_fixed_point_is_reported_only_when_reached():
    a = np.array([[1.0, 0.1], [0.0, 1.0]])
    b = np.array([[0.0], [0.1]])
    q, r = np.eye(2), np.eye(1)
    prob = SwitchedLQRProblem(A=(a,), B=(b,), Q=(q,), R=(r,), Qf=q, constant_state=False)
    done = switched_riccati_sets(prob, epsilon=0.0, hold_steps=10, max_steps=500, rtol=1e-10)
    assert done.converged and done.stop_reason == "fixed point" and done.steps < 500
    assert done.value_changes[-1] <= 1e-10
    capped = switched_riccati_sets(prob, epsilon=0.0, hold_steps=10, max_steps=5, rtol=1e-10)
    assert not capped.converged and capped.stop_reason == "step limit" and capped.steps == 5


def test_fixed_gain_mode_evaluates_the_given_controller():
    """A mode with a fixed gain converges to the closed-loop Lyapunov solution."""
    from scipy.linalg import solve_discrete_lyapunov

    a = np.array([[1.0, 0.1], [0.0, 1.0]])
    b = np.array([[0.0], [0.1]])
    q, r = np.eye(2), np.eye(1)
    k = np.array([[1.0, 1.5]])
    prob = SwitchedLQRProblem(
        A=(a,), B=(b,), Q=(q,), R=(r,), Qf=q, constant_state=False, fixed_gains=(k,)
    )
    res = switched_riccati_sets(prob, epsilon=0.0, hold_steps=20, max_steps=2000, rtol=1e-12)
    acl = a - b @ k
    want = solve_discrete_lyapunov(acl.T, q + k.T @ r @ k)
    assert res.converged
    assert np.allclose(res.final.P[0], want, rtol=1e-8)
    assert np.allclose(res.final.K[0], k)


def test_mode_hold_is_the_value_of_block_constant_switching():
    """hold_steps = h: the set's value is the best cost over mode sequences held h samples."""
    import itertools

    from hri_formal.auv.lqr import riccati_map

    rng = np.random.default_rng(3)
    n = 2
    a = [np.eye(n) + 0.1 * rng.standard_normal((n, n)) for _ in range(2)]
    b = [rng.standard_normal((n, 1)) for _ in range(2)]
    q = [_pd(rng, n, 0.1) for _ in range(2)]
    r = [np.eye(1) * 2.0, np.eye(1) * 0.5]
    qf = _pd(rng, n, 0.5)
    h, blocks = 3, 3
    prob = SwitchedLQRProblem(
        A=tuple(a), B=tuple(b), Q=tuple(q), R=tuple(r), Qf=qf, constant_state=False
    )
    res = switched_riccati_sets(prob, epsilon=0.0, hold_steps=h, max_steps=blocks, min_steps=1)
    assert res.steps == blocks
    zs = rng.standard_normal((200, n))
    best = np.full(len(zs), np.inf)
    for seq in itertools.product(range(2), repeat=blocks):
        p = qf
        for s in reversed(seq):  # backward in time
            for _ in range(h):
                p = riccati_map(p, a[s], b[s], q[s], r[s])
        best = np.minimum(best, np.einsum("si,ij,sj->s", zs, p, zs))
    assert np.allclose(res.final.value(zs), best, rtol=1e-9)
    # and differs from the per-sample recursion over the same horizon (h = 1, h*blocks steps)
    per_sample = switched_riccati_sets(
        prob, epsilon=0.0, hold_steps=1, max_steps=h * blocks, min_steps=1
    )
    assert np.all(per_sample.final.value(zs) <= best + 1e-9)


# --- online policy -----------------------------------------------------------------------


def test_anti_chatter_xi():
    assert anti_chatter_xi(0.0, 10.0) == 1.0
    assert anti_chatter_xi(5.0, 10.0) == pytest.approx(0.5)
    assert anti_chatter_xi(20.0, 10.0) == 0.0
    assert anti_chatter_xi(1.0, 0.0) == 0.0


def _two_mode_set():
    # mode 1 cheaper along e1, mode 2 cheaper along e2
    p = np.array([np.diag([1.0, 3.0]), np.diag([3.0, 1.0])])
    return RiccatiSet(P=p, K=np.zeros((2, 1, 2)), mode=np.array([1, 2]))


def _switches(policy, zs, dt=0.01):
    modes = [policy.decide(z, dt).mode for z in zs]
    return modes, sum(m1 != m0 for m0, m1 in zip(modes, modes[1:], strict=False))


def test_anti_chattering_suppresses_switching_within_t_xi():
    # a state oscillating around the switching surface every 3 samples
    zs = [np.array([1.0, 1.0 + (0.01 if (k // 3) % 2 else -0.01)]) for k in range(600)]
    free = SwitchedPolicy(_two_mode_set(), q_xi=0.0, t_xi=0.0, mode=2)
    _, n_free = _switches(free, zs)
    assert n_free > 100
    damped = SwitchedPolicy(_two_mode_set(), q_xi=1.0, t_xi=2.0, mode=2)
    modes, n_damped = _switches(damped, zs)
    # at most one switch per T_xi = 2 s = 200 samples
    assert n_damped <= 600 // 200 + 1
    idx = [k for k in range(1, 600) if modes[k] != modes[k - 1]]
    assert all(b - a >= 100 for a, b in zip(idx, idx[1:], strict=False))


def test_anti_chattering_still_allows_large_gains():
    pol = SwitchedPolicy(_two_mode_set(), q_xi=1.0, t_xi=10.0, mode=2)
    pol.decide(np.array([0.0, 1.0]), 0.01)  # stays in 2
    pol.since_switch = 0.0  # just switched
    d = pol.decide(np.array([10.0, 0.0]), 0.01)  # mode 1 is 200 cheaper: switch anyway
    assert d.mode == 1
