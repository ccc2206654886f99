"""Every selected arl.conf package: each plugin config in it names an installed plugin;
every selected objective, encoder and agent ships a config that names it."""

import pytest

from arl.testing.contract import PLUGIN_CONFIG_GROUPS, config_problems
from arl.testing.compose import plugin_config


def test_package_configs_name_installed_plugins(conf_name):
    found = [f"{path}: {problem}" for path, problem in config_problems(conf_name)]
    assert not found, "\n".join(found)


@pytest.mark.parametrize("kind", PLUGIN_CONFIG_GROUPS)
def test_plugin_ships_a_config_naming_it(kind, selected):
    for name in selected[f"arl.{PLUGIN_CONFIG_GROUPS[kind]}"]:
        extra = ["affordances=ground_truth"] if kind == "agent" else []
        assert plugin_config(kind, name, *extra).get("name") == name, \
            f"{kind}/{name}.yaml does not say name: {name}"
