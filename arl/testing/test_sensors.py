"""Every selected sensor renders what it declares, and can be collected, checked and
trained on."""

import numpy as np
import pytest

from arl.data.check import check_dataset
from arl.data.datamodule import ShardDataModule
from arl.sim.scene import WEATHERS
from arl.sim.sensor import build_sensor, sensor_spec


def test_sensor_renders_what_it_declares(sensor_name, world):
    sensor, spec = build_sensor(sensor_name)
    sensor.setup(world.static)
    frames = [sensor.render(world.frame_state(), w) for w in WEATHERS[:2]]
    for img in frames:
        assert img.dtype == np.dtype(spec.dtype) and img.shape == spec.shape
        assert img.std() > 5, "a blank image"
    assert np.array_equal(sensor.render(world.frame_state(), WEATHERS[0]), frames[0]), "not deterministic"


def test_sensor_is_collected_checked_and_streamed(sensor_name, town_data):
    spec = sensor_spec(sensor_name)
    if not spec.collectable:
        pytest.skip(f"sensor '{sensor_name}' renders {spec.dtype} {spec.shape}: arl-collect stores uint8 RGB only")
    assert not check_dataset(town_data), "\n".join(map(str, check_dataset(town_data)))
    dm = ShardDataModule(str(town_data), batch_size=4, cameras=[sensor_name], shuffle_buffer=1)
    dm.setup()
    batch = next(iter(dm.train_dataloader()))
    height, width, channels = spec.shape
    assert tuple(batch["image"].shape) == (4, channels, height, width)
    assert batch["camera"] == [sensor_name] * 4
