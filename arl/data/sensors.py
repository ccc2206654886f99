"""The sensors of a dataset: what each was collected as, which the loader and
``arl data check`` hold its images to.

arl-collect writes every sensor's spec (shape, dtype, yaw, parameters) into the
manifest's ``sensor_specs``; a folder written without them (a CARLA import, say) is
read with the installed plugin's declaration at its default parameters.
"""

from __future__ import annotations

from arl.registry import registry
from arl.sim.sensor import CENTRAL, SensorSpec, sensor_spec

from .format import DatasetError


def dataset_sensors(manifest: dict) -> dict[str, SensorSpec | None]:
    """Sensor name -> its spec, for every sensor of the manifest (the central camera
    alone when it names none); None for a sensor that the manifest does not describe
    and no installed plugin declares."""
    described = manifest.get("sensor_specs") or {}
    out: dict[str, SensorSpec | None] = {}
    for name in manifest.get("sensors", [CENTRAL]):
        if name in described:
            out[name] = SensorSpec.from_json(name, described[name])
        elif name in registry("sensors"):
            out[name] = sensor_spec(name)
        else:
            out[name] = None
    return out


def stream_sensors(folder, manifest: dict, cameras, key: str = "data.cameras") -> dict[str, SensorSpec]:
    """The specs of ``cameras`` for training on ``folder``: each must be in the dataset
    and described, and all of one shape (a batch stacks them)."""
    available = dataset_sensors(manifest)
    out = {}
    for cam in cameras:
        if cam not in available:
            raise DatasetError(f"{folder}: has no sensor '{cam}' ({key} asks for it); its sensors: "
                               f"{', '.join(available)}")
        if available[cam] is None:
            raise DatasetError(f"{folder}: sensor '{cam}' is neither described in manifest.json nor installed "
                               f"(install the plugin that provides it)")
        out[cam] = available[cam]
    if len({spec.shape for spec in out.values()}) > 1:
        listed = ", ".join(f"{n} {s.shape}" for n, s in out.items())
        raise DatasetError(f"{folder}: {key} mixes image shapes ({listed}); one batch stacks images of one shape")
    return out
