"""arl-collect: drive episodes in ARL-Town and write the contract's dataset folder.

Episodes are independent tasks grouped into fixed shards (shard s holds episodes
s*E .. s*E+E-1), and every episode is seeded from (seed, episode index) alone, so the
bytes of a shard do not depend on how many workers wrote it, on which machine of a
cluster, or on whether the run was interrupted. A shard appears under its final name
only once complete, and the manifest is written last: re-running the same command
keeps finished shards, redoes unfinished ones and then writes the manifest.
"""

from __future__ import annotations

import json
import logging
import multiprocessing as mp
import threading
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
from omegaconf import DictConfig, OmegaConf

from arl.config import ConfigError, check_keys
from arl.data import tar
from arl.data.format import CAMERAS, DatasetError, meta_labels
from arl.data.writer import LabelStats, atomic_write_bytes, sha256_of, write_manifest, write_shard
from arl.sim.scene import NEW_WEATHERS, TRAIN_WEATHERS, WEATHERS
from arl.sim.world import check_lookahead

log = logging.getLogger("arl.collect")

WEATHER_SETS = {"train": TRAIN_WEATHERS, "new": NEW_WEATHERS, "all": WEATHERS}
POLICIES = ("expert", "random")
TOP_LEVEL = {"task", "town", "traffic", "weather", "policy", "episodes", "frames_per_episode", "cameras",
             "episodes_per_shard", "workers", "seed", "part", "parts", "route_min_m", "jpeg_quality",
             "out_dir", "dataset", "progress", "jaywalk_rate", "lookahead_m"}
# keys that do not change what is written: a resumed run may change them
NOT_DATA = {"workers", "out_dir", "progress", "task", "dataset"}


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


def spec_from_config(cfg: DictConfig) -> CollectSpec:
    check_keys(cfg, TOP_LEVEL, "")
    weather = cfg.weather
    if isinstance(weather, str):
        weathers = WEATHER_SETS.get(weather, (weather,))
    else:
        weathers = tuple(weather)
    for w in weathers:
        if w not in WEATHERS:
            raise ConfigError(f"weather: unknown weather '{w}'; weathers: {', '.join(WEATHERS)} (or train, new, all)")
    if cfg.policy not in POLICIES:
        raise ConfigError(f"policy: '{cfg.policy}' is not one of {', '.join(POLICIES)}")
    for cam in cfg.cameras:
        if cam not in CAMERAS:
            raise ConfigError(f"cameras: unknown camera '{cam}'; cameras: {', '.join(CAMERAS)}")
    if "central" not in cfg.cameras:
        raise ConfigError("cameras: the central camera is required (every later stage reads it)")
    for key in ("episodes", "frames_per_episode", "episodes_per_shard", "parts"):
        if int(cfg[key]) < 1:
            raise ConfigError(f"{key}: must be at least 1, not {cfg[key]}")
    if not 0 <= int(cfg.part) < int(cfg.parts):
        raise ConfigError(f"part: {cfg.part} is not in 0..{int(cfg.parts) - 1} (parts={cfg.parts})")
    return CollectSpec(town=cfg.town, traffic=cfg.traffic, weathers=tuple(weathers), policy=cfg.policy,
                       episodes=int(cfg.episodes), frames_per_episode=int(cfg.frames_per_episode),
                       cameras=tuple(cfg.cameras), episodes_per_shard=int(cfg.episodes_per_shard),
                       seed=int(cfg.seed), part=int(cfg.part), parts=int(cfg.parts),
                       route_min_m=float(cfg.route_min_m), jaywalk_rate=float(cfg.jaywalk_rate),
                       lookahead_m=check_lookahead(cfg.lookahead_m), jpeg_quality=int(cfg.jpeg_quality))


def episode_seed(seed: int, episode: int, restart: int = 0) -> int:
    key = [seed, episode] if restart == 0 else [seed, episode, restart]
    return int(np.random.SeedSequence(key).generate_state(1)[0])


