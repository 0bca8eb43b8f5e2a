"""Shared fixtures and the hypothesis profile of the test suite."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from _support import SCENARIOS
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
