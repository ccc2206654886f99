"""The paper's encoder: a torchvision ResNet34 trunk on the 88x200 image."""

from __future__ import annotations

import os

import torch
from torch import nn
from torchvision.models import ResNet34_Weights, resnet34

from arl.nn.encoder import Encoder


class ImageNetWeightsMissing(FileNotFoundError):
    pass


def imagenet_state_dict(weights=ResNet34_Weights.IMAGENET1K_V1) -> dict[str, torch.Tensor]:
    """Read torchvision's ImageNet weights from its local cache, never downloading.

    The machines this project runs on may have no network; silently falling back to
    random weights would make the 'ImageNet' baseline a second 'no pre-training' row.
    """
    path = os.path.join(torch.hub.get_dir(), "checkpoints", os.path.basename(weights.url))
    if not os.path.isfile(path):
        raise ImageNetWeightsMissing(
            f"ImageNet weights not found at {path}: download {weights.url} and put it there "
            f"(the folder is torch.hub.get_dir()/checkpoints; set TORCH_HOME to move it)"
        )
    return torch.load(path, map_location="cpu", weights_only=True)


class ResNet34Encoder(Encoder):
    """torchvision ResNet34 trunk (512-d) + speed and command MLPs, joined to 512 (the paper's)."""

    stage_names = ("layer1", "layer2", "layer3", "layer4")

    def __init__(self, pretrained: bool = False, out_dim: int = 512, measurement_dim: int = 128):
        super().__init__(image_dim=512, out_dim=out_dim, measurement_dim=measurement_dim)
        self.trunk = resnet34(weights=None)
        self.trunk.fc = nn.Identity()
        if pretrained:
            self.load_imagenet()
        self.to(memory_format=torch.channels_last)

    def load_imagenet(self) -> None:
        state = {k: v for k, v in imagenet_state_dict().items() if not k.startswith("fc.")}
        self.trunk.load_state_dict(state)

    def feature_maps(self, image: torch.Tensor) -> dict[str, torch.Tensor]:
        t = self.trunk
        x = t.maxpool(t.relu(t.bn1(t.conv1(self.prepare(image)))))
        maps = {}
        for name in self.stage_names:
            x = getattr(t, name)(x)
            maps[name] = x
        return maps
