"""arl-drive: config -> benchmark tasks -> one results.json and episodes.csv per condition.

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
from arl.drive.benchmark import Task, check_town, run_tasks
from arl.drive.results import write_run
from arl.drive.routes import select_routes

log = logging.getLogger("arl.drive")
TOP_LEVEL = {"task", "agent", "affordances", "model_ckpt", "town", "traffic", "weather", "routes", "route",
             "repetitions", "seed", "workers", "video", "progress", "out_dir", "max_route_m", "max_steps", "label",
             "weathers_per_route", "lookahead_m"}


def _values(value) -> tuple[list, bool]:
    if isinstance(value, (list, tuple, ListConfig)):
        return [str(v) for v in value], True
    return [str(value)], False


def tasks_from_config(cfg: DictConfig, run_dir: Path) -> list[tuple[Path, Task]]:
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
        out.append((folder, Task(agent=agent, town=town, traffic=traffic, weather=weather,
                                 routes=select_routes(town, int(cfg.routes), cfg.route),
                                 repetitions=int(cfg.repetitions), seed=int(cfg.seed),
                                 video_dir=str(folder / "videos") if cfg.video else None,
                                 max_route_m=None if cfg.max_route_m is None else float(cfg.max_route_m),
                                 max_steps=None if cfg.max_steps is None else int(cfg.max_steps),
                                 weathers_per_route=str(cfg.weathers_per_route), lookahead_m=cfg.lookahead_m)))
    return out


def run(cfg: DictConfig, run_dir: Path) -> list[dict]:
    planned = tasks_from_config(cfg, run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "config.yaml").write_text(OmegaConf.to_yaml(cfg, resolve=True))
    for folder, task in planned:
        if task.video_dir:
            Path(task.video_dir).mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    episodes = run_tasks([t for _, t in planned], int(cfg.workers), bool(cfg.progress))
    elapsed = time.perf_counter() - t0
    results = []
    for (folder, task), eps in zip(planned, episodes):
        meta = {"town": task.town, "traffic": task.traffic, "weather": task.weather,
                "weathers": list(task.weathers()), "agent": task.agent, "routes": task.routes,
                "repetitions": task.repetitions, "seed": task.seed, "max_route_m": task.max_route_m,
                "max_steps": task.max_steps, "weathers_per_route": task.weathers_per_route,
                "lookahead_m": task.lookahead_m, "label": cfg.label}
        res = write_run(folder, eps, meta)
        results.append(res)
        log.info("%s %s %s: success %.1f %%, red lights %.1f %%, %d episodes -> %s", task.town, task.traffic,
                 task.weather, res["success_rate"], res["red_light_rate"], res["episodes"], folder)
    cpu = sum(e.cpu_s for eps in episodes for e in eps)
    log.info("%d episodes in %.1f s with %d workers (%.1f CPU s in episodes)", sum(map(len, episodes)), elapsed,
             int(cfg.workers), cpu)
    return results
