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
@given(matrix_sets(), st.sampled_from([0.0, 0.1, 0.5]))
def test_pruning_keeps_value_within_epsilon(data, eps):
    mats, seed = data
    keep = prune(mats, eps, TESTER)
    assert len(keep) >= 1
    d = prune_scale(mats)
    rng = np.random.default_rng(seed + 1)
    z = rng.standard_normal((500, mats.shape[1]))
    v_all = np.einsum("si,kij,sj->ks", z, mats, z).min(axis=0)
    v_keep = np.einsum("si,kij,sj->ks", z, mats[keep], z).min(axis=0)
    bound = eps * np.einsum("si,i,si->s", z, d, z)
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
    keep = prune(mats, 0.0, TESTER, scaled=False)
    assert len(keep) == 2 and 2 not in keep


# --- the recursion ---------------------------------------------------------------------


def test_constant_shift_commutes_with_riccati_map(model):
    """rho(P + cE) = rho(P) + cE for the constant state: the basis of relative value iteration."""
    from hri_formal.auv.missions import ControlConfig, collaborative_problem

    prob = collaborative_problem(model, ControlConfig())
    rng = np.random.default_rng(0)
    p = _pd(rng, 10)
    e = np.zeros((10, 10))
    e[-1, -1] = 1.0
    for a, b, q, r in zip(prob.A, prob.B, prob.Q, prob.R, strict=True):
        lhs = riccati_map(p + 7.5 * e, a, b, q, r)
        assert np.allclose(lhs, riccati_map(p, a, b, q, r) + 7.5 * e, rtol=1e-10, atol=1e-8)


def test_single_mode_set_converges_to_lqr():
    a = np.array([[1.0, 0.1], [0.0, 1.0]])
    b = np.array([[0.0], [0.1]])
    q, r = np.eye(2), np.eye(1)
    prob = SwitchedLQRProblem(A=(a,), B=(b,), Q=(q,), R=(r,), Qf=q, constant_state=False)
    res = switched_riccati_sets(prob, epsilon=0.0, hold_steps=10, max_steps=500, rtol=1e-10)
    from scipy.linalg import solve_discrete_are

    assert res.converged and len(res.final) == 1
    assert np.allclose(res.final.P[0], solve_discrete_are(a, b, q, r), rtol=1e-6)


def test_collaborative_set_is_small_and_converged(design):
    srs = design.srs
    assert srs.converged
    assert 2 <= len(srs.final) <= 30
    assert set(srs.final.mode.tolist()) == {1, 2}
    assert max(srs.sizes) <= 30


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
