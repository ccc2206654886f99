"""What arl-collect collects: the config's keys checked and turned into a ``CollectSpec``.

Every value is checked here, before arl-collect writes anything: a value found bad only
by a worker would leave the dataset folder marked with it (``.collect.json``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from omegaconf import DictConfig

from arl.config import ConfigError, check_keys, to_kwargs
from arl.registry import registry
from arl.sim.scene import TRAIN_WEATHERS, WEATHER_SETS, WEATHERS
from arl.sim.sensor import SensorSpec, require_central, sensor_spec
from arl.sim.world import check_lookahead, resolve_town

POLICIES = ("expert", "random")
FRAME_S = 0.05  # the simulator's step (20 fps): a jaywalk rate above 1 / FRAME_S per second is no probability
TOP_LEVEL = {"stage", "town", "traffic", "weather", "policy", "episodes", "frames_per_episode", "cameras",
             "episodes_per_shard", "workers", "seed", "part", "parts", "route_min_m", "jpeg_quality",
             "out_dir", "dataset", "progress", "jaywalk_rate", "lookahead_m", "sensor_params"}
# keys that do not change what is written: a resumed run may change them
NOT_DATA = {"workers", "out_dir", "progress", "stage", "dataset"}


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


def number(cfg, key: str, low: float | None = None, high: float | None = None, whole: bool = False):
    """``cfg[key]`` as an int (``whole``) or a float within [low, high], or a one-line error."""
    value = cfg[key]
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    ok = ok and (not whole or float(value).is_integer())
    ok = ok and (low is None or value >= low) and (high is None or value <= high)
    if not ok:
        kind = "a whole number" if whole else "a number"
        bounds = (f" in {low}..{high}" if high is not None else f" >= {low}") if low is not None else ""
        raise ConfigError(f"{key}: must be {kind}{bounds}, not {value!r}")
    return int(value) if whole else float(value)


def check_town(town, traffic) -> None:
    """The town is a plugin of ``arl.towns`` and ``traffic`` one of its presets."""
    from arl.registry import PluginError

    try:
        if not isinstance(town, str):
            raise PluginError(town)
        presets = resolve_town(town).presets()
    except PluginError:
        raise ConfigError(f"town: '{town}' does not exist; towns: {', '.join(registry('towns').names())}") from None
    if traffic not in presets:
        raise ConfigError(f"traffic: town {town} has no traffic '{traffic}'; its presets: {', '.join(presets)}")


def spec_from_config(cfg: DictConfig) -> CollectSpec:
    check_keys(cfg, TOP_LEVEL, "")
    check_town(cfg.town, cfg.traffic)
    weather = cfg.weather
    if isinstance(weather, str):
        weathers = WEATHER_SETS.get(weather, (weather,))
    else:
        weathers = tuple(weather)
    if not weathers:
        raise ConfigError(f"weather: no weather given; weathers: {', '.join(WEATHERS)} (or {', '.join(WEATHER_SETS)})")
    for w in weathers:
        if w not in WEATHERS:
            raise ConfigError(f"weather: unknown weather '{w}'; weathers: {', '.join(WEATHERS)} "
                              f"(or {', '.join(WEATHER_SETS)})")
    if cfg.policy not in POLICIES:
        raise ConfigError(f"policy: '{cfg.policy}' is not one of {', '.join(POLICIES)}")
    cameras = [str(c) for c in cfg.cameras]
    sensors = registry("sensors")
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
    counts = {key: number(cfg, key, 1, whole=True) for key in ("episodes", "frames_per_episode",
                                                               "episodes_per_shard", "parts")}
    part = number(cfg, "part", 0, whole=True)
    if part >= counts["parts"]:
        raise ConfigError(f"part: {part} is not in 0..{counts['parts'] - 1} (parts={counts['parts']})")
    return CollectSpec(town=cfg.town, traffic=cfg.traffic, weathers=tuple(weathers), policy=cfg.policy,
                       episodes=counts["episodes"], frames_per_episode=counts["frames_per_episode"],
                       cameras=tuple(cameras), episodes_per_shard=counts["episodes_per_shard"],
                       seed=number(cfg, "seed", 0, whole=True), part=part, parts=counts["parts"],
                       route_min_m=number(cfg, "route_min_m", 0),
                       jaywalk_rate=number(cfg, "jaywalk_rate", 0, 1 / FRAME_S),
                       lookahead_m=check_lookahead(cfg.lookahead_m),
                       jpeg_quality=number(cfg, "jpeg_quality", 1, 100, whole=True), sensor_params=sensor_params)
