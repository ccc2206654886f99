import pytest

from arl.sim.render import fixtures


@pytest.fixture(scope="session")
def town01():
    return fixtures.demo_scene("town01")


@pytest.fixture(scope="session")
def town02():
    return fixtures.demo_scene("town02")


@pytest.fixture(scope="session")
def busy_frame(town01):
    return fixtures.traffic(town01, 20, 125, seed=3)

