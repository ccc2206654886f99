"""Writes the contract's dataset folder; never leaves a partial file under a final name.

Shards are plain tar files written with fixed metadata (mtime 0, uid 0, sorted members)
so that the same frames always give the same bytes: collection can then be checked for
determinism, and resumed runs compared with uninterrupted ones.
"""

from __future__ import annotations

import hashlib
import io
import json
import tarfile
from collections import Counter
from pathlib import Path
from typing import Iterable

import numpy as np
from PIL import Image

from arl.atomic import atomic_path, write_bytes

from arl.words import BINARY_AFFORDANCES, COMMANDS

from .format import ANGLE_BINS, FORMAT_NAME, FORMAT_VERSION, DatasetError, sample_key
from .values import is_index, write_problem


# a shard's manifest entry; ``bytes`` lets a loader that does not hash the shard see it
# changed (datasets written before it was recorded lack it)
SHARD_KEYS = ("name", "frames", "episodes", "sha256", "bytes")


def encode_jpeg(image: np.ndarray, quality: int = 90) -> bytes:
    buf = io.BytesIO()
    Image.fromarray(image).save(buf, format="JPEG", quality=quality)
    return buf.getvalue()


def _add(tar: tarfile.TarFile, name: str, data: bytes) -> None:
    info = tarfile.TarInfo(name)
    info.size = len(data)
    info.mtime = 0
    info.mode = 0o644
    tar.addfile(info, io.BytesIO(data))


def sha256_of(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


class LabelStats:
    """Running label statistics of the manifest (positives, angle histogram, commands)."""

    def __init__(self):
        self.positives = Counter({k: 0 for k in BINARY_AFFORDANCES})
        self.commands = Counter({c: 0 for c in COMMANDS})
        self.angle_counts = np.zeros(len(ANGLE_BINS) + 1, dtype=np.int64)

    def add(self, meta: dict) -> None:
        aff = meta["affordances"]
        for k in BINARY_AFFORDANCES:
            self.positives[k] += int(aff[k])
        self.commands[meta["command"]] += 1
        self.angle_counts[np.searchsorted(ANGLE_BINS, aff["relative_angle"], side="right")] += 1

    def merge(self, other: "LabelStats") -> None:
        self.positives.update(other.positives)
        self.commands.update(other.commands)
        self.angle_counts += other.angle_counts

    def to_json(self) -> dict:
        return {"positives": dict(self.positives), "commands": dict(self.commands),
                "relative_angle_hist": {"edges": ANGLE_BINS, "counts": self.angle_counts.tolist(),
                                        "note": "counts[0] < edges[0] <= counts[1] < edges[1] ..."}}


def _frame_name(meta: dict, key_prefix: str) -> str:
    if is_index(meta.get("episode")) and is_index(meta.get("frame")):
        return f"sample '{sample_key(meta['episode'], meta['frame'], key_prefix)}'"
    return f"frame {meta.get('frame', '?')!r} of episode {meta.get('episode', '?')!r}"


def write_shard(path: Path, episodes: Iterable[list[dict]], key_prefix: str = "",
                 shapes: dict[str, tuple] | None = None) -> dict:
    """Write one shard of whole episodes; returns its manifest entry.

    Each frame is ``{"images": {"central": HxWx3 uint8, ...}, "meta": {...}}`` (or
    ``"jpegs"`` with bytes already encoded); ``shapes`` (sensor -> (H, W, 3)) is what
    the images must be. The tar is written under a temporary name and renamed only once
    complete and synced. A frame whose meta.json breaks the rules the readers hold it to
    (``arl.data.values``, NaN included) is refused, naming it.
    """
    path = Path(path)
    stats = LabelStats()
    frames = n_episodes = 0
    with atomic_path(path, what="shard", error=DatasetError) as tmp:
        with tarfile.open(tmp, "w", format=tarfile.USTAR_FORMAT) as tar:
            for episode in episodes:
                n_episodes += 1
                for fr in episode:
                    meta = fr["meta"]
                    problem = write_problem(meta)
                    if problem:
                        raise DatasetError(f"{path}: {_frame_name(meta, key_prefix)}: {problem}")
                    key = sample_key(meta["episode"], meta["frame"], key_prefix)
                    jpegs = fr.get("jpegs") or {}
                    for cam, img in sorted(fr.get("images", {}).items()):
                        want = None if shapes is None else tuple(shapes.get(cam, ()))
                        if want is not None and img.shape != want:
                            raise DatasetError(f"{path}: {key}.{cam}.jpg has shape {img.shape}, not {want}")
                        jpegs = {**jpegs, cam: encode_jpeg(img)}
                    for cam, data in sorted(jpegs.items()):
                        _add(tar, f"{key}.{cam}.jpg", data)
                    _add(tar, f"{key}.meta.json", json.dumps(meta, sort_keys=True, allow_nan=False).encode())
                    stats.add(meta)
                    frames += 1
    return {"name": path.name, "frames": frames, "episodes": n_episodes, "sha256": sha256_of(path),
            "bytes": path.stat().st_size, "labels": stats.to_json()}


def write_manifest(folder: Path, shards: list[dict], *, fps: float, sensors: list[str],
                   config: dict, episodes: int, sensor_specs: dict | None = None) -> dict:
    """The manifest, written last: a folder without one is, by definition, unfinished.

    ``sensor_specs``: what each sensor was collected as (``SensorSpec`` or its JSON),
    which training reads (arl.data.sensors)."""
    stats = LabelStats()
    for shard in shards:
        lab = shard["labels"]
        part = LabelStats()
        part.positives.update(lab["positives"])
        part.commands.update(lab["commands"])
        part.angle_counts += np.asarray(lab["relative_angle_hist"]["counts"])
        stats.merge(part)
    frames = sum(s["frames"] for s in shards)
    manifest = {
        "format": FORMAT_NAME, "version": FORMAT_VERSION,
        "frames": frames, "episodes": episodes, "hours": frames / fps / 3600.0, "fps": fps,
        "sensors": sensors, "config": config,
        "sensor_specs": {name: spec if isinstance(spec, dict) else spec.to_json()
                         for name, spec in (sensor_specs or {}).items()},
        "shards": [{k: s[k] for k in SHARD_KEYS if k in s} for s in shards],
        "labels": stats.to_json(),
    }
    write_bytes(Path(folder) / "manifest.json", json.dumps(manifest, indent=1, sort_keys=True).encode(),
                error=DatasetError)
    return manifest
