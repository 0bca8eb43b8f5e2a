import numpy as np
import pytest
from scipy.linalg import solve_discrete_are

from hri_formal.auv.lqr import dlqr, lqr_gain, riccati_map

WEIGHTS = [
    ((10, 0, 10, 1, 1, 1, 1, 1), (1000, 500, 1)),  # autonomous (ch. 2)
    ((10, 0, 10, 1, 1, 1, 1, 1), (1250, 100, 10)),  # manual (ch. 2)
    ((10, 0, 10, 1, 1, 1, 1, 1), (50, 50, 1)),  # ch. 3
]


@pytest.mark.parametrize("q,r", WEIGHTS)
def test_lqr_matches_scipy_dare(model, q, r):
    Q, R = np.diag(q).astype(float), np.diag(r).astype(float)
    res = dlqr(model.A, model.B, Q, R)
    P = solve_discrete_are(model.A, model.B, Q, R)
    K = np.linalg.solve(R + model.B.T @ P @ model.B, model.B.T @ P @ model.A)
    assert np.allclose(res.P, P, rtol=1e-7, atol=1e-9 * np.abs(P).max())
    assert np.allclose(res.K, K, rtol=1e-6, atol=1e-9)
    assert np.max(np.abs(res.eigs)) < 1.0
    # the fixed point of the Riccati map of eq. 2.11
    assert np.allclose(riccati_map(P, model.A, model.B, Q, R), P, rtol=1e-8, atol=1e-6)


def test_hand_derived_scalar_case():
    # x+ = x + u, q = r = 1: P = (1 + sqrt 5) / 2, K = P / (1 + P)
    res = dlqr(np.array([[1.0]]), np.array([[1.0]]), np.eye(1), np.eye(1))
    p = (1 + 5**0.5) / 2
    assert res.P[0, 0] == pytest.approx(p, rel=1e-12)
    assert res.K[0, 0] == pytest.approx(p / (1 + p), rel=1e-12)
    assert lqr_gain(res.P, np.eye(1), np.eye(1), np.eye(1))[0, 0] == pytest.approx(p / (1 + p))
