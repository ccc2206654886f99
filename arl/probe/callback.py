"""Watch representation quality while an encoder trains: linear probes every N steps.

Every ``every_n_steps`` the current encoder embeds a small labelled set (held in memory
after the first read), linear heads are fitted on one part of its episodes and
scored on the rest, and the affordance metrics are logged with the training losses.
"""

from __future__ import annotations

import logging

import lightning as L
import torch

from arl.data.datamodule import ShardDataModule
from arl.probe.fit import fit_linear
from arl.probe.labels import labels_of_batch
from arl.probe.model import AffordanceModel, affordances_by_name
from arl.probe.run import evaluate

log = logging.getLogger("arl.probe")


class ProbeCallback(L.Callback):
    def __init__(self, data: str, every_n_steps: int = 1000, affordances=("pedestrian_hazard", "vehicle_hazard",
                 "red_light", "relative_angle"), steps: int = 500, batch_size: int = 120, lr: float = 1e-3,
                 max_frames: int = 4000, test_every: int = 4):
        self.data, self.every_n_steps, self.steps, self.batch_size, self.lr = data, every_n_steps, steps, batch_size, lr
        self.affordance_names, self.max_frames, self.test_every = list(affordances), max_frames, test_every
        self._frames = None

    def _load(self) -> dict:
        affordances = affordances_by_name(self.affordance_names)
        dm = ShardDataModule(self.data, batch_size=256, num_workers=0, shuffle_buffer=0)
        dm.setup()
        parts = {"image": [], "speed": [], "command": [], "episode": []}
        labels = {a.name: [] for a in affordances}
        n = 0
        for b in dm.stream(self.data, shuffle=False, drop_last=False):
            for k in ("image", "speed", "command"):
                parts[k].append(b[k])
            parts["episode"].append(torch.tensor([m["episode"] for m in b["meta"]]))
            for name, t in labels_of_batch(affordances, b["meta"], b["key"], b["url"]).items():
                labels[name].append(t)
            n += len(b["key"])
            if n >= self.max_frames:
                break
        frames = {k: torch.cat(v)[: self.max_frames] for k, v in parts.items()}
        frames["labels"] = {k: torch.cat(v)[: self.max_frames] for k, v in labels.items()}
        # whole episodes to either side, so neighbouring frames never sit on both
        frames["test"] = frames.pop("episode") % self.test_every == 0
        return frames

    def on_train_batch_end(self, trainer, pl_module, outputs, batch, batch_idx):
        step = trainer.global_step
        if step == 0 or step % self.every_n_steps:
            return
        if self._frames is None:
            self._frames = self._load()
        metrics = self.probe(pl_module.encoder)
        flat = {}
        for name, m in metrics.items():
            if m.get("f1") is not None:
                flat[f"probe/{name}_f1"] = m["f1"]
            if "mae_deg" in m:
                flat[f"probe/{name}_mae_deg"] = m["mae_deg"]["all"]
        pl_module.log_dict(flat, on_step=True, on_epoch=False)
        log.info("step %d probe: %s", step, {k: round(v, 4) for k, v in flat.items()})

    @torch.no_grad()
    def _embed(self, encoder, device) -> torch.Tensor:
        f = self._frames
        zs = []
        for i in range(0, len(f["image"]), 256):
            zs.append(encoder(f["image"][i:i + 256].to(device), f["speed"][i:i + 256].to(device),
                              f["command"][i:i + 256].to(device)).float().cpu())
        return torch.cat(zs)

    def probe(self, encoder) -> dict:
        was_training = encoder.training
        device = next(encoder.parameters()).device
        encoder.eval()
        try:
            z = self._embed(encoder, device)
        finally:
            encoder.train(was_training)
        f = self._frames
        test = f["test"]
        if test.all() or not test.any():
            test = torch.arange(len(z)) % self.test_every == 0
        model = AffordanceModel(encoder, {"name": "probe"}, affordances_by_name(self.affordance_names), "linear")
        heads_only = {"z": z[~test], "labels": {k: v[~test] for k, v in f["labels"].items()}}
        with torch.enable_grad():
            fit_linear(model, heads_only, steps=self.steps, batch_size=self.batch_size, lr=self.lr,
                       lr_milestones=[], lr_gamma=1.0, seed=0, progress=False)
        with torch.no_grad():
            outputs = model.forward_features(z[test])
        metrics, _ = evaluate(model.affordances, outputs, {k: v[test] for k, v in f["labels"].items()})
        return metrics
