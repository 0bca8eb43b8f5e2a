import math

import numpy as np
import pytest

from hri_formal.auv.currents import BandCurrent
from hri_formal.auv.guidance import (
    DriftObserver,
    RouteProgress,
    cross_track_current,
    path_point,
)
from hri_formal.errors import ScenarioError


def test_path_point_signs_and_lengths():
    # segment along +x (north): east of it (y > 0) is starboard, e > 0
    pp = path_point(np.array([0.0, 0.0]), np.array([100.0, 0.0]), 30.0, 4.0)
    assert pp.psi_path == 0.0 and pp.along == 30.0 and pp.cross == 4.0 and pp.length == 100.0
    # segment along +y (east): starboard is -x
    pp = path_point(np.array([0.0, 0.0]), np.array([0.0, 50.0]), -2.0, 10.0)
    assert pp.psi_path == pytest.approx(math.pi / 2)
    assert pp.along == pytest.approx(10.0) and pp.cross == pytest.approx(2.0)


def test_cross_track_current_component():
    assert cross_track_current((0.0, 0.3, 0.0), 0.0) == pytest.approx(0.3)
    assert cross_track_current((0.0, 0.3, 0.0), math.pi / 2) == pytest.approx(0.0, abs=1e-12)
    assert cross_track_current((0.3, 0.0, 0.0), math.pi / 2) == pytest.approx(-0.3)


def test_route_reaches_and_misses():
    wps = np.array([[100.0, 0.0, 5.0], [200.0, 0.0, 5.0]])
    r = RouteProgress(wps, np.array([0.0, 0.0, 5.0]), radius=5.0)
    assert r.update(np.array([50.0, 0.0, 5.0]), 1.0).along == 50.0
    r.update(np.array([97.0, 0.0, 5.0]), 2.0)  # within 5 m: reached
    assert r.outcome == ["reached", None] and r.active == 1
    pp = r.update(np.array([150.0, 9.0, 5.0]), 3.0)
    assert pp.cross == pytest.approx(9.0)
    assert r.update(np.array([201.0, 9.0, 5.0]), 4.0) is None  # passed 9 m off: missed
    assert r.outcome == ["reached", "missed"] and r.event_time == [2.0, 4.0] and r.done


def test_drift_observer_is_a_first_order_filter():
    obs = DriftObserver(time_constant=5.0)
    for _ in range(500):  # 5 s at 100 Hz
        obs.update(0.3, 0.01)
    assert obs.estimate == pytest.approx(0.3 * (1 - math.exp(-1)), rel=0.01)
    with pytest.raises(ScenarioError, match="observer"):
        DriftObserver(0.0)


def test_band_edge_smoothing():
    sharp = BandCurrent(edge=0.0)
    smooth = BandCurrent(edge=50.0)
    assert sharp(99.9, 0, 0) == (0.0, 0.3, 0.0) and sharp(100.1, 0, 0) == (0.0, 0.0, 0.0)
    assert smooth.strength(100.0) == pytest.approx(0.5)
    assert smooth.strength(74.9) == 1.0 and smooth.strength(125.1) == 0.0
    xs = np.linspace(-200, 200, 40001)
    f = np.array([smooth.strength(x) for x in xs])
    assert np.max(np.abs(np.diff(f))) < 1e-3  # continuous
    # same total transport across the band as the sharp edge
    g = np.array([sharp.strength(x) for x in xs])
    assert np.trapezoid(f, xs) == pytest.approx(np.trapezoid(g, xs), rel=1e-3)
    with pytest.raises(ScenarioError, match="edge"):
        BandCurrent(edge=300.0)
