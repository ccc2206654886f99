"""Training the affordance heads: linear probes on cached features, or fine-tuning."""

from __future__ import annotations

import csv
import logging
from pathlib import Path

import lightning as L
import torch
from torch.nn import functional as F
from tqdm import tqdm

from arl.data.format import STANDING_MPS
from arl.nn.encoder import mlp
from arl.nn.threads import torch_threads
from arl.probe.labels import labels_of_batch, near_of_batch
from arl.probe.model import heads_input

log = logging.getLogger("arl.probe")


def total_loss(affordances, outputs: dict, labels: dict, stats: dict) -> tuple[torch.Tensor, dict]:
    parts = {a.name: a.loss(outputs[a.name], labels[a.name], stats[a.name]) for a in affordances}
    return sum(a.loss_weight * parts[a.name] for a in affordances), parts


def fit_statistics(affordances, labels: dict) -> dict:
    return {a.name: a.fit_statistics(labels[a.name]) for a in affordances}


def strata(affordances, standing: torch.Tensor, near: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
    """Each frame's stratum per class affordance: 1 standing, 0 moving, plus 2 where
    ``near`` (``arl.probe.labels.near_of_batch``) says its object is in range."""
    out = {}
    for a in affordances:
        if a.kind in ("binary", "classes"):
            s = standing.long()
            out[a.name] = s + 2 * near[a.name].to(s.device).long() if a.name in near else s
    return out


def balance_weights(affordances, labels: dict, standing: torch.Tensor,
                    near: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
    """``balance=standing`` / ``standing_near``: per class affordance, a (stratum, class)
    table of weights, each cell the inverse of its frequency (1 everywhere for a set whose
    classes are balanced and say nothing of the stratum).

    Weighted so, a label is independent of the stratum, which is Kamiran and Calders'
    reweighing (2012). With standing as the attribute, the speed input can no longer stand
    in for the picture (a standing car "means" a stop in the expert's data, and a head
    that learns it holds the car at its spawn point). Standing alone is not enough where
    the wait itself is the cue: the expert stands at a light mostly while it is red (it
    goes about 1.5 s after the green), so "standing with a light ahead" still means red,
    and a car that stopped for one reads red at the green; standing_near adds "its object
    in range" (a light ahead within 20 m, whatever its colour) to the stratum, and only
    the lamp can then tell."""
    tables = {}
    for name, stratum in strata(affordances, standing, near).items():
        outputs = next(a.outputs for a in affordances if a.name == name)
        counts = torch.zeros(4 if name in near else 2, outputs)
        counts.index_put_((stratum, labels[name].long()), torch.ones(len(stratum)), accumulate=True)
        tables[name] = counts.sum() / (counts.numel() * counts.clamp(min=1))
    return tables


class FusedLinear(torch.nn.Module):
    """All linear heads as one matrix product during training, split per affordance."""

    def __init__(self, heads: torch.nn.ModuleDict):
        super().__init__()
        self.names = list(heads)
        self.sizes = [heads[n].out_features for n in self.names]
        self.linear = torch.nn.Linear(heads[self.names[0]].in_features, sum(self.sizes))
        with torch.no_grad():
            self.linear.weight.copy_(torch.cat([heads[n].weight for n in self.names]))
            self.linear.bias.copy_(torch.cat([heads[n].bias for n in self.names]))

    def forward(self, z):
        return dict(zip(self.names, self.linear(z).split(self.sizes, 1)))

    @torch.no_grad()
    def copy_to(self, heads: torch.nn.ModuleDict) -> None:
        for name, w, b in zip(self.names, self.linear.weight.split(self.sizes), self.linear.bias.split(self.sizes)):
            heads[name].weight.copy_(w)
            heads[name].bias.copy_(b)


def fit_linear(model, train: dict, *, steps: int, batch_size: int, lr: float, lr_milestones, lr_gamma: float,
               seed: int, log_path: Path | None = None, progress: bool = True) -> dict:
    """Adam on the heads over epochs of shuffled cached features (the encoder stays frozen)."""
    # small matrix ops lose far more to thread hand-offs than they gain: on a busy
    # 2-core machine a linear probe ran 12x slower with two threads than with one
    with torch_threads(1):
        return _fit_linear(model, train, steps, batch_size, lr, lr_milestones, lr_gamma, seed, log_path, progress)


def _fit_linear(model, train, steps, batch_size, lr, lr_milestones, lr_gamma, seed, log_path, progress):
    z, labels = train["z"], train["labels"]
    stats = fit_statistics(model.affordances, labels)
    heads = FusedLinear(model.heads).train()
    opt = torch.optim.Adam(heads.parameters(), lr=lr)
    sched = torch.optim.lr_scheduler.MultiStepLR(opt, milestones=list(lr_milestones), gamma=lr_gamma)
    g = torch.Generator().manual_seed(seed)
    n = len(z)
    order, pos = torch.randperm(n, generator=g), 0
    rows = []
    for step in tqdm(range(steps), desc="linear probe", disable=not progress, mininterval=1.0):
        if pos + batch_size > n:
            order, pos = torch.randperm(n, generator=g), 0
        idx = order[pos:pos + batch_size]
        pos += batch_size
        loss, parts = total_loss(model.affordances, heads(z[idx]), {k: v[idx] for k, v in labels.items()}, stats)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        sched.step()
        if step % 100 == 0 or step == steps - 1:
            rows.append({"step": step, "loss": float(loss.detach()),
                         **{f"loss/{k}": float(v.detach()) for k, v in parts.items()}})
    heads.copy_to(model.heads)
    if log_path is not None:
        _write_rows(log_path, rows)
    return stats


def _write_rows(path: Path, rows: list[dict]) -> None:
    with open(path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def speed_branch(image_dim: int) -> torch.nn.Sequential:
    """CILRS's speed prediction from the image features, as BC's speed head (512-256-256-1
    on the paper's ResNet34, dropout 0.5 before the last layer), the hidden layers at most
    half the features wide on a smaller encoder."""
    width = max(1, min(256, image_dim // 2))
    return mlp(image_dim, width, width, 1, dropout_before_last=0.5)


class FineTuner(L.LightningModule):
    """Encoder and 3-layer heads trained together on the labelled frames.

    Batch norm: with ``freeze_bn`` the encoder's batch-norm layers keep the running
    statistics they came with (and stay in eval mode); otherwise they are trained like
    every other layer and their statistics follow the labelled data.

    Against the inertia problem (a head that learns "standing means stop" from the speed
    input holds the car at its spawn point), each off at 0 / None as in the paper:
    ``speed_loss`` weighs an auxiliary L1 of the speed predicted from the image features
    alone (CILRS), so the picture must carry motion; ``speed_dropout`` is the share of
    training frames whose heads see the speed held at 0 (as ``inputs=no_speed`` always
    does), so a stop must be found in the picture too; ``augment`` changes each training
    image's colours (arl.probe.augment); ``balance`` (``balance_weights``' tables) weighs
    each frame of a class affordance by its (stratum, label) cell, the standing read from
    the true speed and, with ``balance_near``, its object's range from the frame's labels.
    Their draws come from ``seed``; evaluation sees neither dropout nor augmentation.
    """

    def __init__(self, model, stats: dict, lr: float, lr_milestones, lr_gamma: float, freeze_bn: bool,
                 speed_loss: float = 0.0, speed_dropout: float = 0.0, augment=None, seed: int = 0,
                 balance: dict[str, torch.Tensor] | None = None, balance_near: bool = False):
        super().__init__()
        self.model, self.stats, self.balance, self.balance_near = model, stats, balance or {}, balance_near
        self.lr, self.lr_milestones, self.lr_gamma, self.freeze_bn = lr, list(lr_milestones), lr_gamma, freeze_bn
        self.speed_loss, self.speed_dropout, self.augment, self.seed = speed_loss, speed_dropout, augment, seed
        self.speed_head = speed_branch(model.encoder.image_dim) if speed_loss > 0 else None
        self._generator: torch.Generator | None = None
        self._resumed_state: torch.Tensor | None = None

    def generator(self) -> torch.Generator:
        """The draws of dropout and augmentation, on the batches' device; each rank its own
        (a resumed run's from where the checkpoint left them)."""
        if self._generator is None or self._generator.device != self.device:
            self._generator = torch.Generator(device=self.device).manual_seed(self.seed + self.global_rank)
            if self._resumed_state is not None:
                self._generator.set_state(self._resumed_state)
                self._resumed_state = None
        return self._generator

    def on_save_checkpoint(self, checkpoint: dict) -> None:
        # the loader's state (arl.data.datamodule) holds the stream and the global RNGs;
        # the jitter's and the speed dropout's draws are this generator's
        checkpoint["finetune_generator"] = self.generator().get_state()

    def on_load_checkpoint(self, checkpoint: dict) -> None:
        self._generator, self._resumed_state = None, checkpoint.get("finetune_generator")

    def on_train_epoch_start(self):
        if self.freeze_bn:
            for m in self.model.encoder.modules():
                if isinstance(m, torch.nn.modules.batchnorm._BatchNorm):
                    m.eval()

    def training_step(self, batch, batch_idx):
        image, speed = batch["image"], batch["speed"]
        standing = (speed.reshape(-1) < STANDING_MPS).long()
        if self.augment is not None:
            image = self.augment(image, self.generator())
        if self.speed_dropout > 0:
            hidden = torch.rand(len(speed), generator=self.generator(), device=speed.device) < self.speed_dropout
            speed = torch.where(hidden, torch.zeros_like(speed), speed)
        z, feat = heads_input(self.model.encoder, self.model.inputs, image, speed, batch["command"],
                              return_image_features=True)
        labels = {k: v.to(self.device) for k, v in
                  labels_of_batch(self.model.affordances, batch["meta"], batch["key"], batch["url"]).items()}
        stats = {k: {s: t.to(self.device) for s, t in v.items()} for k, v in self.stats.items()}
        if self.balance:
            near = (near_of_batch(self.model.affordances, batch["meta"], batch["key"], batch["url"])
                    if self.balance_near else {})
            cells = strata(self.model.affordances, standing.to(self.device), near)
            for name, table in self.balance.items():
                stats[name]["sample_weight"] = table.to(self.device)[cells[name], labels[name].long()]
        loss, parts = total_loss(self.model.affordances, self.model.forward_features(z), labels, stats)
        if self.speed_head is not None:  # the true speed, whether or not the heads saw it
            parts["speed"] = F.l1_loss(self.speed_head(feat).reshape(-1), batch["speed"].float().reshape(-1))
            loss = loss + self.speed_loss * parts["speed"]
        self.log("train/loss", loss.detach(), prog_bar=True, batch_size=len(batch["key"]))
        for name, value in parts.items():
            self.log(f"train/{name}", value.detach(), batch_size=len(batch["key"]))
        return loss

    def configure_optimizers(self):
        opt = torch.optim.Adam(self.parameters(), lr=self.lr)
        sched = torch.optim.lr_scheduler.MultiStepLR(opt, milestones=self.lr_milestones, gamma=self.lr_gamma)
        return {"optimizer": opt, "lr_scheduler": {"scheduler": sched, "interval": "step"}}


@torch.no_grad()
def predict_stream(model, loader, device: str = "cpu") -> tuple[dict, dict, list]:
    """Model outputs and labels over a loader of frames (fine-tuned models see images)."""
    model.to(device).eval()
    outs, labels, keys = {a.name: [] for a in model.affordances}, {a.name: [] for a in model.affordances}, []
    for batch in loader:
        o = model(batch["image"].to(device), batch["speed"].to(device), batch["command"].to(device))
        lab = labels_of_batch(model.affordances, batch["meta"], batch["key"], batch["url"])
        for a in model.affordances:
            outs[a.name].append(o[a.name].cpu())
            labels[a.name].append(lab[a.name])
        keys += batch["key"]
    return ({k: torch.cat(v) for k, v in outs.items()}, {k: torch.cat(v) for k, v in labels.items()}, keys)
