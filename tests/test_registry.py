"""The plugin registry: lazy, strict about duplicates, helpful about unknown names."""

import subprocess
import sys
import textwrap

import pytest

from arl.registry import GROUPS, PluginError, Registry, registry

from cli_helpers import run_cli


def _fake_distribution(root, dist: str, entries: dict[str, str], group="arl.encoders", module_src=None):
    info = root / f"{dist.replace('-', '_')}-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 1.0\n")
    lines = "\n".join(f"{k} = {v}" for k, v in entries.items())
    (info / "entry_points.txt").write_text(f"[{group}]\n{lines}\n")
    if module_src:
        for name, src in module_src.items():
            (root / f"{name}.py").write_text(textwrap.dedent(src))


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
    _fake_distribution(fake_path, "other-pkg", {"tiny": "other_pkg:Tiny"})
    with pytest.raises(PluginError, match=r"encoder 'tiny' is registered twice: "
                                          r"by distribution '(arl|other-pkg)'.*'(other-pkg|arl)'"):
        Registry("arl.encoders").names()


def test_broken_plugin_is_reported_and_spares_the_others(fake_path):
    _fake_distribution(fake_path, "broken-pkg", {"broken": "broken_mod:Thing", "fine": "fine_mod:Fine"},
                       module_src={"broken_mod": "raise ImportError('needs libfoo')",
                                   "fine_mod": 'class Fine:\n    """A working plugin."""\n'})
    reg = Registry("arl.encoders")
    with pytest.raises(PluginError, match=r"plugin 'broken' \(broken_mod:Thing\) from distribution 'broken-pkg' "
                                          r"failed to import: ImportError: needs libfoo"):
        reg.get("broken")
    assert reg.get("fine").__name__ == "Fine"
    rows = {r["name"]: r for r in reg.describe()}
    assert rows["broken"]["description"].startswith("BROKEN:")
    assert rows["fine"]["description"] == "A working plugin."
    assert rows["tiny"]["distribution"] == "arl"


def test_in_process_registration():
    reg = Registry("arl.agents")
    reg.register("mine", object)
    assert "mine" in reg.names()
    with pytest.raises(PluginError, match="already registered"):
        reg.register("mine", object)


@pytest.mark.cli
def test_arl_plugins_command_lists_every_group():
    out = run_cli("arl", "plugins").stdout
    for group in GROUPS:
        assert group in out
    assert "bc" in out and "Behaviour cloning" in out and "arl" in out
    one = run_cli("arl", "plugins", "encoders").stdout
    assert "resnet34" in one and "arl.objectives" not in one
