"""Everything a plugin author imports from arl, in one module (docs/plugins.md says how
each is used; the registry is the only way into arl's built-in plugins).

Names load on first use, so ``from arl.api import Camera`` in a sensor plugin costs no
torch import, and ``from arl.api import Objective`` no simulator.

- objectives: ``Objective`` (base class), ``mlp``, ``WeightedL1``
- encoders: ``Encoder`` (base class)
- affordances: ``Affordance`` (base), ``BinaryAffordance``, ``ClassAffordance``,
  ``RegressionAffordance``, ``AngleAffordance``, ``Column`` (a report column), ``label_of``
- sensors: ``Sensor`` (protocol), ``Camera`` (the RGB camera to derive from),
  ``SensorSpec``, ``StaticScene``, ``FrameState`` (what a sensor renders), ``CENTRAL``
- towns: ``TownSpec``, ``Palette`` (a town's own look), ``generate`` (a random grid town)
- agents: ``Agent`` (protocol), ``PolicyAgent`` (drive with an objective's action head),
  ``AffordanceModel`` (an arl-probe run: encoder and heads), ``AffordanceController``
  (the paper's PID controller on the four built-in affordances)
- configs and errors: ``build_plugin``, ``check_keys``, ``accepted_parameters``,
  ``registry``, ``ConfigError``, ``DatasetError``, ``PluginError``
- the shared words (arl.words): ``WEATHERS``, ``TRAIN_WEATHERS``, ``NEW_WEATHERS``, ``TRAFFIC``,
  ``COMMANDS``, ``ACTION_KEYS``, ``AFFORDANCES``, ``BINARY_AFFORDANCES``
- studies (what the study scripts in tools/ drive and read; they import arl.api only):
  driving outside arl-drive: ``make_env``, ``run_episode``, ``route_spec``, ``build_agent``,
  ``controller_config`` (the committed affordance controller, conf/agent/affordances.yaml),
  ``Condition``, ``episode_seed``, ``run_conditions``, ``summarise``; towns' looks:
  ``resolve_town`` (a town's spec by name), ``palette_for``, ``borrowed`` (a palette with
  parts of another's); data:
  ``dataset_samples`` (every sample's meta.json, no image decoded), ``ShardDataModule``,
  ``STANDING_MPS`` (a car slower stands still); probing: ``f1_positive``, ``plugin_config``
  (a plugin's config as the stages compose it); pictures: ``contact_sheet``,
  ``world_frames``, ``fixture_frames``, ``episode_gif``; ``bar`` (a progress bar on stderr);
  command lines: ``OneLineParser`` (argparse's refusals in one line), ``friendly_errors``
  (a user error as one line and exit status 2)
"""

from __future__ import annotations

import importlib

_WHERE = {
    "Objective": "arl.objectives.module",
    "Encoder": "arl.nn.encoder", "mlp": "arl.nn.encoder",
    "WeightedL1": "arl.nn.losses",
    "Affordance": "arl.probe.affordance", "BinaryAffordance": "arl.probe.affordance",
    "ClassAffordance": "arl.probe.affordance", "RegressionAffordance": "arl.probe.affordance",
    "AngleAffordance": "arl.probe.affordance", "label_of": "arl.probe.affordance",
    "Column": "arl.report.table",
    "Sensor": "arl.sim.sensor", "SensorSpec": "arl.sim.sensor", "CENTRAL": "arl.sim.sensor",
    "Camera": "arl.sim.camera",
    "StaticScene": "arl.sim.scene", "FrameState": "arl.sim.scene", "WEATHERS": "arl.words",
    "TRAIN_WEATHERS": "arl.words", "NEW_WEATHERS": "arl.words",
    "TownSpec": "arl.sim.road.spec", "Palette": "arl.sim.render.palette", "generate": "arl.sim.towns",
    "Agent": "arl.drive.agent", "PolicyAgent": "arl.drive.policy", "AffordanceModel": "arl.probe.model",
    "AffordanceController": "arl.drive.controller",
    "build_plugin": "arl.config", "check_keys": "arl.config", "accepted_parameters": "arl.config",
    "ConfigError": "arl.config",
    "registry": "arl.registry", "PluginError": "arl.registry",
    "DatasetError": "arl.data.format", "COMMANDS": "arl.words",
    "TRAFFIC": "arl.words", "ACTION_KEYS": "arl.words", "AFFORDANCES": "arl.words", "BINARY_AFFORDANCES": "arl.words",
    # studies
    "make_env": "arl.drive.episode", "run_episode": "arl.drive.episode", "route_spec": "arl.drive.routes",
    "build_agent": "arl.drive.agent", "controller_config": "arl.plugins.agents.affordances",
    "Condition": "arl.drive.benchmark", "episode_seed": "arl.drive.benchmark", "run_conditions": "arl.drive.benchmark",
    "summarise": "arl.drive.results",
    "resolve_town": "arl.sim.world", "palette_for": "arl.sim.render.palette", "borrowed": "arl.sim.render.palette",
    "dataset_samples": "arl.data.scan", "ShardDataModule": "arl.data.datamodule", "STANDING_MPS": "arl.data.format",
    "f1_positive": "arl.probe.affordance", "plugin_config": "arl.testing.compose",
    "contact_sheet": "arl.sim.render.sheet", "world_frames": "arl.sim.render.sheet",
    "fixture_frames": "arl.sim.render.sheet", "episode_gif": "arl.sim.render.sheet",
    "bar": "arl.progress", "OneLineParser": "arl.cli.errors", "friendly_errors": "arl.cli.errors",
}

__all__ = sorted(_WHERE)


def __getattr__(name: str):
    if name not in _WHERE:
        raise AttributeError(f"module 'arl.api' has no attribute '{name}'")
    value = getattr(importlib.import_module(_WHERE[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
