"""Loader throughput per worker against bare JPEG decoding of the same images."""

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


def run(data: str | None = None, repeats: int = 5, batch_size: int = 64, offset: int = 5):
    """One dict per figure; one process stands for one loader worker."""
    torch.set_num_threads(1)
    with tempfile.TemporaryDirectory() as tmp:
        if data is None:
            from arl.data.synthetic import make_dataset
            data = str(Path(tmp) / "data")
            make_dataset(data, episodes=8, frames_per_episode=250, episodes_per_shard=2)
        urls, shards = shard_urls(Path(data), read_manifest(data))
        jpegs = [bytes(p) for u in urls for n, p in tar.members(tar.read_shard_bytes(u))
                 if n.endswith(".central.jpg")]

        def bare() -> int:
            for b in jpegs:
                simplejpeg.decode_jpeg(b)
            return len(jpegs)

        fns, scale = {"bare": bare}, {}
        for pairs in (False, True):
            spec = StreamSpec(pairs=pairs, offset=offset, shuffle_buffer=1000)
            counts = [spec.samples_in(s) for s in shards]
            stream = ShardStream(urls, counts, spec, batch_size=batch_size, seed=0)
            name = "pairs" if pairs else "frames"
            fns[name] = lambda stream=stream: sum(len(b["key"]) for b in stream)
            scale[name] = len(jpegs) / sum(counts)  # each frame is decoded once, pairs or not
        rates = interleaved(fns, repeats)
        yield {"name": "loader_bare_jpeg_decode", "frames_per_s": summary(rates["bare"])["median"],
               **summary(rates["bare"]), "frames": len(jpegs), "decoder": "simplejpeg"}
        for name in ("frames", "pairs"):
            fps = [r * scale[name] for r in rates[name]]
            ratios = [f / b for f, b in zip(fps, rates["bare"])]
            yield {"name": f"loader_{name}", "frames_per_s": statistics.median(fps),
                   "samples_per_s": statistics.median(rates[name]),
                   "vs_bare_decode": statistics.median(ratios), **summary(fps), "workers": 1,
                   "batch_size": batch_size, "offset": offset if name == "pairs" else None}
