"""Frozen-encoder features, computed once per (encoder weights, dataset, inputs) and cached.

A linear probe trains for 20k iterations over a few tens of thousands of frames; with
the features cached it needs seconds, and every seed and every affordance reuses them.
The key holds what the features depend on: the encoder's weights, the inputs, the
dataset's manifest and every shard's size and modification time, so that a shard
changed or damaged after collection is read again (and its damage reported) rather than
hidden behind a clean cache. A cache that cannot be read or written is a miss, with a
warning: the features are computed as if there were none.
"""

from __future__ import annotations

import hashlib
import logging
import pickle
import time
import zipfile
from pathlib import Path

import torch
from tqdm import tqdm

from arl.atomic import save_torch
from arl.data.datamodule import ShardDataModule
from arl.data.format import read_manifest
from arl.nn.load import file_digest
from arl.probe.labels import labels_of_batch
from arl.probe.model import heads_input

log = logging.getLogger("arl.probe")
CACHE_VERSION = 2  # 2: the key holds the inputs and the shards' sizes and times


def cache_key(encoder_ckpt: str | Path, data: str | Path, inputs: str = "joint") -> str:
    data = Path(data)
    parts = [f"v{CACHE_VERSION}", file_digest(encoder_ckpt), inputs, file_digest(data / "manifest.json")]
    for shard in read_manifest(data)["shards"]:
        st = (data / shard["name"]).stat()
        parts.append(f"{shard['name']}:{st.st_size}:{st.st_mtime_ns}")
    return hashlib.sha256("|".join(parts).encode()).hexdigest()[:32]


@torch.no_grad()
def extract(encoder, data: str, affordances, batch_size: int = 256, num_workers: int = 0,
            device: str = "cpu", progress: bool = True, inputs: str = "joint") -> dict:
    """z (or the image features) of every central-camera frame of ``data`` (file order),
    with its labels and keys."""
    dm = ShardDataModule(str(data), batch_size=batch_size, num_workers=num_workers, shuffle_buffer=0)
    dm.setup()
    stream = dm.stream(str(data), shuffle=False, drop_last=False)
    encoder = encoder.to(device).eval()
    feats, keys, labels = [], [], {a.name: [] for a in affordances}
    t0, n = time.perf_counter(), 0
    loader = torch.utils.data.DataLoader(stream, batch_size=None, num_workers=num_workers)
    for batch in tqdm(loader, total=stream.epoch_batches(), desc=f"features {Path(data).name}",
                      disable=not progress, unit="batch"):
        z = heads_input(encoder, inputs, batch["image"].to(device), batch["speed"].to(device),
                        batch["command"].to(device))
        feats.append(z.float().cpu())
        keys += batch["key"]
        for name, t in labels_of_batch(affordances, batch["meta"], batch["key"], batch["url"]).items():
            labels[name].append(t)
        n += len(z)
    seconds = time.perf_counter() - t0
    log.info("features of %d frames of %s in %.1f s (%.0f images/s)", n, data, seconds, n / max(seconds, 1e-9))
    return {"z": torch.cat(feats), "keys": keys, "labels": {k: torch.cat(v) for k, v in labels.items()},
            "images_per_s": n / max(seconds, 1e-9)}


def _load(path: Path) -> dict | None:
    try:
        cached = torch.load(path, weights_only=True)
    except FileNotFoundError:
        return None
    except (OSError, EOFError, RuntimeError, pickle.UnpicklingError, zipfile.BadZipFile, ValueError) as exc:
        log.warning("feature cache %s cannot be read (%s): computing the features again", path, exc)
        return None
    if not isinstance(cached, dict) or not {"z", "keys", "labels"} <= cached.keys():
        log.warning("feature cache %s is not a feature cache: computing the features again", path)
        return None
    return cached


def cached_features(encoder, encoder_ckpt: str, data: str, affordances, cache_dir: str | None,
                    inputs: str = "joint", **kw) -> dict:
    """``extract`` through the cache; labels of affordances not in the cache are added."""
    if not cache_dir:
        return extract(encoder, data, affordances, inputs=inputs, **kw)
    path = Path(cache_dir).expanduser() / f"{cache_key(encoder_ckpt, data, inputs)}.pt"
    cached = _load(path)
    if cached is not None and all(a.name in cached["labels"] for a in affordances):
        log.info("features of %s from the cache %s", data, path)
        return cached
    result = extract(encoder, data, affordances, inputs=inputs, **kw)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        save_torch(result, path)
    except OSError as exc:
        log.warning("feature cache %s cannot be written (%s): the features are not cached", path, exc)
    return result
