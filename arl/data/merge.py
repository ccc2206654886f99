"""``arl data merge``: one dataset folder over the parts that a multirun collected.

The shards are hard-linked into the new folder (copied where a link is impossible, or
with ``copy=True``) under the name ``partNNN-<shard>``, and a new manifest lists them:
the result is an ordinary self-contained folder that every tool reads, moves and checks
like any other, while linking costs no space. Shards are never modified in place by any
arl writer (they are replaced by rename), so a link cannot alter the part it came from.
Parts must agree on format version, fps and sensors, and no sample key or episode
number may occur in two parts (the contract's keys and episodes are dataset-wide).
"""

from __future__ import annotations

import os
from pathlib import Path

from arl.atomic import copy_file

from .format import DatasetError, read_manifest
from .scan import dataset_samples, new_output_folder
from .writer import LabelStats, write_manifest

_MUST_AGREE = ("version", "fps", "sensors", "sensor_specs")


def find_parts(paths: list[str | Path]) -> list[Path]:
    """The part folders: the paths themselves, or the dataset subfolders of a single path."""
    paths = [Path(p) for p in paths]
    if len(paths) == 1 and not (paths[0] / "manifest.json").exists() and paths[0].is_dir():
        subs = sorted(p.parent for p in paths[0].glob("*/manifest.json"))
        if not subs:
            raise DatasetError(f"{paths[0]}: no manifest.json here nor in any subfolder")
        return subs
    seen: dict[Path, Path] = {}
    for path in paths:  # the same part twice would pass the key and episode checks, its frames twice
        first = seen.setdefault(path.resolve(), path)
        if first is not path:
            raise DatasetError(f"{path}: the same folder as {first}, given twice")
    return paths


def _scan_part(part: Path, manifest: dict, keys: dict, episode_part: dict, progress: bool | None) -> list[dict]:
    """Per-shard label statistics of one part, refusing keys or episodes seen in another."""
    shards = {s["name"]: {**s, "labels": LabelStats()} for s in manifest["shards"]}
    for entry, raw, meta in dataset_samples(part, manifest, progress, f"read {part.name}"):
        where = part / entry["name"]
        other = keys.setdefault(raw["__key__"], where)
        if other != where:
            raise DatasetError(f"{where}: sample key '{raw['__key__']}' is also in {other}")
        other = episode_part.setdefault(meta["episode"], part)
        if other != part:
            raise DatasetError(f"{where}: episode {meta['episode']} is also in part {other} "
                               "(collect parts with distinct episode numbers)")
        shards[entry["name"]]["labels"].add(meta)
    for s in shards.values():  # dataset_samples held each shard to its sha256
        s["labels"] = s["labels"].to_json()
    return list(shards.values())


def _place(src: Path, dst: Path, copy: bool) -> None:
    if not copy:
        try:
            os.link(src, dst)
            return
        except OSError:
            pass  # another file system, or links not supported: copy instead
    copy_file(src, dst, error=DatasetError)


def merge_datasets(parts: list[str | Path], out: str | Path, copy: bool = False,
                   progress: bool | None = False) -> dict:
    """Write the merged folder; returns its manifest."""
    parts = find_parts(parts)
    manifests = [read_manifest(p) for p in parts]
    first = manifests[0]
    for part, m in zip(parts[1:], manifests[1:]):
        for key in _MUST_AGREE:
            if m.get(key) != first.get(key):
                raise DatasetError(f"{part / 'manifest.json'}: {key} {m.get(key)!r} differs from "
                                   f"{first.get(key)!r} in {parts[0] / 'manifest.json'}")
    keys: dict = {}
    episode_part: dict = {}
    scanned = [_scan_part(p, m, keys, episode_part, progress) for p, m in zip(parts, manifests)]
    out = new_output_folder(out, *parts)
    shards = []
    for i, (part, part_shards) in enumerate(zip(parts, scanned)):
        for s in part_shards:
            name = f"part{i:03d}-{s['name']}"
            _place(part / s["name"], out / name, copy)
            shards.append({**s, "name": name})
    config = {"merged_from": [{"path": str(p.resolve()), "config": m.get("config", {})}
                              for p, m in zip(parts, manifests)]}
    return write_manifest(out, shards, fps=first.get("fps", 20.0), sensors=first.get("sensors", ["central"]),
                          sensor_specs=first.get("sensor_specs"), config=config, episodes=len(episode_part))
