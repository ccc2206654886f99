"""Shards: fixed groups of episode slots (shard s holds slots s*E .. s*E+E-1), each one job
for a pool of worker processes, written whole or not at all."""

from __future__ import annotations

import ctypes
import json
import logging
import multiprocessing as mp
import os
import signal
import sys
import threading
import time
from pathlib import Path

from tqdm import tqdm

from arl.collect.episode import Worker, drive_slot
from arl.collect.spec import CollectSpec
from arl.data import tar
from arl.data.format import unreadable
from arl.data.writer import LabelStats, sha256_of, write_shard

log = logging.getLogger("arl.collect")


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
        if "meta.json" not in sample:
            raise tar.TarFormatError(f"sample '{sample['__key__']}' has no meta.json")
        meta = json.loads(bytes(sample["meta.json"]))
        stats.add(meta)
        frames += 1
        episodes.add(meta["episode"])
    return {"name": path.name, "frames": frames, "episodes": len(episodes), "sha256": sha256_of(path),
            "bytes": path.stat().st_size, "labels": stats.to_json()}


def finished_entry(spec: CollectSpec, shard: int, path: Path) -> dict | None:
    """The manifest entry of a shard that a resumed run finds under its final name; None,
    with a warning naming it, when it is damaged (a copy cut short, a disk error): it is
    then collected again, to the same bytes. A shard cut at a member boundary reads as a
    valid tar, so its frames are counted: every episode slot holds frames_per_episode."""
    try:
        entry = shard_entry(path)
    except OSError as exc:
        raise unreadable(path, exc) from None
    except (ValueError, KeyError, TypeError) as exc:  # a broken tar, or a sample's meta.json
        problem = f"is damaged ({exc})"
    else:
        want = len(spec.shard_episodes(shard)) * spec.frames_per_episode
        if entry["frames"] == want:
            return entry
        problem = f"is damaged (it holds {entry['frames']} of its {want} frames)"
    log.warning("%s %s; collecting it again", path, problem)
    return None


_POOL_WORKER: Worker | None = None  # set in each pool process by _init_pool_process
PR_SET_PDEATHSIG = 1  # linux/prctl.h


def _die_with(parent: int) -> None:
    """A pool process ends when the collecting process does, however that ends (kill -9
    included): an orphan would go on writing shards into a folder that another run may
    by then hold. Linux kills it at once (PR_SET_PDEATHSIG); elsewhere a thread watches
    for the parent to go."""
    if sys.platform.startswith("linux"):
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    else:
        def watch():
            while os.getppid() == parent:
                time.sleep(0.2)
            os._exit(1)

        threading.Thread(target=watch, daemon=True).start()
    if os.getppid() != parent:  # it went before the signal was asked for
        os._exit(1)


def _init_pool_process(counter, parent: int) -> None:
    global _POOL_WORKER
    _die_with(parent)
    _POOL_WORKER = Worker(counter)


def _collect_in_pool(job: tuple[CollectSpec, int, str]) -> str:
    return collect_shard(_POOL_WORKER, *job)


def collect_shards(spec: CollectSpec, shards: list[int], out: Path, workers: int, progress: bool) -> int:
    """Collect ``shards`` into ``out`` with ``workers`` processes; returns the frames driven."""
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
            with ctx.Pool(workers, initializer=_init_pool_process, initargs=(counter, os.getpid())) as pool:
                for name in pool.imap_unordered(_collect_in_pool, jobs):
                    episodes += len(spec.shard_episodes(int(name[6:12])))
                    bar.set_postfix(episodes=episodes)
    finally:
        stop.set()
        watcher.join()
        bar.n = counter.value
        bar.close()
    return counter.value
