"""Loader throughput per worker against bare JPEG decoding of the same images, and how
many episodes a batch mixes."""

from __future__ import annotations

import statistics
import tempfile
from pathlib import Path

import simplejpeg
import torch

from arl.bench.timing import interleaved, summary
from arl.data import tar
from arl.data.format import read_manifest
from arl.data.pipeline import ShardStream, StreamSpec, shard_urls

MIXING_EPISODES = 60  # the synthetic set: 60 episodes of 50 frames, two a shard (as arl-collect writes them)


def episodes_per_batch(stream: ShardStream) -> float:
    """Mean number of distinct episodes in a batch over one epoch of ``stream``, every
    worker's batches counted as the DataLoader makes them (each batch comes from one)."""
    counts = []
    for worker in range(stream.num_workers):
        for batch in stream.worker_batches(worker):
            metas = (batch["t"] if "t" in batch else batch)["meta"]
            counts.append(len({m["episode"] for m in metas}))
    return statistics.fmean(counts)


def _stream(urls, shards, pairs: bool, batch_size: int, offset: int, workers: int = 1) -> ShardStream:
    spec = StreamSpec(pairs=pairs, offset=offset, shuffle_buffer=1000)
    return ShardStream(urls, shards, spec, batch_size=batch_size, num_workers=workers, seed=0)


def _epoch(stream: ShardStream) -> int:
    """Samples of one epoch of all the stream's workers, made in turn in this process."""
    return sum(len(b["key"]) for w in range(stream.num_workers) for b in stream.worker_batches(w))


def run(data: str | None = None, repeats: int = 5, batch_size: int = 64, offset: int = 5):
    """One dict per figure; one process stands for the loader workers (one after the other)."""
    torch.set_num_threads(1)
    with tempfile.TemporaryDirectory() as tmp:
        if data is None:
            from arl.data.synthetic import make_dataset
            data = str(Path(tmp) / "data")
            make_dataset(data, episodes=MIXING_EPISODES, frames_per_episode=50, episodes_per_shard=2)
        urls, shards = shard_urls(Path(data), read_manifest(data))
        jpegs = [bytes(p) for u in urls for n, p in tar.members(tar.open_shard(u)) if n.endswith(".central.jpg")]

        def bare() -> int:
            for b in jpegs:
                simplejpeg.decode_jpeg(b)
            return len(jpegs)

        fns, scale, streams = {"bare": bare}, {}, {}
        for pairs in (False, True):
            for workers in (1, 2):
                stream = _stream(urls, shards, pairs, batch_size, offset, workers)
                name = ("pairs" if pairs else "frames") + ("" if workers == 1 else "_2_workers")
                streams[name] = stream
                fns[name] = lambda stream=stream: _epoch(stream)
                scale[name] = len(jpegs) / sum(stream.loads)  # each frame is decoded once, pairs or not
        rates = interleaved(fns, repeats)
        yield {"name": "loader_bare_jpeg_decode", "frames_per_s": summary(rates["bare"])["median"],
               **summary(rates["bare"]), "frames": len(jpegs), "decoder": "simplejpeg"}
        for name, stream in streams.items():
            fps = [r * scale[name] for r in rates[name]]
            ratios = [f / b for f, b in zip(fps, rates["bare"])]
            yield {"name": f"loader_{name}", "frames_per_s": statistics.median(fps),
                   "samples_per_s": statistics.median(rates[name]),
                   "vs_bare_decode": statistics.median(ratios), **summary(fps), "workers": stream.num_workers,
                   "batch_size": batch_size, "offset": offset if stream.spec.pairs else None}
        for name, stream in streams.items():
            yield {"name": f"loader_mixing_{name}", "episodes_per_batch": episodes_per_batch(stream),
                   "episodes": sum(s["episodes"] for s in shards), "workers": stream.num_workers,
                   "batch_size": batch_size}
