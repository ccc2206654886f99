"""Plugins' configs and a few training steps, shared by the registry-driven tests."""

from __future__ import annotations

import torch
from omegaconf import OmegaConf

from arl.config import conf_dir
from arl.data.datamodule import ShardDataModule


def config_of(group: str, name: str) -> dict:
    """The plugin's config file from conf/<group>/, or just its name if it ships none."""
    path = f"{conf_dir()}/{group}/{name}.yaml"
    try:
        return OmegaConf.to_container(OmegaConf.load(path))
    except FileNotFoundError:
        return {"name": name}


def train_steps(objective, data, steps=2, batch_size=4):
    dm = ShardDataModule(str(data), batch_size=batch_size, num_workers=0, pairs=objective.needs_pairs,
                         shuffle_buffer=8)
    dm.setup()
    opt = objective.configure_optimizers()["optimizer"]
    objective.log = lambda *a, **k: None
    objective.train()
    before = {k: v.clone() for k, v in objective.encoder.state_dict().items()}
    losses = []
    for i, batch in zip(range(steps), dm.train_dataloader()):
        loss = objective.training_step(batch, i)
        assert loss.dim() == 0 and torch.isfinite(loss)
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(float(loss.detach()))
    changed = [k for k, v in objective.encoder.state_dict().items() if not torch.equal(v, before[k])]
    return losses, changed
