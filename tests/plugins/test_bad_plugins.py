"""A plugin that breaks its contract stops the stage with one line naming the plugin and
its distribution: a sensor whose images have the wrong shape, an affordance whose label
a sample lacks, a plugin config without ``name``; and the affordance agent refuses a
probe run that lacks the controller's affordances."""

import pytest

import arl.registry
from arl.config import ConfigError
from arl.data.format import DatasetError
from arl.registry import PluginError
from arl.testing.compose import stage_config

from plugin_helpers import fake_distribution

BAD = "bad-plugins"
MODULES = {
    "bad_plugins": '''
        from arl.api import BinaryAffordance, Camera

        class Squashed(Camera):
            """Declares the central camera's image, renders a smaller one."""

            def render(self, frame, weather):
                return super().render(frame, weather)[:64, :64]

        brake_light = BinaryAffordance("brake_light", key="labels.brake_light")
    ''',
}
FILES = {"bad_plugins_conf/__init__.py": "", "bad_plugins_conf/objective/nameless.yaml": "hidden: 4\n"}


@pytest.fixture
def bad_plugins(tmp_path, monkeypatch):
    """The distribution on sys.path, and registries that see it (and forget it after)."""
    fake_distribution(tmp_path / "site", BAD, {"arl.sensors": {"squashed": "bad_plugins:Squashed"},
                                               "arl.affordances": {"brake_light": "bad_plugins:brake_light"},
                                               "arl.conf": {"bad_plugins": "bad_plugins_conf"}},
                      MODULES, FILES)
    monkeypatch.syspath_prepend(str(tmp_path / "site"))
    monkeypatch.setattr(arl.registry, "_REGISTRIES", {})
    return tmp_path


def _one_line(exc_info) -> str:
    msg = str(exc_info.value)
    assert "\n" not in msg
    return msg


def test_a_sensor_rendering_another_shape_stops_collection(bad_plugins):
    from arl.collect.run import run

    out = bad_plugins / "data"
    cfg = stage_config("collect", out, "cameras=[central,squashed]", "episodes=1", "frames_per_episode=3",
                       "workers=1", "progress=false", "traffic=empty")
    with pytest.raises(PluginError) as info:
        run(cfg, out)
    assert _one_line(info) == (f"sensor 'squashed' from distribution '{BAD}': rendered a uint8 image of shape "
                               f"(64, 64, 3), but declares uint8 (88, 200, 3)")
    assert not (out / "manifest.json").exists()


def test_an_unknown_sensor_parameter_names_its_key_and_plugin(bad_plugins):
    from arl.collect.spec import spec_from_config

    cfg = stage_config("collect", bad_plugins / "d", "cameras=[central,squashed]", "+sensor_params.squashed.zoom=2")
    with pytest.raises(ConfigError) as info:
        spec_from_config(cfg)
    assert _one_line(info).startswith(f"sensor_params.squashed.zoom: not a parameter of sensor 'squashed' from "
                                      f"distribution '{BAD}'; parameters: ")


def test_an_affordance_label_a_sample_lacks_names_plugin_and_distribution(bad_plugins, frames_data):
    from arl.probe.labels import read_labels
    from arl.probe.model import affordances_by_name

    with pytest.raises(DatasetError) as info:
        read_labels(frames_data, affordances_by_name(["brake_light"]))
    assert _one_line(info).endswith(f"shard-000000.tar: sample 'e000000_f000000' has no label 'labels.brake_light', "
                                    f"which affordance 'brake_light' from distribution '{BAD}' reads")


def test_a_null_label_is_named(frames_data):
    """Synthetic frames have no vehicle within range most of the time: the distance is null."""
    from arl.probe.affordance import RegressionAffordance
    from arl.probe.labels import read_labels

    with pytest.raises(DatasetError, match=r"label 'labels.vehicle_distance' is null, and affordance 'gap' has no "
                                           r"value for it \(its label\(\) hook may map null to one\)$"):
        read_labels(frames_data, [RegressionAffordance("gap", key="labels.vehicle_distance", unit="m")])


def test_a_plugin_config_without_name_names_file_and_package(bad_plugins, frames_data):
    from arl.train.run import run

    cfg = stage_config("train", bad_plugins / "run", "objective=nameless", f"data.train={frames_data}")
    with pytest.raises(ConfigError) as info:
        run(cfg, bad_plugins / "run")
    assert _one_line(info).startswith(
        f"objective: the config objective/nameless.yaml of package bad_plugins_conf (distribution '{BAD}') has no "
        f"'name' saying which arl.objectives plugin it configures; installed: ")


def test_check_reports_a_plugin_config_without_name(bad_plugins):
    from arl.testing.contract import config_problems

    assert config_problems("bad_plugins") == [
        ("bad_plugins_conf/objective/nameless.yaml", "has no 'name' saying which arl.objectives plugin it configures")]


def test_the_affordance_agent_needs_the_controllers_four(tmp_path):
    from arl.config import build_plugin
    from arl.probe.model import AffordanceModel, affordances_by_name

    spec = {"name": "tiny", "width": 4}
    AffordanceModel(build_plugin("encoders", spec), spec, affordances_by_name(["red_light"]), "linear").save(tmp_path)
    agent = {"name": "affordances", "affordances": "model", "model_ckpt": str(tmp_path),
             "lateral": {"kp": 1.0, "ki": 0.0, "kd": 0.0}, "longitudinal": {"kp": 1.0, "ki": 0.0, "kd": 0.0}}
    with pytest.raises(ConfigError, match=r"probed red_light; the controller also needs pedestrian_hazard, "
                                          r"vehicle_hazard, relative_angle \(probe with every one of"):
        build_plugin("agents", agent)
