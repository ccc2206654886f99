"""Streaming the contract's shards: decode, pair within episodes, expand cameras, batch.

Each (rank, worker) slot reads its parts of the shards (``arl.data.parts``: fixed for
the run, balanced by their sample counts from the manifest), so every sample is read by
exactly one slot per epoch and every rank knows in advance how many batches it will
produce (DDP needs all ranks to step equally often). A slot opens its shards a round at
a time and draws the frames of all their episodes in one seeded random order, so that a
batch mixes episodes instead of being a stretch of one or two of them (``ShardStream``).
"""

from __future__ import annotations

import collections
import itertools
import math
import random
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator

import numpy as np
import orjson
import simplejpeg
import torch
import webdataset as wds

from arl.sim.sensor import sensor_spec
from arl.words import COMMANDS, ON_ERROR

from . import jpeg, tar
from .format import DatasetError, shard_error, shard_mismatch, shard_path
from .parts import Part, plan
from .values import read_meta

_COMMAND_INDEX = {c: i for i, c in enumerate(COMMANDS)}
# shards a loader worker holds open at once: memory-mapped, so they cost the index of
# their samples (a few hundred bytes a frame) and address space, not their size in memory
OPEN_SHARDS = 64


def steer_correction(speed_ms: float, yaw_deg: float = 30.0) -> float:
    """Steering added for a lateral camera (the original's rule, capped at 0.3)."""
    kmh = speed_ms * 3.6
    return min(0.3, 6.0 * math.atan(math.radians(yaw_deg) * 6.0 / (kmh + 0.05)) / math.pi)


@dataclass
class StreamSpec:
    """What one training stream yields: frames or (t, t+k) pairs, from which cameras.

    ``sensors``: their specs as the dataset was collected (arl.data.sensors.stream_sensors);
    left empty, the installed plugins' at their default parameters."""

    pairs: bool = False
    offset: int = 5
    cameras: tuple[str, ...] = ("central",)
    shuffle_buffer: int = 1000
    on_error: str = "raise"  # or "skip": bad samples are counted and left out
    decode: str = "workers"  # or "device": images stay JPEG bytes (arl.data.jpeg)
    sensors: dict = field(default_factory=dict)

    def __post_init__(self):
        if not self.sensors:
            self.sensors = {cam: sensor_spec(cam) for cam in self.cameras}


class ErrorCounter:
    def __init__(self, mode: str):
        if mode not in ON_ERROR:
            raise DatasetError(f"data.on_error must be 'raise' or 'skip', not '{mode}'")
        self.mode = mode
        self.skipped = 0

    def __call__(self, message: str) -> None:
        if self.mode == "raise":
            raise DatasetError(message)
        self.skipped += 1
        warnings.warn(f"skipped: {message}", stacklevel=2)


def decode_frame(raw: dict, sensors: dict, errors, keep_jpeg: bool = False) -> dict | None:
    """A decoded frame: uint8 HWC images per camera (with ``keep_jpeg``, their checked
    JPEG bytes; ``sensors``: name -> its SensorSpec, whose shape each image must have)
    plus the meta fields training needs; None (and a call of ``errors``) for a sample
    that breaks the contract's keys or values."""
    where = f"{raw.get('__url__', '?')}: sample '{raw.get('__key__', '?')}'"
    if "meta.json" not in raw:
        errors(f"{where} has no 'meta.json'")
        return None
    try:
        meta = read_meta(raw["meta.json"], where)
    except DatasetError as exc:
        errors(str(exc))
        return None
    images = {}
    for cam, spec in sensors.items():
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
        if shape != spec.shape:
            errors(f"{where}: '{member}' has shape {shape}, not the {spec.shape} of sensor '{cam}'")
            return None
        images[cam] = img
    a = meta["action"]
    return {"key": raw["__key__"], "url": raw.get("__url__"), "episode": meta["episode"],
            "frame": meta["frame"], "images": images, "speed": float(meta["speed"]),
            "command": _COMMAND_INDEX[meta["command"]],
            "action": (float(a["steer"]), float(a["throttle"]), float(a["brake"])),
            "affordances": meta["affordances"], "meta": meta}


