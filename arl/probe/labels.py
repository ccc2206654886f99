"""Labels of a dataset, read from the shards' meta.json alone (no image is decoded)."""

from __future__ import annotations

from pathlib import Path

import torch

from arl.data.format import STANDING_MPS, DatasetError
from arl.data.scan import dataset_samples
from arl.data.values import label_problem
from arl.probe.affordance import label_of
from arl.registry import registry


def label_tensor(affordance, values: list) -> torch.Tensor:
    return torch.tensor(values, dtype=affordance.dtype)


def _origin(affordance) -> str:
    reg = registry("affordances")
    return reg.origin(affordance.name) if affordance.name in reg else f"affordance '{affordance.name}'"


def labels_of_batch(affordances, metas: list[dict], keys: list[str], urls: list[str]) -> dict[str, torch.Tensor]:
    """Each affordance's labels (its ``label(meta)`` hook) as one tensor of its dtype,
    held to the rules of its kind (``arl.data.values.label_problem``); a label that is
    missing, null or unusable is one line naming the sample, the affordance and its
    distribution."""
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
            problem = label_problem(aff.kind, aff.key, value)
            if problem:
                raise DatasetError(f"{url}: sample '{key}': {problem} ({_origin(aff)} learns it)")
            values.append(value)
        out[aff.name] = label_tensor(aff, values)
    return out


def near_of_batch(affordances, metas: list[dict], keys: list[str], urls: list[str]) -> dict[str, torch.Tensor]:
    """Per affordance with a ``near_key``, whether its object is in range in each frame (that
    label non-null); a frame without the label is one line naming the sample and the key."""
    out = {}
    for aff in affordances:
        if aff.near_key is None:
            continue
        flags = []
        for meta, key, url in zip(metas, keys, urls):
            try:
                flags.append(label_of(meta, aff.near_key) is not None)
            except (KeyError, TypeError, IndexError):
                raise DatasetError(f"{url}: sample '{key}' has no label '{aff.near_key}', which "
                                   f"balance=standing_near reads for {_origin(aff)}") from None
        out[aff.name] = torch.tensor(flags, dtype=torch.bool)
    return out


def read_labels(folder: str | Path, affordances) -> dict[str, torch.Tensor]:
    """Every frame's label per affordance, in file order."""
    return read_labels_for_balance(folder, affordances)[0]


def read_labels_for_balance(folder: str | Path, affordances, near: bool = False):
    """``read_labels``, whether the car stands (``STANDING_MPS``) in each frame, and with
    ``near`` ``near_of_batch``'s flags (else {}), from one pass over the metas: what
    ``balance=standing`` and ``standing_near`` weigh the labels by."""
    folder = Path(folder)
    metas, keys, where = [], [], []
    for shard, raw, meta in dataset_samples(folder):
        metas.append(meta)
        keys.append(raw["__key__"])
        where.append(str(folder / shard["name"]))
    standing = torch.tensor([meta["speed"] < STANDING_MPS for meta in metas], dtype=torch.bool)
    flags = near_of_batch(affordances, metas, keys, where) if near else {}
    return labels_of_batch(affordances, metas, keys, where), standing, flags
