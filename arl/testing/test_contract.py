"""Every selected plugin imports and keeps to its group's contract (arl plugins --check)."""

from arl.registry import GROUPS, registry
from arl.testing.contract import problems

import pytest


@pytest.mark.parametrize("group", GROUPS)
def test_plugins_keep_to_their_group_contract(group, selected):
    reg = registry(group)
    found = [f"{reg.origin(name)}: {p}" for name in selected[group] for p in problems(group, name, reg.get(name))]
    assert not found, "\n".join(found)
