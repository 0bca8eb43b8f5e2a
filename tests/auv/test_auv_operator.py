import numpy as np
import pytest

from hri_formal.auv.operator import HumanLimits, HumanOperator
from hri_formal.errors import ScenarioError


def _operator(design, **limits):
    return HumanOperator(
        K=design.manual.K, trim=design.model.trim, dt=0.01, limits=HumanLimits(**limits)
    )


def _obs(k):
    o = np.zeros(10)
    o[8] = 0.01 * k  # a cross-track error growing 1 cm per sample
    return o


def test_reaction_time_delays_the_percept(design):
    op = _operator(design, reaction_time_s=0.5)
    ideal = _operator(design)
    cmds, ideal_cmds = [], []
    for k in range(200):
        op.perceive(_obs(k))
        ideal.perceive(_obs(k))
        cmds.append(op.command())
        ideal_cmds.append(ideal.command())
    # 0.5 s = 50 samples late, and the first 50 samples act on the first percept
    assert np.allclose(cmds[120], ideal_cmds[70])
    assert np.allclose(cmds[10], ideal_cmds[0])
    assert not np.allclose(cmds[120], ideal_cmds[120])


def test_perception_noise_is_seeded(design):
    def run(seed):
        op = _operator(design, heading_noise_deg=2.0, cross_track_noise_m=0.5, seed=seed)
        out = []
        for k in range(600):
            op.perceive(_obs(k))
            out.append(op.command())
        return np.array(out)

    a, b, c = run(1), run(1), run(2)
    assert np.array_equal(a, b)
    assert not np.allclose(a, c)
    ideal = _operator(design)
    ideal.perceive(_obs(0))
    assert not np.allclose(a[0], ideal.command())
    # the noise is held for noise_hold_s (2 s = 200 samples): piecewise constant offsets
    d = a - np.array([_ideal_cmd(design, k) for k in range(600)])
    assert np.allclose(d[0], d[199]) and not np.allclose(d[199], d[200])


def _ideal_cmd(design, k):
    op = _operator(design)
    op.perceive(_obs(k))
    return op.command()


def test_limits_are_validated():
    with pytest.raises(ScenarioError, match="reaction_time_s"):
        HumanLimits(reaction_time_s=-1.0)
    with pytest.raises(ScenarioError, match="noise_hold_s"):
        HumanLimits(noise_hold_s=0.0)
