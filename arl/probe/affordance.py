"""What an affordance plugin declares: its label, its kind, its head, loss, metrics and columns.

The probe and fine-tuning stages, the report and the driving agent only go through this
interface, so a new affordance (a speed band, the light's state, the lane offset) is
one registered object. An affordance:

- reads its label from a sample's meta.json with ``label(meta)`` (by default the value
  at its dotted ``key``; format version 2 keeps every label the world computes under
  ``labels``), and says the label tensor's ``dtype``;
- has ``outputs`` head outputs, a ``loss`` and a ``predict`` from them;
- returns ``metrics`` as a dict (nested dicts allowed), and declares in ``columns()``
  one report column per number in it: its path in that dict, its title, and whether
  higher or lower is better. arl-probe refuses a metric without a column, so nothing
  an affordance measures is dropped from arl-report's tables.
"""

from __future__ import annotations

import bisect
import math

import torch
from torch import nn
from torch.nn import functional as F

from arl.data.format import REGIME_SPLIT_RAD
from arl.nn.encoder import mlp
from arl.report.table import Column

KINDS = ("binary", "classes", "regression")


def label_of(meta: dict, key: str):
    """A label by dotted key from a sample's meta.json (``affordances.red_light``)."""
    value = meta
    for part in key.split("."):
        value = value[part]
    return value


class Affordance:
    """Base: subclasses say how many outputs, which loss, which metrics and columns.

    ``title`` names the affordance in the report's column headers (default: its name).
    """

    kind = "binary"
    outputs = 2
    dtype = torch.long

    def __init__(self, name: str, key: str | None = None, loss_weight: float = 1.0, description: str = "",
                 title: str | None = None, near_key: str | None = None):
        self.name = name
        self.key = key or f"affordances.{name}"
        # a label that is non-null when the affordance's object is in range, whatever the
        # label (a hazard's distance label): fine-tuning with balance=standing_near weighs
        # the frames by it, so that "standing with a light in view" says nothing of a red one
        self.near_key = near_key
        self.loss_weight = loss_weight
        self.description = description or (self.__doc__ or "").strip().splitlines()[0]
        self.title = name if title is None else title

    def label(self, meta: dict):
        """This frame's label from its meta.json: a KeyError or TypeError says it is
        missing, a ValueError that it is unusable, None that it is null (a distance
        with nothing in range)."""
        return label_of(meta, self.key)

    def head(self, in_dim: int, mode: str) -> nn.Module:
        """``linear``: one linear layer; ``finetune``: the paper's 512->512->256->M MLP."""
        if mode == "linear":
            return nn.Linear(in_dim, self.outputs)
        return mlp(in_dim, 512, 256, self.outputs)

    def fit_statistics(self, labels: torch.Tensor) -> dict:
        """Whatever the loss needs from the training labels (class weights, say)."""
        return {}

    def loss(self, output: torch.Tensor, target: torch.Tensor, stats: dict) -> torch.Tensor:
        """``stats``: what ``fit_statistics`` returned, and, while fine-tuning with
        ``balance=standing`` or ``standing_near``, ``sample_weight`` (one weight per frame of the batch) for a
        class affordance; a loss that ignores it keeps its own weighting."""
        raise NotImplementedError

    def predict(self, output: torch.Tensor) -> torch.Tensor:
        raise NotImplementedError

    def metrics(self, target: torch.Tensor, prediction: torch.Tensor) -> dict:
        raise NotImplementedError

    def columns(self) -> list[Column]:
        """One report column per number ``metrics`` returns; ``Column.key`` is its dotted
        path in the metrics dict (``mae_deg.left``)."""
        raise NotImplementedError


