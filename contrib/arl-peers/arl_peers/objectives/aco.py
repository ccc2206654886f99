"""ACO: action-conditioned contrastive pre-training (Zhang, Peng and Zhou, ECCV 2022)."""

from __future__ import annotations

import torch

from arl.api import ConfigError, Objective, mlp

from ..config import augment_from, objective_errors
from ..losses import ACOLoss
from ..pseudo_labels import InverseLabeller

ACTIONS = ("expert", "inverse_model")


class ACO(Objective):
    """ACO: instance + action-conditioned InfoNCE on two colour-augmented views of each image.

    The image features go through one projection MLP whose output is split into an
    instance embedding and an action embedding (the layout of ACO's release). The
    steer that decides the action term's positives is the recorded one
    (``actions=expert``) or an inverse model's prediction from (o_t, o_{t+k})
    (``actions=inverse_model``, ACO's pseudo-labels; the batches are then pairs).
    Speed and command are not used: the two views share them, so they would solve
    the instance term alone.
    """

    title = "ACO"  # its rows in arl-report's tables

    def __init__(self, encoder, actions: str = "expert", inverse_run: str | None = None,
                 temperature: float = 0.07, steer_threshold: float = 0.08, projection_dim: int = 128,
                 instance_weight: float = 1.0, action_weight: float = 1.0, augment: dict | None = None,
                 **optim):
        super().__init__(encoder, **optim)
        if actions not in ACTIONS:
            raise ConfigError(f"objective.actions: '{actions}' is not one of {', '.join(ACTIONS)}")
        if actions == "inverse_model" and not inverse_run:
            raise ConfigError("objective.inverse_run: not set; actions=inverse_model needs the run folder "
                              "of an arl-train objective=inverse run")
        if actions == "expert" and inverse_run:
            raise ConfigError(f"objective.inverse_run={inverse_run}: only read with objective.actions=inverse_model")
        d = encoder.image_dim
        self.projection_dim = projection_dim
        self.projection = mlp(d, d, 2 * projection_dim)
        self.augment = augment_from(augment, {})
        with objective_errors():
            self.loss = ACOLoss(temperature, steer_threshold, instance_weight, action_weight)
        self.labeller = InverseLabeller.from_run(inverse_run) if actions == "inverse_model" else None
        #: pseudo-labelling reads (o_t, o_{t+k}); expert steer needs single frames only
        self.needs_pairs = self.labeller is not None

    def steer_of(self, batch: dict) -> torch.Tensor:
        if self.labeller is not None:
            return self.labeller(batch)
        return batch["action"][:, 0]

    def training_step(self, batch, batch_idx):
        steer = self.steer_of(batch)
        image = (batch["t"] if self.needs_pairs else batch)["image"]
        views = torch.cat([self.augment(image), self.augment(image)])
        instance, action = self.projection(self.encoder.image_features(views)).split(self.projection_dim, 1)
        (instance_1, instance_2), (action_1, action_2) = instance.chunk(2), action.chunk(2)
        return self.log_losses(self.loss(instance_1, instance_2, action_1, action_2, steer), len(steer))
