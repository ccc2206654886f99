"""arl-drive's config (conf/drive.yaml and its agent group).

``town``, ``traffic`` and ``weather`` take one name or a list (every combination is
driven): OmegaConf has no unions, so they are ``Any`` here and checked by the benchmark
(the town's presets, the weather sets); ``routes`` and ``route`` by the town's routes."""

from dataclasses import dataclass
from typing import Any, Optional

from omegaconf import MISSING

from arl.schema.fields import above, at_least, one_of
from arl.schema.train import Section
from arl.words import WEATHERS_PER_ROUTE


@dataclass
class Drive:
    stage: str = MISSING
    agent: Section = MISSING
    town: Any = MISSING
    traffic: Any = MISSING
    weather: Any = MISSING
    weathers_per_route: str = one_of(*WEATHERS_PER_ROUTE)
    lookahead_m: float = MISSING  # > 0: arl.sim.world.check_lookahead
    sensor_params: Optional[Section] = MISSING
    affordances: str = MISSING  # the agent's (arl.plugins.agents.affordances)
    model_ckpt: Optional[str] = MISSING
    routes: int = MISSING  # 1..25: arl.drive.routes.select_routes
    route: Optional[int] = MISSING
    max_route_m: Optional[float] = above(0)
    max_steps: Optional[int] = at_least(1)
    blocked_s: Optional[float] = above(0)
    repetitions: int = at_least(1)
    seed: int = at_least(0)
    workers: int = at_least(1)
    batch: int = at_least(1)
    video: bool = MISSING
    progress: bool = MISSING
    label: Optional[str] = MISSING
    out_dir: str = MISSING
