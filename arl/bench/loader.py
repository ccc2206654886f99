"""``arl bench loader``: the loader's throughput, and how well its batches mix episodes.

- ``run``: one process standing for the loader workers (one after the other), against
  bare JPEG decoding of the same images, and how many episodes a batch mixes;
- ``with_workers``: the training loader with 4, 8, 16 ... worker processes on a dataset
  folder (does it feed a GPU?), decoding in the workers or on the device;
- ``device_decode``: batched decoding on the device alone, and its pixels against the
  workers' decoder.
"""

from __future__ import annotations

import itertools
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import simplejpeg
import torch

from arl.bench.commands import failure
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


def _window_rates(batches, device: torch.device, decode: str, warmup: int, windows: int, per_window: int,
                  on_error: str = "raise") -> list[float]:
    """Images/s per window of ``per_window`` batches, after ``warmup`` batches (the
    workers' start, their first shuffle buffers and the prefetched queue)."""
    from arl.bench.windows import images_in, synchronize
    from arl.data.jpeg import decode_batch

    rates, count, t0 = [], 0, None
    for i, batch in enumerate(batches):
        if decode == "device":
            batch = decode_batch(batch, device, on_error)
        count += images_in(batch)
        done = i + 1 - warmup
        if done == 0 or (done > 0 and done % per_window == 0):
            synchronize(device)
            now = time.perf_counter()
            if t0 is not None:
                rates.append(count / (now - t0))
                if len(rates) == windows:
                    return rates
            count, t0 = 0, now
    return rates


def _endless(loader):
    while True:
        yield from loader


def with_workers(data: str, workers=(4, 8, 16), batch_size: int = 120, cameras=("central", "left", "right"),
                 modes=("frames", "pairs"), decodes=("workers",), windows: int = 3, offset: int = 5):
    """The training loader (persistent workers, pinned memory on a GPU) as arl-train
    builds it, images/s with each number of workers; with ``decode=device`` the batches
    are decoded on the device in the main process as arl-train does. A measurement that
    fails is a row with ``ok: false`` and its error."""
    device = torch.device("cuda" if torch.cuda.is_available() else "cpu")
    for mode, decode, w in itertools.product(modes, decodes, workers):
        row = {"name": "loader_workers", "mode": mode, "decode": decode, "workers": w, "batch_size": batch_size,
               "cameras": len(cameras), "device": str(device), "cpus": _cpus()}
        print(f"loader: {mode}, decode {decode}, {w} workers ...", file=sys.stderr, flush=True)
        try:
            row.update(ok=True, **_loader_rates(data, w, batch_size, cameras, mode, decode, windows, offset, device))
        except Exception as exc:  # noqa: BLE001  one measurement's failure is its row; the others still run
            row.update(ok=False, error=failure(exc))
        print(f"loader: {mode}, decode {decode}, {w} workers: "
              + (f"{row['images_per_s']:,.0f} images/s" if row["ok"] else f"FAILED {row['error']}"),
              file=sys.stderr, flush=True)
        yield row


def _loader_rates(data, w, batch_size, cameras, mode, decode, windows, offset, device) -> dict:
    from arl.data.datamodule import ShardDataModule

    dm = ShardDataModule(data, batch_size=batch_size, num_workers=w, pairs=mode == "pairs", offset=offset,
                         cameras=tuple(cameras), decode=decode)
    dm.setup()
    loader = dm.train_dataloader()
    per_window = max(20, 4 * w)
    batches = _endless(loader)
    try:
        rates = _window_rates(batches, device, decode, warmup=5 * w + 5, windows=windows, per_window=per_window)
    finally:
        batches.close()
        loader.close()  # the next measurement gets the cores to itself
    return {"images_per_s": statistics.median(rates), **summary(rates), "epoch_batches": len(loader),
            "batches_per_window": per_window, "pin_memory": dm.pin_memory}


def device_decode(data: str, batch_size: int = 120, repeats: int = 5):
    """decode_batch alone on packed batches of the dataset's JPEGs, and how its pixels
    compare with the workers' decoder (simplejpeg) on the same images."""
    device = torch.device("cuda" if torch.cuda.is_available() else "cpu")
    row = {"name": "loader_device_decode", "device": str(device), "batch_size": batch_size}
    try:
        row.update(ok=True, **_device_decode_rates(data, batch_size, repeats, device))
    except Exception as exc:  # noqa: BLE001  reported as the row's error
        row.update(ok=False, error=failure(exc))
    yield row


def _device_decode_rates(data: str, batch_size: int, repeats: int, device: torch.device) -> dict:
    from arl.bench.windows import synchronize
    from arl.data.jpeg import decode_batch, pack

    urls, _ = shard_urls(Path(data), read_manifest(data))
    jpegs = [bytes(p) for u in urls[:8] for n, p in tar.members(tar.open_shard(u)) if n.endswith(".jpg")]
    batches = [{**pack(jpegs[i:i + batch_size]), "key": [""] * batch_size}
               for i in range(0, len(jpegs) - batch_size + 1, batch_size)]
    decode_batch(batches[0], device)  # the decoder's start
    rates = []
    for _ in range(repeats):
        synchronize(device)
        t0 = time.perf_counter()
        for b in batches:
            decode_batch(b, device)
        synchronize(device)
        rates.append(len(batches) * batch_size / (time.perf_counter() - t0))
    got = decode_batch(batches[0], device)["image"].permute(0, 2, 3, 1).cpu().numpy().astype(np.int16)
    ref = np.stack([simplejpeg.decode_jpeg(b) for b in jpegs[:batch_size]]).astype(np.int16)
    diff = np.abs(got - ref)
    return {"images_per_s": statistics.median(rates), **summary(rates), "images": len(batches) * batch_size,
            "max_abs_diff": int(diff.max()), "mean_abs_diff": float(diff.mean()),
            "identical_fraction": float((diff == 0).mean())}


def _cpus() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
