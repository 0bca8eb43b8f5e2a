"""Fixtures of the AUV tests: the vehicle and its linear model, computed once."""

from __future__ import annotations

import pytest

from hri_formal.auv.linearize import linearize
from hri_formal.auv.missions import ControlConfig, design_controllers
from hri_formal.auv.vehicle import load_vehicle


@pytest.fixture(scope="session")
def vehicle():
    return load_vehicle()


@pytest.fixture(scope="session")
def model(vehicle):
    return linearize(vehicle, u0=2.0, dt=0.01)


@pytest.fixture(scope="session")
def design(vehicle):
    """Chapter-2 design with the switched Riccati set (a few seconds)."""
    return design_controllers(vehicle, ControlConfig())