#: an episode slot that ends early (a crash, the goal) is refilled by new simulator
#: episodes, numbered slot * RESTARTS + j, until it holds frames_per_episode frames: the
#: random policy crashes often, and its data set must be as long as the expert's
RESTARTS = 1000


# ---- one worker process

_ENV = None
_COUNTER = None


def _init_worker(counter) -> None:
    global _COUNTER
    _COUNTER = counter


def _env(spec: CollectSpec):
    global _ENV
    key = (spec.town, spec.traffic, spec.cameras, spec.route_min_m, spec.jaywalk_rate, spec.lookahead_m)
    if _ENV is None or _ENV.spec_key != key:
        from arl.sim.envs import TownEnv
        _ENV = TownEnv(town=spec.town, traffic=spec.traffic, sensors=list(spec.cameras), weather=list(spec.weathers),
                       route_min_m=spec.route_min_m, jaywalk_rate=spec.jaywalk_rate, lookahead_m=spec.lookahead_m)
        _ENV.spec_key = key
    return _ENV


def drive_slot(spec: CollectSpec, slot: int) -> list[list[dict]]:
    """The simulator episodes that fill one episode slot, in order."""
    episodes, total = [], 0
    for j in range(RESTARTS):
        frames = drive_episode(spec, slot, j, spec.frames_per_episode - total)
        episodes.append(frames)
        total += len(frames)
        if total >= spec.frames_per_episode:
            break
    return episodes


def drive_episode(spec: CollectSpec, slot: int, restart: int, max_frames: int) -> list[dict]:
    """The frames of one episode: o_t, the policy's a_t (its reaction to o_t), labels of o_t."""
    import simplejpeg

    env = _env(spec)
    episode = slot * RESTARTS + restart
    weather = spec.weather_of(slot)
    obs, info = env.reset(seed=episode_seed(spec.seed, slot, restart), options={"weather": weather})
    frames = []
    for f in range(max_frames):
        action = env.expert_action() if spec.policy == "expert" else env.random_action()
        labels = info["labels"]
        steer, throttle, brake = (round(float(x), 5) for x in np.clip(action, [-1, 0, 0], [1, 1, 1]))
        meta = {"episode": episode, "frame": f, "time_s": round(f * env.world.dt, 4), "town": spec.town,
                "weather": weather, "traffic": spec.traffic, "policy": spec.policy,
                "speed": round(labels["speed"], 4), "command": labels["command"],
                "action": {"steer": steer, "throttle": throttle, "brake": brake},
                "affordances": {k: (round(float(v), 6) if k == "relative_angle" else int(v))
                                for k, v in info["affordances"].items()},
                "collision": bool(labels["collision"]), "labels": meta_labels(labels)}
        jpegs = {cam: simplejpeg.encode_jpeg(np.ascontiguousarray(obs[cam]), quality=spec.jpeg_quality,
                                             colorspace="RGB") for cam in spec.cameras}
        frames.append({"jpegs": jpegs, "meta": meta})
        if _COUNTER is not None:
            with _COUNTER.get_lock():
                _COUNTER.value += 1
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    return frames


def shard_name(shard: int) -> str:
    return f"shard-{shard:06d}.tar"


def collect_shard(args: tuple[CollectSpec, int, str]) -> str:
    spec, shard, out_dir = args
    episodes = [ep for slot in spec.shard_episodes(shard) for ep in drive_slot(spec, slot)]
    write_shard(Path(out_dir) / shard_name(shard), episodes)
    return shard_name(shard)


# ---- the run

def shard_entry(path: Path) -> dict:
    """A finished shard's manifest entry, read back from the file itself."""
    stats, frames, episodes = LabelStats(), 0, set()
    for sample in tar.samples(str(path)):
        meta = json.loads(bytes(sample["meta.json"]))
        stats.add(meta)
        frames += 1
        episodes.add(meta["episode"])
    return {"name": path.name, "frames": frames, "episodes": len(episodes), "sha256": sha256_of(path),
            "labels": stats.to_json()}


