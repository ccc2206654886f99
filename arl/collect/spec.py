"""What arl-collect collects: the config's keys checked and turned into a ``CollectSpec``.

Every value is checked here, before arl-collect writes anything: a value found bad only
by a worker would leave the dataset folder marked with it (``.collect.json``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from omegaconf import DictConfig

from arl.config import ConfigError, to_kwargs
from arl.registry import PluginError, registry
from arl.schema.collect import Collect
from arl.schema.typed import typed
from arl.sim.scene import TRAIN_WEATHERS, weather_set
from arl.sim.sensor import SensorSpec, require_central, sensor_spec
from arl.sim.world import check_lookahead, resolve_town

# keys that do not change what is written: a resumed run may change them
NOT_DATA = {"workers", "out_dir", "progress", "stage"}


@dataclass
class CollectSpec:
    """What to collect; everything here (but workers) decides the dataset's bytes."""

    town: str = "town01"
    traffic: str = "regular"
    weathers: tuple[str, ...] = TRAIN_WEATHERS
    policy: str = "expert"
    episodes: int = 8
    frames_per_episode: int = 400
    cameras: tuple[str, ...] = ("central", "left", "right")
    episodes_per_shard: int = 1
    seed: int = 0
    part: int = 0
    parts: int = 1
    route_min_m: float = 300.0
    jaywalk_rate: float = 0.01
    lookahead_m: float = 5.0
    expert: dict = field(default_factory=dict)  # the expert's human-like behaviours (arl.sim.ego.Expert); none if empty
    jpeg_quality: int = 90
    sensor_params: dict = field(default_factory=dict)  # camera name -> the parameters it is built with
    extra: dict = field(default_factory=dict)

    def shards(self) -> list[int]:
        """Shard indices of this part (a cluster job collects one part)."""
        n = -(-self.episodes // self.episodes_per_shard)
        return [s for s in range(n) if s % self.parts == self.part]

    def shard_episodes(self, shard: int) -> range:
        first = shard * self.episodes_per_shard
        return range(first, min(first + self.episodes_per_shard, self.episodes))

    def weather_of(self, episode: int) -> str:
        return self.weathers[episode % len(self.weathers)]  # balanced over the set

    def sensor_specs(self) -> dict[str, SensorSpec]:
        """What each camera is collected as (the manifest's ``sensor_specs``)."""
        return {cam: sensor_spec(cam, self.sensor_params.get(cam)) for cam in self.cameras}


def check_town(town, traffic) -> None:
    """The town is a plugin of ``arl.towns`` and ``traffic`` one of its presets."""
    try:
        if not isinstance(town, str):
            raise PluginError(town)
        presets = resolve_town(town).presets()
    except PluginError:
        raise ConfigError(f"town: '{town}' does not exist; towns: {', '.join(registry('towns').names())}") from None
    if traffic not in presets:
        raise ConfigError(f"traffic: town {town} has no traffic '{traffic}'; its presets: {', '.join(presets)}")


def spec_from_config(cfg: DictConfig) -> CollectSpec:
    """``cfg`` typed (arl.schema.collect) and turned into what to collect; every value
    whose valid set lives elsewhere (towns, weathers, sensors) checked against it."""
    cfg = typed(cfg, Collect)
    check_town(cfg.town, cfg.traffic)
    weathers = weather_set(cfg.weather)
    cameras = [str(c) for c in cfg.cameras]
    sensors = registry("sensors")
    twice = sorted({cam for cam in cameras if cameras.count(cam) > 1})
    if twice:
        raise ConfigError(f"cameras: {', '.join(twice)} listed more than once; each sensor is collected once")
    for cam in cameras:
        if cam not in sensors:
            raise ConfigError(f"cameras: unknown sensor '{cam}'; sensors: {', '.join(sensors.names())}")
    require_central(cameras, "cameras")
    sensor_params = to_kwargs(cfg.sensor_params or {})
    for name in sensor_params:
        if name not in cameras:
            raise ConfigError(f"sensor_params.{name}: '{name}' is not collected; cameras: {', '.join(cameras)}")
    for cam in cameras:
        spec = sensor_spec(cam, sensor_params.get(cam))
        if not spec.collectable:
            raise ConfigError(f"cameras: {sensors.origin(cam)} renders {spec.dtype} images of shape {spec.shape}; "
                              f"arl-collect stores uint8 RGB images (JPEG) only")
    if cfg.part >= cfg.parts:
        raise ConfigError(f"part: {cfg.part} is not in 0..{cfg.parts - 1} (parts={cfg.parts})")
    return CollectSpec(town=cfg.town, traffic=cfg.traffic, weathers=weathers, policy=cfg.policy,
                       episodes=cfg.episodes, frames_per_episode=cfg.frames_per_episode, cameras=tuple(cameras),
                       episodes_per_shard=cfg.episodes_per_shard, seed=cfg.seed, part=cfg.part, parts=cfg.parts,
                       route_min_m=float(cfg.route_min_m), jaywalk_rate=float(cfg.jaywalk_rate),
                       lookahead_m=check_lookahead(cfg.lookahead_m), expert=to_kwargs(cfg.expert),
                       jpeg_quality=cfg.jpeg_quality,
                       sensor_params=sensor_params)
