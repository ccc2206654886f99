"""Ego-motion from one image: PPGeo's second stage with the simulator's poses as target."""

from __future__ import annotations

from torch import nn

from arl.api import Objective

from ..config import augment_from
from ..losses import EgoMotionLoss
from ..motion import motion_targets

#: PPGeo's colour augmentation of the encoder's input (no crop, no flip)
PPGEO_AUGMENT = {"brightness": 0.2, "contrast": 0.2, "saturation": 0.2, "hue": 0.1,
                 "jitter_p": 0.8, "grayscale_p": 0.2, "blur_p": 0.5, "blur_sigma": [0.1, 2.0]}


class MotionDecoder(nn.Module):
    """Feature map -> (dx, dy, dyaw): squeeze 1x1, two 3x3 convs, 1x1 to 3, spatial mean
    (the layout of PPGeo's motion decoder, with planar motion instead of 6-DoF)."""

    def __init__(self, channels: int, hidden: int = 256):
        super().__init__()
        self.net = nn.Sequential(nn.Conv2d(channels, hidden, 1), nn.ReLU(inplace=True),
                                 nn.Conv2d(hidden, hidden, 3, padding=1), nn.ReLU(inplace=True),
                                 nn.Conv2d(hidden, hidden, 3, padding=1), nn.ReLU(inplace=True),
                                 nn.Conv2d(hidden, 3, 1))

    def forward(self, fmap):
        return self.net(fmap).mean((2, 3))


class EgoMotion(Objective):
    """Ego-motion (PPGeo-style): the car's motion from t to t+k from the image at t alone.

    The target is read from the simulator's poses (``labels.pose``, format version 2),
    which is what PPGeo's self-supervised depth-and-pose first stage estimates: this
    objective is the upper bound of that first stage. Speed and command are not inputs.
    """

    needs_pairs = True
    title = "Ego-motion (PPGeo-style)"  # its rows in arl-report's tables

    def __init__(self, encoder, translation_weight: float = 1.0, yaw_weight: float = 10.0,
                 hidden: int = 256, augment: dict | None = None, **optim):
        super().__init__(encoder, **optim)
        self.motion_head = MotionDecoder(next(reversed(encoder.stage_channels().values())), hidden)
        self.augment = augment_from(augment, PPGEO_AUGMENT)
        self.loss = EgoMotionLoss(translation_weight, yaw_weight)

    def training_step(self, batch, batch_idx):
        target = motion_targets(batch).to(self.device)
        fmap = next(reversed(self.encoder.feature_maps(self.augment(batch["t"]["image"])).values()))
        return self.log_losses(self.loss(self.motion_head(fmap), target), len(target))
