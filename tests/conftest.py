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


# -- every JSON output a test writes is checked against its published schema --------------

_OUTPUT_SCHEMAS = {
    "plan.json": "plan",
    "run.json": "run",
    "verify.json": "verify",
    "metrics.json": "metrics",
}


def validate_outputs(folder: Path) -> int:
    """Validate every plan/run/verify/metrics.json under ``folder``; return how many."""
    import json

    import jsonschema

    from hri_formal.schemas import schema_of

    count = 0
    for name, kind in _OUTPUT_SCHEMAS.items():
        validator = jsonschema.Draft202012Validator(schema_of(kind))
        for path in sorted(folder.rglob(name)):
            errors = sorted(validator.iter_errors(json.loads(path.read_text())), key=str)
            assert not errors, f"{path} does not match the {kind} schema: {errors[0]}"
            count += 1
    return count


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
