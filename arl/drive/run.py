"""arl-drive: config -> benchmark conditions -> one results.json and episodes.csv per condition.

One call drives one condition (town, traffic, weather set) into the run folder. Lists
(``town=[town01,town02] traffic=[empty,regular,dense] weather=[train,new]``) drive every
combination in one worker pool, each into ``RUN/<town>_<traffic>_<weather>/``: the
whole benchmark in one command, without a pool start per condition.
"""

from __future__ import annotations

import itertools
import logging
import time
from pathlib import Path

from omegaconf import DictConfig, ListConfig, OmegaConf

from arl.config import check_keys, to_kwargs
from arl.drive.benchmark import Condition, check_town, run_conditions
from arl.drive.results import write_run
from arl.drive.routes import select_routes

log = logging.getLogger("arl.drive")
TOP_LEVEL = {"stage", "agent", "affordances", "model_ckpt", "town", "traffic", "weather", "routes", "route",
             "repetitions", "seed", "workers", "video", "progress", "out_dir", "max_route_m", "max_steps", "label",
             "weathers_per_route", "lookahead_m", "sensor_params"}


def _values(value) -> tuple[list, bool]:
    if isinstance(value, (list, tuple, ListConfig)):
        return [str(v) for v in value], True
    return [str(value)], False


def conditions_from_config(cfg: DictConfig, run_dir: Path) -> list[tuple[Path, Condition]]:
    check_keys(cfg, TOP_LEVEL, "")
    towns, many_t = _values(cfg.town)
    traffics, many_f = _values(cfg.traffic)
    weathers, many_w = _values(cfg.weather)
    many = many_t or many_f or many_w
    agent = to_kwargs(cfg.agent)
    out = []
    for town, traffic, weather in itertools.product(towns, traffics, weathers):
        folder = run_dir / f"{town}_{traffic}_{weather}" if many else run_dir
        check_town(town)
        out.append((folder, Condition(agent=agent, town=town, traffic=traffic, weather=weather,
                                      routes=select_routes(town, int(cfg.routes), cfg.route),
                                      repetitions=int(cfg.repetitions), seed=int(cfg.seed),
                                      video_dir=str(folder / "videos") if cfg.video else None,
                                      max_route_m=None if cfg.max_route_m is None else float(cfg.max_route_m),
                                      max_steps=None if cfg.max_steps is None else int(cfg.max_steps),
                                      weathers_per_route=str(cfg.weathers_per_route),
                                      lookahead_m=cfg.lookahead_m, sensor_params=to_kwargs(cfg.sensor_params or {}))))
    return out


def run(cfg: DictConfig, run_dir: Path) -> list[dict]:
    planned = conditions_from_config(cfg, run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "config.yaml").write_text(OmegaConf.to_yaml(cfg, resolve=True))
    for _, condition in planned:
        if condition.video_dir:
            Path(condition.video_dir).mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    episodes = run_conditions([t for _, t in planned], int(cfg.workers), bool(cfg.progress))
    elapsed = time.perf_counter() - t0
    results = []
    for (folder, condition), eps in zip(planned, episodes):
        meta = {"town": condition.town, "traffic": condition.traffic, "weather": condition.weather,
                "weathers": list(condition.weathers()), "agent": condition.agent, "routes": condition.routes,
                "repetitions": condition.repetitions, "seed": condition.seed,
                "max_route_m": condition.max_route_m, "max_steps": condition.max_steps,
                "weathers_per_route": condition.weathers_per_route, "lookahead_m": condition.lookahead_m,
                "sensor_params": condition.sensor_params,
                "label": cfg.label}
        res = write_run(folder, eps, meta)
        results.append(res)
        log.info("%s %s %s: success %.1f %%, red lights %.1f %%, %d episodes -> %s", condition.town,
                 condition.traffic, condition.weather, res["success_rate"], res["red_light_rate"], res["episodes"],
                 folder)
    cpu = sum(e.cpu_s for eps in episodes for e in eps)
    log.info("%d episodes in %.1f s with %d workers (%.1f CPU s in episodes)", sum(map(len, episodes)), elapsed,
             int(cfg.workers), cpu)
    return results
