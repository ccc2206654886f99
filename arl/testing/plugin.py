"""The kit's pytest plugin (the ``pytest11`` entry point of arl): its ``--arl-select``
option and the parametrisation of the kit's tests by the registries. It touches only
tests of ``arl.testing`` modules, and imports nothing heavy (pytest loads it in every
project where arl is installed: what it needs, it imports inside the hook that uses it)."""

from __future__ import annotations

#: test argument -> the registry group whose selected plugins it takes, one test each
PLUGIN_ARGUMENTS = {"objective_name": "arl.objectives", "encoder_name": "arl.encoders",
                    "affordance_name": "arl.affordances", "sensor_name": "arl.sensors",
                    "town_name": "arl.towns", "agent_name": "arl.agents", "conf_name": "arl.conf"}


def pytest_addoption(parser):
    parser.addoption("--arl-select", default="", metavar="NAMES",
                     help="arl.testing: test only the plugins of these distributions (or these plugins), "
                          "comma-separated")


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: the kit's long tests (every encoder, arl-train); -m slow runs them")


def selection_of(config) -> dict[str, list[str]]:
    if not hasattr(config, "_arl_selection"):
        from arl.testing.select import selection

        config._arl_selection = selection(config.getoption("--arl-select"))
    return config._arl_selection


def pytest_generate_tests(metafunc):
    if not metafunc.module.__name__.startswith("arl.testing."):
        return
    for argument, group in PLUGIN_ARGUMENTS.items():
        if argument in metafunc.fixturenames:
            names = selection_of(metafunc.config)[group]
            if names:
                metafunc.parametrize(argument, names, ids=names)
            else:  # pytest's own skip says "got empty parameter set for (agent_name)"
                import pytest

                select = metafunc.config.getoption("--arl-select") or "the installed distributions"
                metafunc.parametrize(argument, [pytest.param(None, marks=pytest.mark.skip(
                    reason=f"{select} brings no {group} plugin: nothing of that group to test"))], ids=["none"])
