"""What an affordance plugin declares: its label, its kind, its head, loss and metrics.

The probe and fine-tuning stages, the report and the driving agent only go through this
interface, so a new affordance (say, a speed-limit class) is one registered object.
"""

from __future__ import annotations

import math

import torch
from torch import nn
from torch.nn import functional as F

from arl.data.format import REGIME_SPLIT_RAD
from arl.nn.encoder import mlp


def label_of(meta: dict, key: str):
    """A label by dotted key from a sample's meta.json (``affordances.red_light``)."""
    value = meta
    for part in key.split("."):
        value = value[part]
    return value


class Affordance:
    """Base: subclasses say how many outputs, which loss, which metrics."""

    kind = "binary"
    outputs = 2

    def __init__(self, name: str, key: str | None = None, loss_weight: float = 1.0, description: str = ""):
        self.name = name
        self.key = key or f"affordances.{name}"
        self.loss_weight = loss_weight
        self.description = description or (self.__doc__ or "").strip().splitlines()[0]

    def head(self, in_dim: int, mode: str) -> nn.Module:
        """``linear``: one linear layer; ``finetune``: the paper's 512->512->256->M MLP."""
        if mode == "linear":
            return nn.Linear(in_dim, self.outputs)
        return mlp(in_dim, 512, 256, self.outputs)

    def fit_statistics(self, labels: torch.Tensor) -> dict:
        """Whatever the loss needs from the training labels (class weights, say)."""
        return {}

    def loss(self, output: torch.Tensor, target: torch.Tensor, stats: dict) -> torch.Tensor:
        raise NotImplementedError

    def predict(self, output: torch.Tensor) -> torch.Tensor:
        raise NotImplementedError

    def metrics(self, target: torch.Tensor, prediction: torch.Tensor) -> dict:
        raise NotImplementedError


class BinaryAffordance(Affordance):
    """A yes/no affordance: 2-class cross-entropy weighted by label frequency; F1 of the positives."""

    kind = "binary"
    outputs = 2

    def fit_statistics(self, labels):
        counts = torch.bincount(labels.long(), minlength=2).float()
        # inverse frequency, normalised so a balanced set gets weights (1, 1)
        weights = counts.sum() / (2 * counts.clamp(min=1))
        return {"class_weights": weights}

    def loss(self, output, target, stats):
        return F.cross_entropy(output, target.long(), weight=stats.get("class_weights"))

    def predict(self, output):
        return output.argmax(1)

    def metrics(self, target, prediction):
        return {"f1": f1_positive(target, prediction)}


class AngleAffordance(Affordance):
    """A heading angle in radians: L1 regression; MAE in degrees, split left/straight/right."""

    kind = "regression"
    outputs = 1

    def __init__(self, name, key=None, loss_weight: float = 2.0, split_rad: float = REGIME_SPLIT_RAD,
                 description: str = ""):
        super().__init__(name, key, loss_weight, description)
        self.split_rad = split_rad

    def loss(self, output, target, stats):
        return (output.squeeze(1) - target.float()).abs().mean()

    def predict(self, output):
        return output.squeeze(1)

    def metrics(self, target, prediction):
        return {"mae_deg": angle_mae_split(target, prediction, self.split_rad)}


def f1_positive(target: torch.Tensor, prediction: torch.Tensor) -> float | None:
    """F1 of the positive class, in [0, 1]; None (null in metrics.json, "–" in tables) when
    the test set has no positive: F1 is then 0 whatever the model does, and says nothing."""
    from torchmetrics.functional.classification import binary_f1_score

    if not bool(target.bool().any()):
        return None
    return float(binary_f1_score(prediction.long(), target.long(), zero_division=0))


def angle_mae_split(target: torch.Tensor, prediction: torch.Tensor, split_rad: float = REGIME_SPLIT_RAD) -> dict:
    """MAE in degrees overall and by the ground truth's regime, as the paper splits it:
    left psi < -split, right psi > split, straight between (docs/conventions.md;
    arl.data.format.regime says the same)."""
    err = (prediction.double() - target.double()).abs() * (180.0 / math.pi)
    parts = {"left": target < -split_rad, "straight": target.abs() <= split_rad, "right": target > split_rad}
    out = {name: (float(err[m].mean()) if m.any() else float("nan")) for name, m in parts.items()}
    out["all"] = float(err.mean()) if len(err) else float("nan")
    return out
