import numpy as np
import pytest

from hri_formal.auv.cache import load_srs, problem_hash, save_srs
from hri_formal.auv.missions import (
    ControlConfig,
    collaborative_problem,
    design_controllers,
    riccati_cache,
)


def test_riccati_set_round_trip_and_key(design, tmp_path):
    srs = design.srs
    prob = collaborative_problem(design)
    key = problem_hash(prob, {"epsilon": 0.1})
    path = save_srs(tmp_path / "s.npz", srs, key)
    got = load_srs(path, key)
    assert got is not None
    assert np.array_equal(got.final.P, srs.final.P) and np.array_equal(
        got.final.mode, srs.final.mode
    )
    assert got.stop_reason == srs.stop_reason and got.sizes == srs.sizes
    # another epsilon or other weights give another key: the stored set is not reused
    assert load_srs(path, problem_hash(prob, {"epsilon": 0.2})) is None
    other = collaborative_problem(design.model, ControlConfig(engagement_weight=0.2))
    assert problem_hash(other, {"epsilon": 0.1}) != key


def test_design_reuses_the_cache_and_no_cache_recomputes(vehicle, riccati_dir, design):
    again = design_controllers(vehicle, ControlConfig(), riccati=riccati_cache(riccati_dir))
    assert again.srs_cached
    assert np.array_equal(again.srs.final.P, design.srs.final.P)
    cfg = ControlConfig(max_riccati_steps=2)
    fresh = design_controllers(vehicle, cfg, riccati=riccati_cache(riccati_dir))
    assert not fresh.srs_cached and fresh.srs.steps == 2
    forced = design_controllers(vehicle, cfg, riccati=riccati_cache(riccati_dir, use_cache=False))
    assert not forced.srs_cached


def test_statespace_dlqr_gives_our_gains(model):
    control = pytest.importorskip("control")
    from hri_formal.auv.interop import to_statespace
    from hri_formal.auv.lqr import dlqr

    sys = to_statespace(model)
    assert sys.dt == model.dt and sys.nstates == 8 and sys.ninputs == 3
    q = np.diag([10, 0, 10, 1, 1, 1, 1, 1.0])
    r = np.diag([1000, 500, 1.0])
    k_ctrl, _, _ = control.dlqr(sys, q, r)
    ours = dlqr(model.A, model.B, q, r).K
    assert np.max(np.abs(k_ctrl - ours)) <= 1e-9 * np.max(np.abs(ours))


def test_statespace_of_the_path_model(design):
    control = pytest.importorskip("control")
    from hri_formal.auv.interop import to_statespace

    sys = to_statespace(design.model, design.path_A, design.path_B)
    assert sys.nstates == 10 and sys.state_labels[8:] == ["e", "d"]
    k, _, _ = control.dlqr(
        control.ss(sys.A[:9, :9], sys.B[:9], np.eye(9), np.zeros((9, 3)), sys.dt),
        np.diag([10, 0, 10, 1, 1, 1, 1, 1, design.config.autopilot_cross_track_weight]),
        np.diag(design.config.r_auto),
    )
    assert np.max(np.abs(k - design.auto.K)) <= 1e-8 * np.max(np.abs(design.auto.K))


def test_default_cache_dir_follows_the_environment(monkeypatch, tmp_path):
    from hri_formal.auv.cache import default_cache_dir

    monkeypatch.setenv("HRI_FORMAL_CACHE", str(tmp_path))
    assert default_cache_dir() == tmp_path / "auv"
    monkeypatch.delenv("HRI_FORMAL_CACHE")
    assert default_cache_dir().parts[-2:] == ("hri-formal", "auv")
