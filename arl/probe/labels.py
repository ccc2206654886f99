"""Labels of a dataset, read from the shards' meta.json alone (no image is decoded)."""

from __future__ import annotations

from pathlib import Path

import orjson
import torch

from arl.data import tar
from arl.data.format import DatasetError, read_manifest
from arl.data.pipeline import shard_urls
from arl.registry import registry


def label_tensor(affordance, values: list) -> torch.Tensor:
    return torch.tensor(values, dtype=affordance.dtype)


def _origin(affordance) -> str:
    reg = registry("affordances")
    return reg.origin(affordance.name) if affordance.name in reg else f"affordance '{affordance.name}'"


def labels_of_batch(affordances, metas: list[dict], keys: list[str], urls: list[str]) -> dict[str, torch.Tensor]:
    """Each affordance's labels (its ``label(meta)`` hook) as one tensor of its dtype; a
    label that is missing, null or unusable is one line naming the sample, the
    affordance and its distribution."""
    out = {}
    for aff in affordances:
        values = []
        for meta, key, url in zip(metas, keys, urls):
            try:
                value = aff.label(meta)
            except (KeyError, TypeError, IndexError):
                raise DatasetError(f"{url}: sample '{key}' has no label '{aff.key}', which {_origin(aff)} "
                                   f"reads") from None
            except ValueError as exc:
                raise DatasetError(f"{url}: sample '{key}': label '{aff.key}' of {_origin(aff)}: {exc}") from None
            if value is None:
                raise DatasetError(f"{url}: sample '{key}': label '{aff.key}' is null, and {_origin(aff)} has no "
                                   f"value for it (its label() hook may map null to one)")
            values.append(value)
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
