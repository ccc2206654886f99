"""A few training steps of an objective on a dataset, outside a Trainer."""

from __future__ import annotations

import torch

from arl.data.datamodule import ShardDataModule


def train_steps(objective, data, steps: int = 2, batch_size: int = 4):
    """(losses, names of the encoder's tensors that changed). Frames or (t, t+k) pairs
    as the built objective's ``needs_pairs`` says (an instance may set it)."""
    dm = ShardDataModule(str(data), batch_size=batch_size, num_workers=0, pairs=objective.needs_pairs,
                         shuffle_buffer=8)
    dm.setup()
    opt = objective.configure_optimizers()["optimizer"]
    objective.log = lambda *a, **k: None  # outside a Trainer
    objective.train()
    before = {k: v.clone() for k, v in objective.encoder.state_dict().items()}
    losses = []
    for i, batch in zip(range(steps), dm.train_dataloader()):
        loss = objective.training_step(batch, i)
        assert loss.dim() == 0 and torch.isfinite(loss), f"step {i}: loss {loss}"
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(float(loss.detach()))
    changed = [k for k, v in objective.encoder.state_dict().items() if not torch.equal(v, before[k])]
    return losses, changed