def view(fr: dict, cam: str, yaw: float | None) -> dict:
    """The frame as seen from ``cam``, turned ``yaw`` degrees from the heading (its
    sensor's ``yaw_deg``; None for a sensor that keeps the car's action and angles): its
    angles and steering as docs/conventions.md says a lateral view's are (shifted by the
    camera's yaw; the original's steering correction back towards the route)."""
    steer, throttle, brake = fr["action"]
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
    return {"key": fr["key"], "url": fr["url"], "camera": cam, "image": fr["images"][cam], "speed": fr["speed"],
            "command": fr["command"], "action": (steer, throttle, brake), "relative_angle": psi, "meta": meta}


class ShardStream(torch.utils.data.IterableDataset):
    """One epoch over this rank's share of the shards; each loader worker reads its slot's parts.

    A worker opens its shards ``OPEN_SHARDS`` at a time (a round: with fewer shards, all
    of them), indexes them (``arl.data.tar.Index``) and draws from all their episodes at
    once, in one random order weighted by what each has left, before the shuffle buffer
    mixes further: frames one by one in random order, pairs along their chains (see
    ``arl.data.parts``), a chain read from as many places as the shard has episodes, so
    that every episode is under way at the same time. A pair never crosses an episode or
    a gap in frame numbers. Orders are seeded by (seed, epoch, rank, worker).

    The measure of mixing is the mean number of distinct episodes in a batch over an
    epoch, each worker's batches counted as the DataLoader makes them
    (``arl.bench.loader.episodes_per_batch``; tests/data/test_mixing.py): a batch of 64
    from a 60-episode set (two episodes a shard, as arl-collect writes them) draws from
    about 39 episodes with one or two workers, frames or pairs (a uniform draw of 64 from
    60 gives 39.6); reading whole shards one after the other into the 1,000-view buffer,
    it drew from about 6 (episodes of 250 frames, three cameras: the mini presets).
    """

    def __init__(self, urls: list[str], shards: list[dict], spec: StreamSpec, *, batch_size: int,
                 rank: int = 0, world_size: int = 1, num_workers: int = 0, seed: int = 0,
                 shuffle: bool = True, drop_last: bool = True):
        self.urls, self.shards, self.spec, self.seed, self.shuffle = urls, shards, spec, seed, shuffle
        self.drop_last = drop_last
        self.batch_size = batch_size
        self.rank, self.world_size, self.num_workers = rank, world_size, max(1, num_workers)
        self.parts, frames = plan(shards, world_size * self.num_workers, spec.pairs, spec.offset, shuffle)
        self.loads = [n * len(spec.cameras) for n in frames]  # samples (views or view pairs) per slot
        self.epoch = 0
        self.errors = ErrorCounter(spec.on_error)
        self._skimming = False  # frames read for a resumed epoch's skipped batches keep their JPEG bytes

    def slot_parts(self, rank: int, worker: int) -> list[Part]:
        return self.parts[rank * self.num_workers + worker]

    def batches_of(self, rank: int) -> list[int]:
        """Batches each worker of ``rank`` yields (a last partial one only without drop_last)."""
        per_worker = self.loads[rank * self.num_workers:(rank + 1) * self.num_workers]
        if self.drop_last:
            return [n // self.batch_size for n in per_worker]
        return [-(-n // self.batch_size) for n in per_worker]

    def epoch_batches(self) -> int:
        """Batches per epoch on every rank: the least any rank can make."""
        return min(sum(self.batches_of(r)) for r in range(self.world_size))

    def __iter__(self):
        info = torch.utils.data.get_worker_info()
        return self.worker_batches(info.id if info is not None else 0)

    def worker_batches(self, worker: int, skip: int = 0) -> Iterator[dict]:
        """The batches that loader worker ``worker`` of this rank makes in this epoch,
        after its first ``skip`` (a resumed epoch). The draws and the shuffle buffer's
        picks depend on counts alone, never on what a sample holds, so the skipped ones
        are drawn as before, their frames read without decoding their JPEGs."""
        rng = random.Random(hash((self.seed, self.epoch, self.rank, worker)))
        stages = [lambda: self.worker_items(worker, np.random.default_rng(rng.getrandbits(64)))]
        if self.shuffle and self.spec.shuffle_buffer > 1:
            buf = self.spec.shuffle_buffer
            stages.append(wds.shuffle(buf, initial=buf, rng=rng))
        self._skimming = bool(skip) and self.spec.decode == "workers"
        if skip:
            stages.append(lambda items: self._after(items, skip * self.batch_size))
        stages.append(wds.batched(self.batch_size, collation_fn=collate, partial=not self.drop_last))
        return iter(wds.DataPipeline(*stages))

    def _after(self, items: Iterator, n: int) -> Iterator:
        """The items after the first ``n``, decoded where they were read undecoded (the
        shuffle buffer still holds some once skimming stops)."""
        collections.deque(itertools.islice(items, n), maxlen=0)
        self._skimming = False
        for item in items:
            views = [self._decoded(v) for v in (item if isinstance(item, tuple) else (item,))]
            if all(v is not None for v in views):
                yield tuple(views) if isinstance(item, tuple) else views[0]

    def _decoded(self, v: dict) -> dict | None:
        if self.spec.decode != "workers" or not isinstance(v["image"], bytes):
            return v
        try:
            return {**v, "image": simplejpeg.decode_jpeg(v["image"])}
        except ValueError as exc:
            self.errors(f"{v['url']}: sample '{v['key']}': '{v['camera']}.jpg' is not a readable JPEG ({exc})")
            return None

    def worker_items(self, worker: int, rng: np.random.Generator) -> Iterator:
        """Views (or view pairs) of the worker's parts, drawn round by round."""
        parts = self.slot_parts(self.rank, worker)
        if self.shuffle:
            parts = [parts[i] for i in rng.permutation(len(parts))]
        for first in range(0, len(parts), OPEN_SHARDS):
            cursors = [c for part in parts[first:first + OPEN_SHARDS] for c in self._cursors(part, rng)]
            draws = np.repeat(np.arange(len(cursors)), [steps for steps, _ in cursors])
            if self.shuffle:
                rng.shuffle(draws)
            steps = [step for _, step in cursors]
            for c in draws.tolist():
                yield from next(steps[c])

    def _open(self, part: Part) -> tar.Index | None:
        """The part's shard indexed, held to its manifest entry: indexing steps over
        every header, so its frame count (and size) come free, and a shard cut at a
        member boundary or swapped for another is refused rather than read as whole."""
        url, spec = self.urls[part.shard], self.spec
        try:
            data = tar.open_shard(url)
            index = tar.Index(url, data, lambda i: part.holds(i, spec.pairs, spec.offset))
        except (OSError, ValueError) as exc:
            self.errors(str(shard_error(url, exc)))
            return None
        if index.error is not None:  # with on_error=skip, the samples before the damage are kept
            self.errors(str(shard_error(url, index.error)))
            return index
        problem = shard_mismatch(self.shards[part.shard], frames=len(index), size=len(data))
        if problem:  # with on_error=skip, the whole shard is left out: which samples are its own is unknown
            self.errors(f"{url}: {problem}")
            return None
        return index

    def _cursors(self, part: Part, rng: np.random.Generator) -> list[tuple[int, Iterator]]:
        """(steps, step iterator) of each place the part is read from: one step decodes
        one frame and gives the samples it completes."""
        index = self._open(part)
        if index is None:
            return []
        if not self.spec.pairs:
            frames = np.arange(part.index, len(index), part.of)
            if self.shuffle:
                rng.shuffle(frames)
            return [(len(frames), self._frame_steps(index, frames.tolist()))]
        k, n, cursors = self.spec.offset, len(index), []
        starts = max(1, int(self.shards[part.shard]["episodes"])) if self.shuffle else 1
        for r in part.chains(k):
            chain = list(range(r, n, k))
            # one piece per episode: cut where they would begin if they were of equal length
            cuts = sorted({max(0, -(-(n * e // starts - r) // k)) for e in range(starts)} | {len(chain)})
            cursors += [(b - a, self._pair_steps(index, chain[a:b], chain[b] + 1 if b < len(chain) else n))
                        for a, b in zip(cuts, cuts[1:]) if a < b]
        return cursors

    def _frame(self, index: tar.Index, i: int, errors=None) -> dict | None:
        errors = errors or self.errors
        try:
            raw = index.sample(i)
        except tar.TarFormatError as exc:
            errors(str(shard_error(index.url, exc)))
            return None
        return decode_frame(raw, self.spec.sensors, errors, self.spec.decode == "device" or self._skimming)

    def _frame_steps(self, index: tar.Index, frames: list[int]) -> Iterator[list]:
        for i in frames:
            fr = self._frame(index, i)
            yield [] if fr is None else [view(fr, cam, spec.yaw_deg) for cam, spec in self.spec.sensors.items()]

    def _pair_steps(self, index: tar.Index, chain: list[int], stop: int) -> Iterator[list]:
        """Pairs along a piece of a chain (which ends before sample ``stop``). Where the
        next frame of the chain is not the partner (frames missing in between, or the
        piece ends), the partner is looked for among the samples that follow."""
        prev = prev_i = None
        for n, i in enumerate(chain):
            fr = self._frame(index, i)
            out = []
            if prev is not None:
                out = self._pairs(prev, fr) or self._pairs_after(index, prev, prev_i, i)
            if n == len(chain) - 1 and fr is not None:
                out += self._pairs_after(index, fr, i, stop)
            yield out
            prev, prev_i = fr, i

    def _pairs_after(self, index: tar.Index, fr: dict, i: int, stop: int) -> list:
        """``fr``'s pairs with its partner among samples i+1 .. stop-1, found from their
        meta.json and decoded only if there (its own chain reports a bad one)."""
        want = fr["frame"] + self.spec.offset
        for j in range(i + 1, stop):
            try:
                meta = orjson.loads(index.meta(j))
                if meta["episode"] != fr["episode"] or meta["frame"] > want:
                    return []
            except (KeyError, TypeError, tar.TarFormatError, orjson.JSONDecodeError):
                return []
            if meta["frame"] == want:
                return self._pairs(fr, self._frame(index, j, errors=_ignore))
        return []

    def _pairs(self, a: dict | None, b: dict | None) -> list:
        if a is None or b is None or a["episode"] != b["episode"] or b["frame"] - a["frame"] != self.spec.offset:
            return []
        return [(view(a, cam, spec.yaw_deg), view(b, cam, spec.yaw_deg)) for cam, spec in self.spec.sensors.items()]


def _ignore(message: str) -> None:
    pass


def collate_views(views: list[dict]) -> dict[str, torch.Tensor]:
    """Images stay uint8; HWC stacked and viewed as NCHW is already channels-last.
    JPEG bytes (``decode=device``) are packed for arl.data.jpeg.decode_batch."""
    if isinstance(views[0]["image"], bytes):
        pixels = jpeg.pack([v["image"] for v in views])
    else:
        pixels = {"image": torch.from_numpy(np.stack([v["image"] for v in views])).permute(0, 3, 1, 2)}
    return {**pixels, "key": [v["key"] for v in views], "meta": [v["meta"] for v in views],
            "url": [v["url"] for v in views], "camera": [v["camera"] for v in views],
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
    """The shards' paths and manifest entries, in manifest order."""
    shards = manifest["shards"]
    return [str(shard_path(folder, s["name"])) for s in shards], shards
