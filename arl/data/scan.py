"""Streaming a dataset folder's samples for the data tools, with errors that name the file.

The tools read meta.json of every sample but decode no image unless they must, so that
statistics over hours of driving take seconds. Every failure is a DatasetError whose
message starts with the shard's path, which ``arl data check`` reports and the other
tools stop on.
"""

from __future__ import annotations

from pathlib import Path
from typing import Iterator

import orjson

from arl.progress import bar

from . import tar
from .format import DatasetError, missing_meta_keys, read_manifest, sample_key


def shard_samples(path: Path) -> Iterator[dict]:
    """Raw samples of one shard (member payloads by extension); a broken tar is named."""
    try:
        yield from tar.samples(str(path))
    except (tar.TarFormatError, OSError, UnicodeDecodeError) as exc:
        raise DatasetError(f"{path}: corrupt or truncated tar ({exc})") from None


def sample_meta(raw: dict, path: Path) -> dict:
    """The sample's meta.json, checked for the contract's keys."""
    where = f"{path}: sample '{raw['__key__']}'"
    if "meta.json" not in raw:
        raise DatasetError(f"{where} has no meta.json")
    try:
        meta = orjson.loads(raw["meta.json"])
    except orjson.JSONDecodeError as exc:
        raise DatasetError(f"{where}: meta.json is not valid JSON ({exc})") from None
    if not isinstance(meta, dict):
        raise DatasetError(f"{where}: meta.json is not a JSON object")
    missing = missing_meta_keys(meta)
    if missing:
        raise DatasetError(f"{where}: meta.json lacks key '{missing[0]}'")
    return meta


def dataset_samples(folder: Path, manifest: dict | None = None, progress: bool | None = False,
                    desc: str | None = None) -> Iterator[tuple[dict, dict, dict]]:
    """(manifest shard entry, raw sample, meta) over the whole dataset, in manifest order;
    ``progress``: a bar over its frames (``arl.progress.bar``'s ``enabled``)."""
    folder = Path(folder)
    manifest = manifest or read_manifest(folder)
    with bar(total=manifest.get("frames"), desc=desc or folder.name, unit="frame", enabled=progress) as frames:
        for shard in manifest["shards"]:
            path = folder / shard["name"]
            for raw in shard_samples(path):
                yield shard, raw, sample_meta(raw, path)
                frames.update()


def key_prefix(key: str, meta: dict) -> str:
    """What precedes the episode/frame part of a key (write_shard's ``key_prefix``)."""
    tail = sample_key(meta["episode"], meta["frame"])
    return key[:-len(tail)] if key.endswith(tail) else ""


def new_output_folder(out: str | Path, *inputs: str | Path) -> Path:
    """``out``, created; refused when it holds anything or is one of the inputs."""
    out = Path(out)
    for src in inputs:
        if Path(src).resolve() == out.resolve():
            raise DatasetError(f"{out}: the output folder is an input; choose a new folder")
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise DatasetError(f"{out}: output folder exists and is not empty")
    out.mkdir(parents=True, exist_ok=True)
    return out
