"""Shards: fixed groups of episode slots (shard s holds slots s*E .. s*E+E-1), each one job
for a pool of worker processes, written whole or not at all."""

from __future__ import annotations

import json
import multiprocessing as mp
import threading
from pathlib import Path

from arl.collect.episode import Worker, drive_slot
from arl.collect.spec import CollectSpec
from arl.data import tar
from arl.data.writer import LabelStats, sha256_of, write_shard


def shard_name(shard: int) -> str:
    return f"shard-{shard:06d}.tar"


def collect_shard(worker: Worker, spec: CollectSpec, shard: int, out_dir: str) -> str:
    episodes = [ep for slot in spec.shard_episodes(shard) for ep in drive_slot(worker, spec, slot)]
    write_shard(Path(out_dir) / shard_name(shard), episodes)
    return shard_name(shard)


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


_POOL_WORKER: Worker | None = None  # set in each pool process by _init_pool_process


def _init_pool_process(counter) -> None:
    global _POOL_WORKER
    _POOL_WORKER = Worker(counter)


def _collect_in_pool(job: tuple[CollectSpec, int, str]) -> str:
    return collect_shard(_POOL_WORKER, *job)


def collect_shards(spec: CollectSpec, shards: list[int], out: Path, workers: int, progress: bool) -> int:
    """Collect ``shards`` into ``out`` with ``workers`` processes; returns the frames driven."""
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
    jobs = [(spec, s, str(out)) for s in shards]
    episodes = 0
    try:
        if workers == 1:
            worker = Worker(counter)
            for job in jobs:
                collect_shard(worker, *job)
                episodes += len(spec.shard_episodes(job[1]))
                bar.set_postfix(episodes=episodes)
        else:
            with ctx.Pool(workers, initializer=_init_pool_process, initargs=(counter,)) as pool:
                for name in pool.imap_unordered(_collect_in_pool, jobs):
                    episodes += len(spec.shard_episodes(int(name[6:12])))
                    bar.set_postfix(episodes=episodes)
    finally:
        stop.set()
        watcher.join()
        bar.n = counter.value
        bar.close()
    return counter.value
