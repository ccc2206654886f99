"""The plugin registry: lazy, strict about duplicates, helpful about unknown names."""

import os
import subprocess
import sys

import pytest

from arl.registry import GROUPS, PluginError, Registry, registry

from cli_helpers import run_cli
from plugin_helpers import fake_distribution


@pytest.fixture
def fake_path(tmp_path, monkeypatch):
    monkeypatch.syspath_prepend(str(tmp_path))
    return tmp_path


def test_builtins_are_registered():
    assert {"bc", "inverse", "forward", "stdim", "none", "imagenet"} <= set(registry("objectives").names())
    assert {"tiny", "resnet34"} <= set(registry("encoders").names())


def test_listing_imports_no_plugin():
    code = ("import sys; from arl.registry import registry; "
            "[registry(g).names() for g in ('objectives', 'encoders')]; "
            "print(any(m.startswith('arl.plugins.') for m in sys.modules), 'torch' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["False", "False"]


def test_unknown_name_lists_installed():
    with pytest.raises(PluginError, match=r"unknown encoder 'resnet99'; installed: .*resnet34.*tiny"):
        registry("encoders").get("resnet99")


def test_unknown_group():
    with pytest.raises(PluginError, match="unknown plugin group 'sensor'"):
        registry("sensor")


def test_duplicate_names_both_distributions(fake_path):
    fake_distribution(fake_path, "other-pkg", {"arl.encoders": {"tiny": "other_pkg:Tiny"}})
    with pytest.raises(PluginError, match=r"encoder 'tiny' is registered twice: "
                                          r"by distribution '(arl|other-pkg)'.*'(other-pkg|arl)'"):
        Registry("arl.encoders").names()


def test_broken_plugin_is_reported_and_spares_the_others(fake_path):
    fake_distribution(fake_path, "broken-pkg",
                      {"arl.encoders": {"broken": "broken_mod:Thing", "fine": "fine_mod:Fine"}},
                      modules={"broken_mod": "raise ImportError('needs libfoo')",
                               "fine_mod": 'class Fine:\n    """A working plugin."""\n'})
    from arl.cli.plugins import describe

    reg = Registry("arl.encoders")
    # described from their source, unimported: the broken one too
    assert describe(reg.entries()["fine"]) == "A working plugin."
    assert describe(reg.entries()["broken"]) == ""
    assert "fine_mod" not in sys.modules and "broken_mod" not in sys.modules
    assert reg.entries()["tiny"].distribution == "arl"
    with pytest.raises(PluginError, match=r"plugin 'broken' \(broken_mod:Thing\) from distribution 'broken-pkg' "
                                          r"failed to import: ImportError: needs libfoo"):
        reg.get("broken")
    assert reg.get("fine").__name__ == "Fine"


def test_in_process_registration():
    reg = Registry("arl.agents")
    reg.register("mine", object)
    assert "mine" in reg.names()
    with pytest.raises(PluginError, match="already registered"):
        reg.register("mine", object)


def test_origin_names_the_distribution():
    assert registry("sensors").origin("central") == "sensor 'central' from distribution 'arl'"
    reg = Registry("arl.agents")
    reg.register("mine", object)
    assert reg.origin("mine") == "agent 'mine' (registered in-process)"


def test_listing_describes_every_builtin_without_importing_it():
    code = ("import sys; from arl.cli.plugins import listing; from arl.registry import GROUPS; "
            "lines = listing(GROUPS); print(any(m.startswith('arl.plugins.') for m in sys.modules), "
            "'torch' in sys.modules); print('\\n'.join(lines))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    imported, *lines = out.splitlines()
    assert imported == "False False"
    rows = {line.split()[0]: line for line in lines if line.startswith("  ")}
    assert "[arl]  Behaviour cloning (BC)" in rows["bc"]
    assert "Pedestrian hazard" in rows["pedestrian_hazard"]  # an instance's description=
    assert "Training town" in rows["town01"] and "Central RGB camera" in rows["central"]


@pytest.mark.cli
def test_arl_plugins_command_lists_every_group():
    out = run_cli("arl", "plugins").stdout
    for group in GROUPS:
        assert group in out
    assert "bc" in out and "Behaviour cloning" in out and "arl" in out
    one = run_cli("arl", "plugins", "encoders").stdout
    assert "resnet34" in one and "arl.objectives" not in one


BROKEN = {
    "broken_import": "raise ImportError('needs libfoo')",
    "town_misnamed": '''
        from arl.api import TownSpec

        def make():
            """A town whose spec carries another name."""
            return TownSpec("town_x", (0.0, 100.0), (0.0, 100.0))
    ''',
    "sensor_undeclared": '''
        class Blind:
            """A sensor that declares no shape."""
            dtype = "uint8"
            yaw_deg = None
            def setup(self, static): pass
            def render(self, frame, weather): return None
    ''',
}


@pytest.mark.cli
@pytest.mark.slow  # over 8 s (pytest --durations); .ci/run runs it
def test_arl_plugins_check_names_each_broken_plugin_and_its_distribution(tmp_path):
    paths = []
    for group, entries in (("arl.encoders", {"bad_encoder": "broken_import:Thing"}),
                           ("arl.towns", {"town_y": "town_misnamed:make"}),
                           ("arl.sensors", {"blind": "sensor_undeclared:Blind"})):
        kind = group.split(".")[1]
        folder = tmp_path / kind
        folder.mkdir()
        module = next(iter(entries.values())).split(":")[0]
        fake_distribution(folder, f"broken-{kind}", {group: entries}, {module: BROKEN[module]})
        paths.append(str(folder))
    env = {"PYTHONPATH": os.pathsep.join([*paths, os.environ.get("PYTHONPATH", "")])}
    listed = run_cli("arl", "plugins", env=env).stdout  # listing imports nothing: all three are there
    assert "bad_encoder  [broken-encoders]" in listed and "town_y" in listed and "blind" in listed
    proc = run_cli("arl", "plugins", "--check", env=env, check=False)
    assert proc.returncode == 1
    lines = proc.stderr.splitlines()
    assert any(line.startswith("BROKEN arl.encoders bad_encoder: plugin 'bad_encoder' (broken_import:Thing) from "
                               "distribution 'broken-encoders' failed to import: ImportError: needs libfoo")
               for line in lines), lines
    assert any(line.startswith("BROKEN arl.towns town_y: town 'town_y' from distribution 'broken-towns': its "
                               "TownSpec is named 'town_x'") for line in lines), lines
    assert any(line.startswith("BROKEN arl.sensors blind: sensor 'blind' from distribution 'broken-sensors': ")
               and "declares no 'shape'" in line for line in lines), lines
    assert lines[-1] == "broken plugins: 3"


def test_a_command_starts_without_torch():
    """The commands' error handling and arl-experiment (whose status=true reads a folder and
    trains nothing) import no torch: an answer in a second, not after torch's few seconds."""
    code = "import sys, arl.cli.errors, arl.cli.experiment; print('torch' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split() \
        == ["False"]
