import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hri_formal.auv.linearize import REDUCED_STATES, full_state, reduce_state, zoh
from hri_formal.auv.vehicle import rk4_step, vehicle_derivative

IDX = list(REDUCED_STATES)


def test_appendix_b_kinematic_rows(model):
    """Rows of Appendix B that follow from the kinematics alone."""
    t = model.trim
    ac = model.Ac
    assert ac[0, 1] == pytest.approx(
        -t.u0 * math.cos(t.theta0) - t.w0 * math.sin(t.theta0), rel=1e-6
    )
    assert ac[0, 3] == pytest.approx(-math.sin(t.theta0), rel=1e-5)
    assert ac[0, 5] == pytest.approx(math.cos(t.theta0), rel=1e-6)
    assert ac[1, 6] == pytest.approx(1.0, rel=1e-6)  # theta' = q
    assert ac[2, 7] == pytest.approx(1.0 / math.cos(t.theta0), rel=1e-6)  # psi' = r / cos theta
    # decoupling at phi0 = v0 = 0: longitudinal and lateral subsystems
    lon, lat = [0, 1, 3, 5, 6], [2, 4, 7]
    assert np.abs(ac[np.ix_(lon, lat)]).max() < 1e-8
    assert np.abs(ac[np.ix_(lat, lon)]).max() < 1e-8
    assert np.abs(model.Bc[lon, 1]).max() < 1e-8  # rudder does not act longitudinally
    assert np.abs(model.Bc[lat][:, [0, 2]]).max() < 1e-8


def test_jacobian_against_finite_differences(vehicle, model):
    """f(x0 + h d) - A h d is O(h^2): the Jacobian is the derivative of the nonlinear model."""
    rng = np.random.default_rng(3)
    t = model.trim
    scale = np.array([1.0, 0.1, 0.1, 0.5, 0.3, 0.3, 0.1, 0.1])
    for _ in range(5):
        d = rng.standard_normal(8) * scale
        e = rng.standard_normal(3) * np.array([0.1, 0.1, 300.0])
        errs = []
        for h in (1e-2, 5e-3):
            f = vehicle_derivative(vehicle, full_state(t, h * d), t.inputs + h * e)[IDX]
            lin = model.Ac @ (h * d) + model.Bc @ (h * e)
            errs.append(np.linalg.norm(f - lin))
            assert np.linalg.norm(f - lin) < 0.05 * np.linalg.norm(lin)
        assert 3.0 < errs[0] / errs[1] < 5.0  # second-order remainder


def test_zoh_matches_continuous_system():
    """Exact ZOH against an ODE solve of the continuous linear model."""
    rng = np.random.default_rng(0)
    ac = rng.standard_normal((4, 4))
    bc = rng.standard_normal((4, 2))
    a, b = zoh(ac, bc, 0.05)
    x = rng.standard_normal(4)
    xd = x.copy()
    for k in range(20):
        u = np.array([math.sin(k), math.cos(2 * k)])
        sol = solve_ivp(lambda _t, y, u=u: ac @ y + bc @ u, (0, 0.05), x, rtol=1e-11, atol=1e-12)
        x = sol.y[:, -1]
        xd = a @ xd + b @ u
    assert np.allclose(x, xd, rtol=1e-7, atol=1e-9)


def _compare(vehicle, model, x, inputs, steps):
    t = model.trim
    s = full_state(t, x)
    xd = np.array(x, dtype=float)
    for k in range(steps):
        du = inputs(k)
        s = rk4_step(vehicle, s, t.inputs + du, model.dt)
        xd = model.A @ xd + model.B @ du
    return reduce_state(t, s), xd


@pytest.mark.parametrize(
    "x,du,steps",
    [
        # depth / pitch / speed for 3 s (stern plane and rpm)
        (
            [0.5, 0.02, 0.0, 0.05, 0.0, 0.01, 0.005, 0.0],
            lambda k: [0.02 * math.sin(0.05 * k), 0, 20.0],
            300,
        ),
    ],
)
def test_discrete_model_tracks_nonlinear_model(vehicle, model, x, du, steps):
    """X_{k+1} = A X_k + B U_k against the nonlinear model; the error is second order.

    The REMUS has strong quadratic damping (M_{q|q|} = -188), so the linear model is
    accurate only for small deviations: at 2 % of the nominal amplitudes the relative
    error is a few percent, and halving the amplitude quarters the error.
    """
    errs = []
    for amp in (0.02, 0.01):
        xn, xd = _compare(
            vehicle,
            model,
            amp * np.array(x),
            lambda k, amp=amp: amp * np.array(du(k), dtype=float),
            steps,
        )
        errs.append(np.linalg.norm(xn - xd))
        assert errs[-1] < 0.06 * np.linalg.norm(xn)
    assert 3.0 < errs[0] / errs[1] < 5.0


def test_discrete_model_tracks_nonlinear_lateral(vehicle, model):
    """Heading / sway / yaw for 1 s. Roll, dropped from the model as in the thesis, is
    excited at first order in a turn (m z_g u r), so here the bound is a plain 10 %."""
    x = 0.02 * np.array([0.0, 0.0, 0.05, 0.0, 0.02, 0.0, 0.0, 0.01])
    xn, xd = _compare(
        vehicle, model, x, lambda k: np.array([0.0, 0.0002 * math.cos(0.03 * k), 0.0]), 100
    )
    assert np.linalg.norm(xn - xd) < 0.10 * np.linalg.norm(xn)


def test_discretization_step(model):
    assert model.dt == 0.01 and model.A.shape == (8, 8) and model.B.shape == (8, 3)
    # series of the matrix exponential to second order in dt
    dt, ac, bc = 0.01, model.Ac, model.Bc
    assert np.allclose(model.A, np.eye(8) + dt * ac + dt**2 / 2 * ac @ ac, atol=2e-5)
    assert np.allclose(model.B, dt * bc + dt**2 / 2 * ac @ bc, atol=2e-5 * np.abs(bc).max())