def _check_resumable(out: Path, cfg_data: dict) -> None:
    marker = out / ".collect.json"
    if marker.exists():
        before = json.loads(marker.read_text())
        changed = sorted(k for k in set(before) | set(cfg_data) if before.get(k) != cfg_data.get(k))
        if changed:
            k = changed[0]
            raise ConfigError(f"{out}: was collected with {k}={before.get(k)!r}, not {cfg_data.get(k)!r}; "
                              f"use another out_dir, or the same config to resume")
    else:
        existing = [p.name for p in out.glob("*.tar")]
        if existing:
            raise DatasetError(f"{out}: holds {len(existing)} shards that arl-collect did not start here; "
                               f"refusing to mix datasets (use another out_dir)")
        atomic_write_bytes(marker, json.dumps(cfg_data, sort_keys=True, indent=1).encode())


def run(cfg: DictConfig, out: Path) -> dict:
    spec = spec_from_config(cfg)
    workers = int(cfg.workers)
    if workers < 1:
        raise ConfigError(f"workers: must be at least 1, not {workers}")
    out.mkdir(parents=True, exist_ok=True)
    cfg_all = OmegaConf.to_container(cfg, resolve=True)
    cfg_data = {k: v for k, v in cfg_all.items() if k not in NOT_DATA}
    _check_resumable(out, cfg_data)
    for tmp in out.glob(".*.tmp"):
        tmp.unlink()  # a run killed mid-shard leaves these; the shard is redone
    todo = [s for s in spec.shards() if not (out / shard_name(s)).exists()]
    done = len(spec.shards()) - len(todo)
    if done:
        log.info("resuming: %d of %d shards already complete", done, len(spec.shards()))
    t0 = time.perf_counter()
    frames = _run_tasks(spec, todo, out, workers, bool(cfg.progress))
    elapsed = time.perf_counter() - t0
    entries = [shard_entry(out / shard_name(s)) for s in spec.shards()]
    manifest = write_manifest(out, entries, fps=1.0 / 0.05, sensors=list(spec.cameras),
                              config={**cfg_all, "spec": asdict(spec)}, episodes=sum(e["episodes"] for e in entries))
    log.info("%s: %d frames (%.2f h) in %d shards; collected %d frames in %.1f s (%.0f frames/s)",
             out, manifest["frames"], manifest["hours"], len(entries), frames, elapsed, frames / max(elapsed, 1e-9))
    return {"frames": manifest["frames"], "collected": frames, "seconds": elapsed}


def _run_tasks(spec: CollectSpec, shards: list[int], out: Path, workers: int, progress: bool) -> int:
    from tqdm import tqdm

    ctx = mp.get_context("spawn")
    counter = ctx.Value("q", 0)
    total = sum(len(spec.shard_episodes(s)) for s in shards) * spec.frames_per_episode
    bar = tqdm(total=total, unit="frame", desc="collect", disable=not progress or not shards, smoothing=0.1)
    stop = threading.Event()

    def follow():
        while not stop.wait(0.5):
            bar.n = counter.value
            bar.refresh()

    watcher = threading.Thread(target=follow, daemon=True)
    watcher.start()
    tasks = [(spec, s, str(out)) for s in shards]
    episodes = 0
    try:
        if workers == 1:
            _init_worker(counter)
            for task in tasks:
                collect_shard(task)
                episodes += len(spec.shard_episodes(task[1]))
                bar.set_postfix(episodes=episodes)
        else:
            with ctx.Pool(workers, initializer=_init_worker, initargs=(counter,)) as pool:
                for name in pool.imap_unordered(collect_shard, tasks):
                    episodes += len(spec.shard_episodes(int(name[6:12])))
                    bar.set_postfix(episodes=episodes)
    finally:
        stop.set()
        watcher.join()
        bar.n = counter.value
        bar.close()
    return counter.value
