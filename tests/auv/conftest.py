"""Fixtures of the AUV tests: the vehicle, its linear model and the chapter-2 design, once."""

from __future__ import annotations

import pytest

from hri_formal.auv.linearize import linearize
from hri_formal.auv.missions import ControlConfig, design_controllers, riccati_cache
from hri_formal.auv.vehicle import load_vehicle


@pytest.fixture(scope="session")
def vehicle():
    return load_vehicle()


@pytest.fixture(scope="session")
def model(vehicle):
    return linearize(vehicle, u0=2.0, dt=0.01)


@pytest.fixture(scope="session", autouse=True)
def _private_cache(tmp_path_factory):
    """Commands run by the tests cache their Riccati sets in a temporary folder, not in ~."""
    mp = pytest.MonkeyPatch()
    mp.setenv("HRI_FORMAL_CACHE", str(tmp_path_factory.mktemp("hri-cache")))
    yield
    mp.undo()


@pytest.fixture(scope="session")
def riccati_dir(tmp_path_factory):
    """A Riccati-set cache shared by the session (the CLI tests load the design's set)."""
    return tmp_path_factory.mktemp("riccati-cache")


@pytest.fixture(scope="session")
def design(vehicle, riccati_dir):
    """Chapter-2 design with the switched Riccati set (tens of seconds), cached."""
    return design_controllers(vehicle, ControlConfig(), riccati=riccati_cache(riccati_dir))
