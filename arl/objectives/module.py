"""What all pre-training objectives share: an encoder to export, Adam, the LR halving.

Deliberately small: an objective is a LightningModule holding an encoder, its heads and
a loss module, and writes only its ``training_step``.
"""

from __future__ import annotations

import math

import lightning as L
import torch

from arl.config import ConfigError
from arl.nn.encoder import Encoder
from arl.words import ACTION_KEYS


def check_action_weights(weights) -> tuple[float, ...]:
    """``objective.action_weights``: one number >= 0 per action column, not all zero (the
    loss would then train nothing), or a one-line error naming the value."""
    values = list(weights) if isinstance(weights, (list, tuple)) else weights
    ok = isinstance(values, list) and len(values) == len(ACTION_KEYS)
    if not (ok and all(_number(v) and v >= 0 for v in values) and any(values)):
        raise ConfigError(f"objective.action_weights: must be {len(ACTION_KEYS)} numbers >= 0, not all 0 "
                          f"({', '.join(ACTION_KEYS)}), not {values!r}")
    return tuple(float(v) for v in values)


def check_share(name: str, weight) -> float:
    """``objective.<name>``, a number in 0..1: a loss's mixing weight (``(1 - w) * a + w * b``)
    or a dropout probability."""
    if not (_number(weight) and 0 <= weight <= 1):
        raise ConfigError(f"objective.{name}: must be a number in 0..1, not {weight!r}")
    return float(weight)


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


class Objective(L.LightningModule):
    """Base of the objectives: optimiser, schedule and the encoder export."""

    #: (t, t+k) pairs instead of single frames
    needs_pairs = False
    #: False for baselines that only export an encoder (no pre-training, ImageNet)
    trains = True

    def __init__(self, encoder: Encoder, lr: float = 2e-4, lr_milestones: tuple[int, ...] = (75_000,),
                 lr_gamma: float = 0.5, weight_decay: float = 0.0):
        super().__init__()
        if not (_number(lr) and lr > 0):
            raise ConfigError(f"objective.lr: must be a number > 0, not {lr!r}")
        if not (_number(lr_gamma) and 0 < lr_gamma <= 1):
            raise ConfigError(f"objective.lr_gamma: must be a number in (0, 1], not {lr_gamma!r}")
        if not (_number(weight_decay) and weight_decay >= 0):
            raise ConfigError(f"objective.weight_decay: must be a number >= 0, not {weight_decay!r}")
        if not all(isinstance(m, int) and not isinstance(m, bool) and m >= 1 for m in lr_milestones):
            # a milestone below 1 is never reached: the schedule would silently not decay
            raise ConfigError(f"objective.lr_milestones: must be steps >= 1, not {list(lr_milestones)!r}")
        self.encoder = encoder
        self.lr, self.lr_milestones, self.lr_gamma, self.weight_decay = lr, list(lr_milestones), lr_gamma, weight_decay
        self._interval, self._interval_sums = None, {}  # log_losses' means since the last logged step

    def configure_optimizers(self):
        # Lightning calls this once the module is on its device; on a GPU the fused Adam
        # (the whole update in one kernel pass) is the fastest of torch's implementations
        opt = torch.optim.Adam(self.parameters(), lr=self.lr, weight_decay=self.weight_decay,
                               fused=self.device.type == "cuda" or None)
        sched = torch.optim.lr_scheduler.MultiStepLR(opt, milestones=self.lr_milestones, gamma=self.lr_gamma)
        return {"optimizer": opt, "lr_scheduler": {"scheduler": sched, "interval": "step"}}

    def log_losses(self, losses: dict[str, torch.Tensor], batch_size: int) -> torch.Tensor:
        """Logs ``train/<name>`` as the mean over the logging interval, returns the loss.

        A single batch's loss is 5-16 % noise, so a curve of them cannot say whether the
        loss has stopped falling (arl.report.curves): each logged point is instead the mean
        of every step since the last logged one. Lightning writes the logs at the step whose
        ``global_step + 1`` is a multiple of ``log_every_n_steps``, so the interval is
        ``global_step // log_every_n_steps``; each step logs the mean so far (the progress
        bar shows it too) and a new interval starts empty. The sums are detached tensors (no
        graph kept, no device sync), not in the checkpoint: a resumed run starts afresh.
        """
        every = self._trainer.log_every_n_steps if self._trainer is not None else 0
        interval = self.global_step // every if every else object()  # no Trainer or no logging: per step
        if interval != self._interval:
            self._interval, self._interval_sums = interval, {}
        for name, value in losses.items():
            total, n = self._interval_sums.get(name, (0.0, 0))
            total, n = total + value.detach().float(), n + 1
            self._interval_sums[name] = (total, n)
            self.log(f"train/{name}", total / n, prog_bar=name == "loss", batch_size=batch_size)
        return losses["loss"]

    def encode_view(self, view: dict, return_image_features: bool = False):
        return self.encoder.encode(view["image"], view["speed"], view["command"], return_image_features)
