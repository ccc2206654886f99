"""Labels of a dataset, read from the shards' meta.json alone (no image is decoded)."""

from __future__ import annotations

from pathlib import Path

import torch

from arl.data.format import DatasetError
from arl.data.scan import dataset_samples
from arl.data.values import label_problem
from arl.probe.affordance import label_of


def label_tensor(affordance, values: list) -> torch.Tensor:
    return torch.tensor(values, dtype=torch.long if affordance.kind == "binary" else torch.float32)


def labels_of_batch(affordances, metas: list[dict], keys: list[str], urls: list[str]) -> dict[str, torch.Tensor]:
    """Each affordance's labels of the frames, held to the rules of its kind
    (``arl.data.values.label_problem``): a bad one is a line naming file, sample and key."""
    out = {}
    for aff in affordances:
        values = []
        for meta, key, url in zip(metas, keys, urls):
            try:
                value = label_of(meta, aff.key)
            except (KeyError, TypeError):
                raise DatasetError(f"{url}: sample '{key}' has no label '{aff.key}' "
                                   f"(affordance '{aff.name}' needs it)") from None
            problem = label_problem(aff.kind, aff.key, value)
            if problem:
                raise DatasetError(f"{url}: sample '{key}': {problem} (affordance '{aff.name}' learns it)")
            values.append(value)
        out[aff.name] = label_tensor(aff, values)
    return out


def read_labels(folder: str | Path, affordances) -> dict[str, torch.Tensor]:
    """Every frame's label per affordance, in file order."""
    folder = Path(folder)
    metas, keys, where = [], [], []
    for shard, raw, meta in dataset_samples(folder):
        metas.append(meta)
        keys.append(raw["__key__"])
        where.append(str(folder / shard["name"]))
    return labels_of_batch(affordances, metas, keys, where)
