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
- scene constants: ``WEATHERS``, ``TRAIN_WEATHERS``, ``NEW_WEATHERS``, ``COMMANDS``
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
    "StaticScene": "arl.sim.scene", "FrameState": "arl.sim.scene", "WEATHERS": "arl.sim.scene",
    "TRAIN_WEATHERS": "arl.sim.scene", "NEW_WEATHERS": "arl.sim.scene",
    "TownSpec": "arl.sim.road.spec", "Palette": "arl.sim.render.palette", "generate": "arl.sim.towns",
    "Agent": "arl.drive.agent", "PolicyAgent": "arl.drive.policy", "AffordanceModel": "arl.probe.model",
    "AffordanceController": "arl.drive.controller",
    "build_plugin": "arl.config", "check_keys": "arl.config", "accepted_parameters": "arl.config",
    "ConfigError": "arl.config",
    "registry": "arl.registry", "PluginError": "arl.registry",
    "DatasetError": "arl.data.format", "COMMANDS": "arl.data.format",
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