class ClassAffordance(Affordance):
    """A label in one of several classes: cross-entropy weighted by class frequency;
    accuracy and macro F1.

    The label is one of ``classes`` (a category such as the light's state), or, with
    ``thresholds``, a number cut into bands: class i holds the values v with
    ``thresholds[i-1] <= v < thresholds[i]`` (a speed into slow / cruising / fast, say),
    so there is one class more than thresholds (``classes`` then only names them).
    """

    kind = "classes"

    def __init__(self, name, key=None, classes=None, thresholds=None, loss_weight: float = 1.0,
                 description: str = "", title: str | None = None, near_key: str | None = None):
        super().__init__(name, key, loss_weight, description, title, near_key)
        self.thresholds = None if thresholds is None else [float(t) for t in thresholds]
        if self.thresholds is not None:
            if self.thresholds != sorted(self.thresholds) or not self.thresholds:
                raise ValueError(f"affordance '{name}': thresholds {thresholds} must be a non-empty increasing list")
            bands = len(self.thresholds) + 1
            classes = list(classes) if classes is not None else _band_names(self.thresholds)
            if len(classes) != bands:
                raise ValueError(f"affordance '{name}': {len(self.thresholds)} thresholds make {bands} classes, "
                                 f"but {len(classes)} are named")
        elif not classes or len(classes) < 2:
            raise ValueError(f"affordance '{name}': give its classes (two at least) or thresholds")
        self.classes = list(classes)
        self.outputs = len(self.classes)

    def label(self, meta):
        value = super().label(meta)
        if value is None:
            return None
        if self.thresholds is not None:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ValueError(f"{value!r} is not a number to cut at {self.thresholds}")
            return bisect.bisect_right(self.thresholds, value)
        if value not in self.classes:
            raise ValueError(f"{value!r} is not one of its classes {self.classes}")
        return self.classes.index(value)

    def fit_statistics(self, labels):
        counts = torch.bincount(labels.long(), minlength=self.outputs).float()
        # inverse frequency, normalised so a balanced set gets weights of 1
        return {"class_weights": counts.sum() / (self.outputs * counts.clamp(min=1))}

    def loss(self, output, target, stats):
        weight = stats.get("sample_weight")  # per frame, from arl-probe's balance=standing(_near)
        if weight is not None:
            return (F.cross_entropy(output, target.long(), reduction="none") * weight).sum() / weight.sum()
        return F.cross_entropy(output, target.long(), weight=stats.get("class_weights"))

    def predict(self, output):
        return output.argmax(1)

    def metrics(self, target, prediction):
        if not len(target):
            return {"accuracy": None, "macro_f1": None}
        present = sorted(set(target.tolist()))
        f1 = [f1_positive(target == c, prediction == c) for c in present]
        return {"accuracy": float((target == prediction).float().mean()), "macro_f1": sum(f1) / len(f1)}

    def columns(self):
        return [Column("accuracy", self.title, "Acc.", True, 100.0, 0),
                Column("macro_f1", self.title, "macro F1", True, 100.0, 0)]


def _band_names(thresholds: list[float]) -> list[str]:
    edges = [f"{t:g}" for t in thresholds]
    return [f"<{edges[0]}", *(f"{a}-{b}" for a, b in zip(edges, edges[1:])), f">={edges[-1]}"]


class BinaryAffordance(ClassAffordance):
    """A yes/no affordance (label 0 or 1): 2-class cross-entropy weighted by label
    frequency; F1 of the positives."""

    kind = "binary"

    def __init__(self, name, key=None, loss_weight: float = 1.0, description: str = "", title: str | None = None,
                 near_key: str | None = None):
        super().__init__(name, key, (0, 1), None, loss_weight, description, title, near_key)

    def metrics(self, target, prediction):
        return {"f1": f1_positive(target, prediction)}

    def columns(self):
        return [Column("f1", self.title, "F1", True, 100.0, 0)]


class RegressionAffordance(Affordance):
    """A number: L1 regression; its mean absolute error, in the label's ``unit``."""

    kind = "regression"
    outputs = 1
    dtype = torch.float32

    def __init__(self, name, key=None, loss_weight: float = 1.0, unit: str = "", description: str = "",
                 title: str | None = None):
        super().__init__(name, key, loss_weight, description, title)
        self.unit = unit

    def label(self, meta):
        value = super().label(meta)
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float))):
            raise ValueError(f"{value!r} is not a number")
        return value

    def loss(self, output, target, stats):
        return (output.squeeze(1) - target.float()).abs().mean()

    def predict(self, output):
        return output.squeeze(1)

    def metrics(self, target, prediction):
        err = (prediction.double() - target.double()).abs()
        return {"mae": float(err.mean()) if len(err) else None}

    def columns(self):
        return [Column("mae", self.title, f"MAE {self.unit}".strip(), False, 1.0, 2)]


class AngleAffordance(RegressionAffordance):
    """A heading angle in radians: L1 regression; MAE in degrees, split left/straight/right."""

    def __init__(self, name, key=None, loss_weight: float = 2.0, split_rad: float = REGIME_SPLIT_RAD,
                 description: str = "", title: str | None = None):
        super().__init__(name, key, loss_weight, "rad", description, title)
        self.split_rad = split_rad

    def metrics(self, target, prediction):
        return {"mae_deg": angle_mae_split(target, prediction, self.split_rad)}

    def columns(self):
        return [Column(f"mae_deg.{part}", f"{self.title} {part}".strip(), "MAE°", False, 1.0, 2)
                for part in ("left", "straight", "right", "all")]


def f1_positive(target: torch.Tensor, prediction: torch.Tensor) -> float | None:
    """F1 of the positive class, in [0, 1]; None (null in metrics.json, "–" in tables) when
    the test set has no positive: F1 is then 0 whatever the model does, and says nothing."""
    from torchmetrics.functional.classification import binary_f1_score  # lazy: seconds to import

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
