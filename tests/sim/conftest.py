import pytest

from arl.plugins.towns.town01 import TOWN01
from arl.plugins.towns.town02 import TOWN02
from arl.sim.towns import roadmap


@pytest.fixture(scope="session")
def rm01():
    return roadmap(TOWN01)


@pytest.fixture(scope="session")
def rm02():
    return roadmap(TOWN02)
