"""Outside plugin packages, installed as a user installs them: the plugin test kit on
tests/plugin_pkg and on docs/plugins.md's example package (written out of the page into
a temporary folder), and that example end to end through every stage."""

import json
import re
from pathlib import Path

import pytest
import yaml

from cli_helpers import install_for_cli, run_cli

pytestmark = pytest.mark.cli
ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs" / "plugins.md"
EXAMPLE = "arl-docs-example"
ALL_AFFORDANCES = "[pedestrian_hazard,vehicle_hazard,red_light,relative_angle,light_state,speed_band]"


def example_files(page: Path = DOCS) -> dict[str, str]:
    """path -> text of every fenced block of ``page`` that starts with ``# file: <path>``."""
    files = {}
    for block in re.findall(r"```[a-z]*\n(.*?)```", page.read_text(), re.S):
        first, _, rest = block.partition("\n")
        if first.startswith("# file: "):
            files[first.removeprefix("# file: ").strip()] = rest
    return files


@pytest.fixture(scope="module")
def docs_package(tmp_path_factory) -> dict:
    """The page's package written out and installed: the environment that sees it."""
    src = tmp_path_factory.mktemp("docs_example_src")
    for path, text in example_files().items():
        (src / path).parent.mkdir(parents=True, exist_ok=True)
        (src / path).write_text(text)
    return install_for_cli(src, tmp_path_factory.mktemp("docs_example_site"))


def test_the_page_holds_one_plugin_of_every_group():
    files = example_files()
    entry_points = re.findall(r'^\[project\.entry-points\."(arl\.\w+)"\]', files["pyproject.toml"], re.M)
    from arl.registry import GROUPS

    assert sorted(entry_points) == sorted(GROUPS)
    for module in re.findall(r'= "(arl_docs_example[\w.]*):', files["pyproject.toml"]):
        assert f"{module.replace('.', '/')}.py" in files, f"{module} is registered but not on the page"


def test_docs_example_is_listed_and_passes_the_check(docs_package):
    listed = run_cli("arl", "plugins", env=docs_package).stdout
    for name in ("image_speed", "small", "light_state", "speed_band", "rear", "town03", "cautious"):
        assert re.search(rf"^  {name} +\[{EXAMPLE}\]  \S", listed, re.M), f"{name} is not listed with a description"
    run_cli("arl", "plugins", "--check", env=docs_package)


@pytest.mark.slow
def test_kit_on_docs_example(docs_package):
    proc = run_cli("arl", "plugins", "--test", EXAMPLE, "--", "-q", env=docs_package)
    assert " passed" in proc.stdout and "failed" not in proc.stdout


@pytest.mark.slow  # over 8 s (pytest --durations); .ci/run runs it
def test_kit_on_plugin_pkg(tmp_path):
    env = install_for_cli(ROOT / "tests" / "plugin_pkg", tmp_path / "site")
    proc = run_cli("arl", "plugins", "--test", "arl-example-plugin", "--", "-q", env=env)
    assert re.search(r"\d+ passed", proc.stdout) and "failed" not in proc.stdout
    unknown = run_cli("arl", "plugins", "--test", "no-such-dist", env=env, check=False)
    assert unknown.returncode == 2
    assert "'no-such-dist' is neither an installed plugin nor a distribution" in unknown.stderr


@pytest.mark.slow
def test_docs_example_end_to_end(docs_package, tmp_path):
    """Collected in its town with its sensor, pre-trained with its objective on its
    encoder, its affordances probed and reported, driven with its agent."""
    env = {**docs_package}
    data, pre, probe, drive = (tmp_path / n for n in ("data", "pre", "probe", "drive"))
    run_cli("arl-collect", "town=town03", "traffic=quiet", "cameras=[central,rear]", "episodes=2",
            "frames_per_episode=80", "workers=1", "jaywalk_rate=0.2", "progress=false", f"out_dir={data}", env=env)
    manifest = json.loads((data / "manifest.json").read_text())
    assert manifest["sensor_specs"]["rear"]["yaw_deg"] is None and manifest["config"]["town"] == "town03"
    assert "ok" in run_cli("arl", "data", "check", str(data), env=env).stdout
    run_cli("arl-train", "objective=image_speed", "objective.change=true", "encoder=small",
            "data.cameras=[central,rear]", f"data.train={data}", "debug=default", "trainer.max_steps=4",
            f"out_dir={pre}", env=env)
    assert yaml.safe_load((pre / "encoder.yaml").read_text())["name"] == "small"
    run_cli("arl-probe", f"encoder_ckpt={pre / 'encoder.pt'}", f"affordances={ALL_AFFORDANCES}", f"data.train={data}",
            f"data.test={data}", "steps=30", "batch_size=16", "data.num_workers=0", "progress=false",
            f"out_dir={probe}", env=env)
    metrics = json.loads((probe / "metrics.json").read_text())
    assert set(metrics["light_state"]) == {"accuracy", "macro_f1"} and 0 <= metrics["speed_band"]["accuracy"] <= 1
    table = run_cli("arl-report", f"runs={probe}", f"out_dir={tmp_path / 'report'}", env=env).stdout
    assert "Acc. light ↑" in table and "macro F1 speed ↑" in table and "F1 hp ↑" in table
    run_cli("arl-drive", "agent=cautious", f"model_ckpt={probe}", "town=town03", "traffic=quiet", "routes=1",
            "weather=clear_noon", "max_steps=60", "workers=1", "progress=false", f"out_dir={drive}", env=env)
    results = json.loads((drive / "results.json").read_text())
    assert results["episodes"] == 1 and results["town"] == "town03" and results["agent"]["name"] == "cautious"
    driving = run_cli("arl-report", f"runs={drive}", f"out_dir={tmp_path / 'drive_report'}", env=env).stdout
    assert "town03 clear_noon" in driving and "quiet" in driving
