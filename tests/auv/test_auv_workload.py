import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hri_formal.auv.workload import utilization_matrix, utilization_series, utilization_step
from hri_formal.errors import ScenarioError


@given(
    st.lists(st.booleans(), min_size=1, max_size=400),
    st.floats(0.0, 1.0),
    st.floats(0.001, 5.0),
    st.floats(5.0, 1000.0),
)
def test_utilization_stays_in_unit_interval(engaged, g0, dt, tau):
    g = utilization_series(np.array(engaged), dt, tau, g0)
    assert np.all(g >= 0.0) and np.all(g <= 1.0)


def test_matrix_form_equals_step():
    for b in (True, False):
        m = utilization_matrix(b, 0.01, 500.0)
        assert (m @ np.array([0.3, 1.0]))[0] == pytest.approx(utilization_step(0.3, b, 0.01, 500.0))
        assert np.allclose(m[1], [0.0, 1.0])


def test_full_engagement_470_s_gives_thesis_value():
    # thesis: manual mode, 470 s, tau = 500 s -> final utilization 0.61
    g = utilization_series(np.ones(47000, dtype=bool), 0.01, 500.0)[-1]
    assert g == pytest.approx(1 - math.exp(-470 / 500), abs=1e-3)
    assert round(g, 2) == 0.61


def test_bad_parameters():
    with pytest.raises(ScenarioError):
        utilization_step(0.0, True, 1.0, 0.0)
