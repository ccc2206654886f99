"""Labels of a dataset, read from the shards' meta.json alone (no image is decoded)."""

from __future__ import annotations

from pathlib import Path

import orjson
import torch

from arl.data import tar
from arl.data.format import DatasetError, read_manifest
from arl.data.pipeline import shard_urls
from arl.probe.affordance import label_of


def label_tensor(affordance, values: list) -> torch.Tensor:
    return torch.tensor(values, dtype=torch.long if affordance.kind == "binary" else torch.float32)


def labels_of_batch(affordances, metas: list[dict], keys: list[str], urls: list[str]) -> dict[str, torch.Tensor]:
    out = {}
    for aff in affordances:
        values = []
        for meta, key, url in zip(metas, keys, urls):
            try:
                values.append(label_of(meta, aff.key))
            except (KeyError, TypeError):
                raise DatasetError(f"{url}: sample '{key}' has no label '{aff.key}' "
                                   f"(affordance '{aff.name}' needs it)") from None
        out[aff.name] = label_tensor(aff, values)
    return out


def read_labels(folder: str | Path, affordances) -> dict[str, torch.Tensor]:
    """Every frame's label per affordance, in file order."""
    urls, _ = shard_urls(Path(folder), read_manifest(folder))
    metas, keys, where = [], [], []
    for url in urls:
        for sample in tar.samples(url):
            metas.append(orjson.loads(sample["meta.json"]))
            keys.append(sample["__key__"])
            where.append(url)
    return labels_of_batch(affordances, metas, keys, where)
