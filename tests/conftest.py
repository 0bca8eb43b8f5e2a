"""Shared fixtures and the hypothesis profile of the test suite."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from _support import SCENARIOS, validate_outputs
from hypothesis import HealthCheck, settings

settings.register_profile(
    "default", deadline=None, suppress_health_check=[HealthCheck.too_slow], max_examples=60
)
settings.register_profile(
    "ci",
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
    max_examples=60,
    derandomize=True,
)
settings.load_profile("ci" if os.environ.get("CI") else "default")


@pytest.fixture
def scenario_dir() -> Path:
    return SCENARIOS


# -- every JSON output a test writes is checked against its published schema --------------

def pytest_configure(config):
    config.addinivalue_line(
        "markers", "invalid_outputs: the test writes outputs that are invalid on purpose"
    )


@pytest.fixture(autouse=True)
def _outputs_match_their_schemas(request):
    yield
    tmp = request.node.funcargs.get("tmp_path")
    if tmp is not None and request.node.get_closest_marker("invalid_outputs") is None:
        validate_outputs(tmp)
