import math

import numpy as np
import pytest

from hri_formal.auv.currents import BandCurrent, UniformCurrent
from hri_formal.auv.linearize import full_state
from hri_formal.auv.vehicle import DATA_FILE, load_vehicle, rk4_step, saturate, vehicle_derivative
from hri_formal.errors import ScenarioError


def _run(vehicle, model, du, seconds, current=None):
    s = model.trim.state.copy()
    u = model.trim.inputs + np.asarray(du, dtype=float)
    for _ in range(int(seconds / 0.01)):
        s = rk4_step(vehicle, s, u, 0.01, current)
    return s


def test_data_file_cites_prestero(vehicle):
    text = DATA_FILE.read_text()
    assert "Prestero" in text and "4.13" in text
    assert vehicle.mass == pytest.approx(30.48)
    # symmetric mass matrix, positive definite
    m = vehicle.mass_matrix
    assert np.allclose(m, m.T)
    assert np.all(np.linalg.eigvalsh(m) > 0)


def test_trim_is_an_equilibrium(vehicle, model):
    d = vehicle_derivative(vehicle, model.trim.state, model.trim.inputs)
    assert np.abs(d[2:]).max() < 1e-8  # no depth or attitude change, no accelerations
    assert d[0] == pytest.approx(
        model.trim.u0 * math.cos(model.trim.theta0) + model.trim.w0 * math.sin(model.trim.theta0)
    )


def test_positive_stern_plane_pitches_nose_down_and_dives(vehicle, model):
    # Prestero: Z_uuds < 0, M_uuds < 0 -> nose down, vehicle goes deeper (z grows, NED)
    s = _run(vehicle, model, [math.radians(5), 0, 0], 0.5)
    assert s[10] < 0  # q
    assert s[4] < model.trim.theta0
    s = _run(vehicle, model, [math.radians(5), 0, 0], 5.0)
    assert s[2] > 1.0
    s = _run(vehicle, model, [-math.radians(5), 0, 0], 5.0)
    assert s[2] < -1.0


def test_positive_rudder_turns_to_port(vehicle, model):
    # Prestero: Y_uudr > 0, N_uudr < 0 -> negative yaw rate (psi decreases)
    s = _run(vehicle, model, [0, math.radians(5), 0], 3.0)
    assert s[11] < 0 and s[5] < -0.1
    s = _run(vehicle, model, [0, -math.radians(5), 0], 3.0)
    assert s[11] > 0 and s[5] > 0.1


def test_more_rpm_goes_faster(vehicle, model):
    # open loop the vehicle is unstable in pitch, so look at the first seconds only
    s = _run(vehicle, model, [0, 0, 300], 2.0)
    assert s[6] > model.trim.u0 + 0.02
    s = _run(vehicle, model, [0, 0, -300], 2.0)
    assert s[6] < model.trim.u0 - 0.02


def test_cross_current_pushes_sideways(vehicle, model):
    s0 = model.trim.state.copy()  # heading +x
    s = _run(vehicle, model, [0, 0, 0], 10.0, UniformCurrent((0.0, 0.3, 0.0)))
    assert s[1] == pytest.approx(3.0, abs=1e-6)  # drift only: hydrodynamics unchanged
    assert s[0] == pytest.approx(_run(vehicle, model, [0, 0, 0], 10.0)[0])
    band = BandCurrent(center_x=1000.0, width=10.0)
    s = _run(vehicle, model, [0, 0, 0], 5.0, band)  # band far away: no drift
    assert abs(s[1] - s0[1]) < 1e-9


def test_saturation(vehicle):
    u = saturate(vehicle, np.array([1.0, -1.0, 1e5]))
    assert u[0] == vehicle.fin_max and u[1] == -vehicle.fin_max and u[2] == vehicle.rpm_max
    assert saturate(vehicle, np.array([0, 0, -50]))[2] == vehicle.rpm_min


def test_missing_vehicle_file_is_a_scenario_error(tmp_path):
    with pytest.raises(ScenarioError, match="cannot read"):
        load_vehicle(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text(DATA_FILE.read_text().replace("mass: 30.48", "mas: 30.48"))
    with pytest.raises(ScenarioError, match="mass"):
        load_vehicle(bad)


def test_full_state_roundtrip(model):
    x = np.arange(8) * 0.01
    from hri_formal.auv.linearize import reduce_state

    assert np.allclose(reduce_state(model.trim, full_state(model.trim, x)), x)
