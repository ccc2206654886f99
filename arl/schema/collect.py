"""arl-collect's config (conf/collect.yaml and the dataset presets).

``weather`` takes a weather's name, a set's or a list (arl.sim.scene.weather_set checks
it); ``town`` and ``traffic`` are checked against the installed towns and their presets."""

from dataclasses import dataclass
from typing import Any, List, Optional

from omegaconf import MISSING

from arl.schema.fields import at_least, one_of, within
from arl.schema.train import Section
from arl.words import FRAME_S, HUMAN_OPTIONS, POLICIES


@dataclass
class Human:
    """``expert``: the expert's human-like behaviours (arl.sim.ego.Expert); 0 turns one off."""

    reaction_s: float = within(*HUMAN_OPTIONS["reaction_s"])
    start_delay_s: float = within(*HUMAN_OPTIONS["start_delay_s"])
    steer_noise: float = within(*HUMAN_OPTIONS["steer_noise"])
    steer_noise_peak: float = within(*HUMAN_OPTIONS["steer_noise_peak"])
    stop_short_m: float = within(*HUMAN_OPTIONS["stop_short_m"])
    light_decel: float = within(*HUMAN_OPTIONS["light_decel"])


@dataclass
class Collect:
    stage: str = MISSING
    town: str = MISSING
    traffic: str = MISSING
    weather: Any = MISSING
    policy: str = one_of(*POLICIES)
    episodes: int = at_least(1)
    frames_per_episode: int = at_least(1)
    cameras: List[str] = MISSING
    sensor_params: Optional[Section] = MISSING
    episodes_per_shard: int = at_least(1)
    route_min_m: float = at_least(0)
    jaywalk_rate: float = within(0, 1 / FRAME_S)  # per second: above one a frame is no probability
    lookahead_m: float = MISSING  # > 0: arl.sim.world.check_lookahead
    expert: Human = MISSING
    jpeg_quality: int = within(1, 100)
    workers: int = at_least(1)
    seed: int = at_least(0)
    part: int = at_least(0)  # < parts: arl.collect.spec
    parts: int = at_least(1)
    progress: bool = MISSING
    out_dir: str = MISSING
