"""What a sensor plugin is, and what the later stages know of one without rendering it.

A sensor is an ``arl.sensors`` entry point: a class built as ``cls(**params)`` (the
params come from ``sensor_params.<name>`` of arl-collect and arl-drive) that declares

- ``shape``: (height, width, channels) of the images ``render`` returns;
- ``dtype``: their numpy dtype; arl-collect stores uint8 RGB images (JPEG) only;
- ``yaw_deg``: how far it is turned from the car's heading (sign: docs/conventions.md),
  which a lateral view's steering correction and angle shift use
  (``arl.data.pipeline.view``), or None for a sensor whose frames keep the car's action
  and angles as they are (a bird's-eye view, a rear camera);

and renders with ``setup(static)`` once per town and ``render(frame, weather)`` per
frame. What a dataset was collected with is written into its manifest
(``sensor_specs``), so training reads the shapes and yaws of the data itself.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from arl.config import ConfigError, build_plugin
from arl.registry import PluginError, registry
from arl.sim.scene import FrameState, StaticScene

#: The one sensor arl-collect requires: the stages that see one camera read this one
#: (probe features and fine-tuning, the affordance agent's model, the BC driver).
CENTRAL = "central"


@runtime_checkable
class Sensor(Protocol):
    shape: tuple[int, int, int]
    dtype: type
    yaw_deg: float | None

    def setup(self, static: StaticScene) -> None: ...

    def render(self, frame: FrameState, weather: str) -> np.ndarray: ...


@dataclass(frozen=True)
class SensorSpec:
    """What the data stages need of a sensor: its images' shape and dtype, its yaw."""

    name: str
    shape: tuple[int, int, int]
    dtype: str
    yaw_deg: float | None
    params: dict = field(default_factory=dict)

    @property
    def collectable(self) -> bool:
        """Stored as JPEG by arl-collect: uint8 RGB."""
        return self.dtype == "uint8" and len(self.shape) == 3 and self.shape[2] == 3

    def to_json(self) -> dict:
        return {"shape": list(self.shape), "dtype": self.dtype, "yaw_deg": self.yaw_deg, "params": self.params}

    @classmethod
    def from_json(cls, name: str, data: dict) -> "SensorSpec":
        yaw = data.get("yaw_deg")
        return cls(name, tuple(int(n) for n in data["shape"]), str(data["dtype"]),
                   None if yaw is None else float(yaw), dict(data.get("params") or {}))


def build_sensor(name: str, params: dict | None = None, where: str = "sensor_params"):
    """The sensor plugin ``name`` built with ``params`` (each key checked, ``where`` is
    the config key that holds them) and its spec; a sensor that declares no shape,
    dtype or yaw is one line naming the plugin and its distribution."""
    params = dict(params or {})
    sensor = build_plugin("sensors", {"name": name, **params}, where=f"{where}.{name}")
    return sensor, declared(name, sensor, params)


def declared(name: str, sensor, params: dict) -> SensorSpec:
    """The spec a built sensor declares."""
    origin = registry("sensors").origin(name)
    missing = [a for a in ("shape", "dtype", "yaw_deg", "setup", "render") if not hasattr(sensor, a)]
    if missing:
        raise PluginError(f"{origin}: declares no '{missing[0]}' (a sensor declares shape, dtype and yaw_deg "
                          f"and has setup() and render(); docs/plugins.md)")
    shape = tuple(sensor.shape)
    if len(shape) != 3 or not all(isinstance(n, (int, np.integer)) and n > 0 for n in shape):
        raise PluginError(f"{origin}: shape {shape!r} is not (height, width, channels)")
    yaw = sensor.yaw_deg
    if yaw is not None and (isinstance(yaw, bool) or not isinstance(yaw, (int, float))):
        raise PluginError(f"{origin}: yaw_deg {yaw!r} is not a number of degrees or None")
    try:
        dtype = np.dtype(sensor.dtype).name
    except TypeError:
        raise PluginError(f"{origin}: dtype {sensor.dtype!r} is not a numpy dtype") from None
    return SensorSpec(name, tuple(int(n) for n in shape), dtype, None if yaw is None else float(yaw), params)


def sensor_spec(name: str, params: dict | None = None, where: str = "sensor_params") -> SensorSpec:
    """What sensor ``name`` built with ``params`` declares (it is built, not set up)."""
    return build_sensor(name, params, where)[1]


def check_image(spec: SensorSpec, image: np.ndarray) -> None:
    """A rendered image against its sensor's declaration."""
    if not isinstance(image, np.ndarray) or image.shape != spec.shape or image.dtype != np.dtype(spec.dtype):
        what = (f"a {image.dtype} image of shape {tuple(image.shape)}" if isinstance(image, np.ndarray)
                else f"{type(image).__name__}, not a numpy image")
        raise PluginError(f"{registry('sensors').origin(spec.name)}: rendered {what}, but declares "
                          f"{spec.dtype} {spec.shape}")


def require_central(names, key: str) -> None:
    if CENTRAL not in names:
        raise ConfigError(f"{key}: the {CENTRAL} camera is required (the probe, the affordance model and "
                          f"the BC driver read it); add it to {', '.join(names) or 'the list'}")


def check_sensor_params(sensor_params: dict, where: str = "sensor_params") -> dict[str, SensorSpec]:
    """``sensor_params`` names installed sensors only, each with parameters it takes."""
    for name in sensor_params:
        if name not in registry("sensors"):
            raise ConfigError(f"{where}.{name}: no sensor '{name}' is installed; sensors: "
                              f"{', '.join(registry('sensors').names())}")
    return {name: sensor_spec(name, params, where) for name, params in sensor_params.items()}
