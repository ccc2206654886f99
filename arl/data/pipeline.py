"""Streaming the contract's shards: decode, pair within episodes, expand cameras, batch.

Shards are given to (rank, worker) slots once, balanced by their sample counts from the
manifest, so every sample is read by exactly one slot per epoch and every rank knows in
advance how many batches it will produce (DDP needs all ranks to step equally often).
"""

from __future__ import annotations

import math
import random
import warnings
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

import numpy as np
import orjson
import simplejpeg
import torch
import webdataset as wds

from . import jpeg, tar
from .format import COMMANDS, IMAGE_SIZE, DatasetError, missing_meta_keys

CAMERA_YAW_DEG = {"central": 0.0, "left": -30.0, "right": 30.0}
_COMMAND_INDEX = {c: i for i, c in enumerate(COMMANDS)}


def steer_correction(speed_ms: float, yaw_deg: float = 30.0) -> float:
    """Steering added for a lateral camera (the original's rule, capped at 0.3)."""
    kmh = speed_ms * 3.6
    return min(0.3, 6.0 * math.atan(math.radians(yaw_deg) * 6.0 / (kmh + 0.05)) / math.pi)


def assign_shards(counts: list[int], slots: int) -> list[list[int]]:
    """Longest-first greedy: shard indices per slot, with nearly equal sample totals."""
    loads = [0] * slots
    out: list[list[int]] = [[] for _ in range(slots)]
    for i in sorted(range(len(counts)), key=lambda i: (-counts[i], i)):
        s = min(range(slots), key=lambda s: (loads[s], s))
        out[s].append(i)
        loads[s] += counts[i]
    return [sorted(x) for x in out]


@dataclass
class StreamSpec:
    """What one training stream yields: frames or (t, t+k) pairs, from which cameras."""

    pairs: bool = False
    offset: int = 5
    cameras: tuple[str, ...] = ("central",)
    shuffle_buffer: int = 1000
    on_error: str = "raise"  # or "skip": bad samples are counted and left out
    decode: str = "workers"  # or "device": images stay JPEG bytes (arl.data.jpeg)

    def samples_in(self, shard: dict) -> int:
        frames = shard["frames"]
        if self.pairs:
            frames = max(0, frames - self.offset * shard["episodes"])
        return frames * len(self.cameras)


class ErrorCounter:
    def __init__(self, mode: str):
        if mode not in ("raise", "skip"):
            raise DatasetError(f"data.on_error must be 'raise' or 'skip', not '{mode}'")
        self.mode = mode
        self.skipped = 0

    def __call__(self, message: str) -> None:
        if self.mode == "raise":
            raise DatasetError(message)
        self.skipped += 1
        warnings.warn(f"skipped: {message}", stacklevel=2)


def read_samples(url: str, errors: ErrorCounter) -> Iterator[dict]:
    """Raw samples of one shard in file order; a broken tar is named, not traced.

    With ``on_error=skip`` the samples before the damage are kept and the rest of the
    shard is counted as one skip.
    """
    try:
        yield from tar.samples(url)
    except (tar.TarFormatError, OSError, UnicodeDecodeError, ValueError) as exc:
        errors(f"{url}: corrupt or truncated tar ({exc})")


def decode_frame(raw: dict, cameras: tuple[str, ...], errors: ErrorCounter, keep_jpeg: bool = False) -> dict | None:
    """A decoded frame: uint8 HWC images per camera (with ``keep_jpeg``, their checked
    JPEG bytes) plus the meta fields training needs."""
    where = f"{raw.get('__url__', '?')}: sample '{raw.get('__key__', '?')}'"
    if "meta.json" not in raw:
        errors(f"{where} has no 'meta.json'")
        return None
    try:
        meta = orjson.loads(raw["meta.json"])
    except orjson.JSONDecodeError as exc:
        errors(f"{where}: 'meta.json' is not valid JSON ({exc})")
        return None
    missing = missing_meta_keys(meta)
    if missing:
        errors(f"{where}: 'meta.json' lacks key '{missing[0]}'")
        return None
    images = {}
    for cam in cameras:
        member = f"{cam}.jpg"
        if member not in raw:
            errors(f"{where} has no '{member}' (data.cameras asks for it)")
            return None
        try:
            if keep_jpeg:
                img, shape = bytes(raw[member]), jpeg.header_shape(raw[member])
            else:
                img = simplejpeg.decode_jpeg(raw[member])
                shape = img.shape
        except ValueError as exc:
            errors(f"{where}: '{member}' is not a readable JPEG ({exc})")
            return None
        if shape != (*IMAGE_SIZE, 3):
            errors(f"{where}: '{member}' is {shape[:2]} pixels, not {IMAGE_SIZE}")
            return None
        images[cam] = img
    if meta["command"] not in _COMMAND_INDEX:
        errors(f"{where}: command '{meta['command']}' is not one of {', '.join(COMMANDS)}")
        return None
    a = meta["action"]
    return {"key": raw["__key__"], "url": raw.get("__url__"), "episode": meta["episode"],
            "frame": meta["frame"], "images": images, "speed": float(meta["speed"]),
            "command": _COMMAND_INDEX[meta["command"]],
            "action": (float(a["steer"]), float(a["throttle"]), float(a["brake"])),
            "affordances": meta["affordances"], "meta": meta}


def pair_frames(frames: Iterator[dict], offset: int) -> Iterator[tuple[dict, dict]]:
    """(t, t+k) pairs; a pair never crosses an episode nor a gap in frame numbers."""
    window: deque[dict] = deque()
    episode = None
    for fr in frames:
        ep = (fr["url"], fr["episode"])
        if ep != episode:
            window.clear()
            episode = ep
        window.append(fr)
        while window and window[0]["frame"] < fr["frame"] - offset:
            window.popleft()
        if window[0]["frame"] == fr["frame"] - offset:
            yield window[0], fr


def view(fr: dict, cam: str) -> dict:
    """The frame as seen from ``cam``: its angles and steering as docs/conventions.md
    says a lateral view's are (shifted by the camera's yaw; the original's steering
    correction back towards the route)."""
    steer, throttle, brake = fr["action"]
    yaw = CAMERA_YAW_DEG[cam]
    psi = float(fr["affordances"]["relative_angle"])
    meta = fr["meta"]
    if yaw:
        shift = math.radians(yaw)
        steer = max(-1.0, min(1.0, steer - math.copysign(steer_correction(fr["speed"], abs(yaw)), yaw)))
        psi -= shift
        meta = {**meta, "affordances": {**fr["affordances"], "relative_angle": psi}}
        lane_angle = meta["labels"].get("lane_angle")
        if lane_angle is not None:
            meta["labels"] = {**meta["labels"], "lane_angle": lane_angle - shift}
    return {"key": fr["key"], "url": fr["url"], "image": fr["images"][cam], "speed": fr["speed"],
            "command": fr["command"], "action": (steer, throttle, brake), "relative_angle": psi, "meta": meta}


class ShardStream(torch.utils.data.IterableDataset):
    """One epoch over this rank's shards; each loader worker reads its own subset."""

    def __init__(self, urls: list[str], counts: list[int], spec: StreamSpec, *, batch_size: int,
                 rank: int = 0, world_size: int = 1, num_workers: int = 0, seed: int = 0,
                 shuffle: bool = True, drop_last: bool = True):
        self.urls, self.spec, self.seed, self.shuffle = urls, spec, seed, shuffle
        self.drop_last = drop_last
        self.batch_size = batch_size
        self.rank, self.world_size, self.num_workers = rank, world_size, max(1, num_workers)
        self.slots = assign_shards(counts, world_size * self.num_workers)
        self.counts = counts
        self.epoch = 0
        self.errors = ErrorCounter(spec.on_error)

    def slot_shards(self, rank: int, worker: int) -> list[int]:
        return self.slots[rank * self.num_workers + worker]

    def batches_of(self, rank: int) -> list[int]:
        """Batches each worker of ``rank`` yields (a last partial one only without drop_last)."""
        per_worker = [sum(self.counts[i] for i in self.slot_shards(rank, w)) for w in range(self.num_workers)]
        if self.drop_last:
            return [n // self.batch_size for n in per_worker]
        return [-(-n // self.batch_size) for n in per_worker]

    def epoch_batches(self) -> int:
        """Batches per epoch on every rank: the least any rank can make."""
        return min(sum(self.batches_of(r)) for r in range(self.world_size))

    def __iter__(self):
        info = torch.utils.data.get_worker_info()
        worker = info.id if info is not None else 0
        shards = list(self.slot_shards(self.rank, worker))
        rng = random.Random(hash((self.seed, self.epoch, self.rank, worker)))
        if self.shuffle:
            rng.shuffle(shards)
        stages = [lambda: self._items(shards)]
        if self.shuffle and self.spec.shuffle_buffer > 1:
            buf = self.spec.shuffle_buffer
            stages.append(wds.shuffle(buf, initial=buf, rng=rng))
        stages.append(wds.batched(self.batch_size, collation_fn=collate, partial=not self.drop_last))
        return iter(wds.DataPipeline(*stages))

    def _items(self, shards: list[int]):
        cams, keep_jpeg = self.spec.cameras, self.spec.decode == "device"
        for i in shards:
            raw = read_samples(self.urls[i], self.errors)
            frames = (f for f in (decode_frame(r, cams, self.errors, keep_jpeg) for r in raw) if f is not None)
            if self.spec.pairs:
                for a, b in pair_frames(frames, self.spec.offset):
                    for cam in cams:
                        yield view(a, cam), view(b, cam)
            else:
                for fr in frames:
                    for cam in cams:
                        yield view(fr, cam)


def collate_views(views: list[dict]) -> dict[str, torch.Tensor]:
    """Images stay uint8; HWC stacked and viewed as NCHW is already channels-last.
    JPEG bytes (``decode=device``) are packed for arl.data.jpeg.decode_batch."""
    if isinstance(views[0]["image"], bytes):
        pixels = jpeg.pack([v["image"] for v in views])
    else:
        pixels = {"image": torch.from_numpy(np.stack([v["image"] for v in views])).permute(0, 3, 1, 2)}
    return {**pixels, "key": [v["key"] for v in views], "meta": [v["meta"] for v in views],
            "url": [v["url"] for v in views],
            "speed": torch.tensor([v["speed"] for v in views], dtype=torch.float32),
            "command": torch.tensor([v["command"] for v in views], dtype=torch.long),
            "action": torch.tensor([v["action"] for v in views], dtype=torch.float32),
            "relative_angle": torch.tensor([v["relative_angle"] for v in views], dtype=torch.float32)}


def collate(batch: list) -> dict:
    """Frames -> one dict of tensors; pairs -> {'t': ..., 'tk': ...} (images stay uint8)."""
    if isinstance(batch[0], tuple):
        t = collate_views([a for a, _ in batch])
        return {"t": t, "tk": collate_views([b for _, b in batch]), "key": t["key"]}
    return collate_views(batch)


def shard_urls(folder: Path, manifest: dict) -> tuple[list[str], list[dict]]:
    shards = manifest["shards"]
    return [str(Path(folder) / s["name"]) for s in shards], shards
