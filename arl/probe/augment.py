"""Photometric augmentation of the fine-tuning batches (``augment.name=photometric``).

Against the inertia problem: with few labelled frames the heads can score by reading
the car's speed, or the look of one weather, rather than what the picture shows; a
colour change that leaves every affordance as it was makes the picture the harder
thing to memorise and the easier to read. Nothing moves pixels (no crop, no flip):
that would move the hazards and turn the angle to the route.

Each image draws its own brightness, contrast and saturation factors from
[1 - s, 1 + s] and a hue shift from [-hue, hue] (torchvision ColorJitter's ranges, in
that fixed order), then a gamma log-uniform in [1 / (1 + gamma), 1 + gamma], then
Gaussian noise of std ``noise``. The gamma is there for the town02 look: the heads read
the road's tone (town02's asphalt, 84 against town01's 118 of 255, holds most of their
false pedestrian stops there; docs/results), and a tone curve moves the mid-greys of the
road while a brightness factor moves everything alike; it keeps each pixel's hue, so a red
lamp stays red. The probe fine-tunes on the
central camera alone, so an image is a frame; a frame of several cameras would want one
draw for all (the weather and the light are the same in each), but nothing here takes
several. The draws come from the caller's generator, so a seed gives the same batches.

torchvision's functional ops take one factor per call: brightness, contrast and
saturation are their formulas (``adjust_*`` of torchvision.transforms.v2.functional,
tested against them) with a factor per image, in one pass over the batch; the hue is
``adjust_hue``'s arithmetic compiled over the batch (arl.probe.hue), the same to the bit.
"""

from __future__ import annotations

import torch
from torchvision.transforms.v2 import functional as TF

from arl.probe.hue import shift_hue
from arl.words import AUGMENTS  # noqa: F401  (re-exported)


def uniform_factors(n: int, strength: float, generator: torch.Generator, device) -> torch.Tensor:
    """[n, 1, 1, 1] factors in [1 - strength, 1 + strength]."""
    return 1 + strength * (2 * torch.rand(n, generator=generator, device=device) - 1).view(-1, 1, 1, 1)


def blend(image: torch.Tensor, other: torch.Tensor, factor: torch.Tensor) -> torch.Tensor:
    """torchvision's ``_blend`` for float images, with a factor per image."""
    return (factor * image + (1 - factor) * other).clamp_(0, 1)


class Photometric:
    """Per-image colour jitter and noise of uint8 (or float in [0, 1]) [B, 3, H, W] -> float in [0, 1]."""

    def __init__(self, brightness: float, contrast: float, saturation: float, hue: float, noise: float,
                 gamma: float = 0.0):
        self.brightness, self.contrast, self.saturation = brightness, contrast, saturation
        self.hue, self.noise, self.gamma = hue, noise, gamma

    def __call__(self, image: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
        x = image.float().div(255.0) if image.dtype == torch.uint8 else image.float()
        n, dev = len(x), x.device
        x = blend(x, torch.zeros_like(x), uniform_factors(n, self.brightness, generator, dev))
        mean = TF.rgb_to_grayscale(x).mean((-3, -2, -1), keepdim=True)
        x = blend(x, mean, uniform_factors(n, self.contrast, generator, dev))
        x = blend(x, TF.rgb_to_grayscale(x), uniform_factors(n, self.saturation, generator, dev))
        if self.hue > 0:
            shifts = self.hue * (2 * torch.rand(n, generator=generator, device=dev) - 1)
            x = shift_hue(x, shifts)
        if self.gamma > 0:
            span = torch.log1p(torch.tensor(self.gamma))
            gammas = torch.exp(span * (2 * torch.rand(n, generator=generator, device=dev) - 1)).view(-1, 1, 1, 1)
            x = x.clamp(min=0).pow(gammas)
        if self.noise > 0:
            x = (x + self.noise * torch.randn(x.shape, generator=generator, device=dev)).clamp_(0, 1)
        return x


def build_augment(section) -> Photometric | None:
    """The augmentation an ``augment`` config section names (None: ``none``)."""
    if section.name == "none":
        return None
    return Photometric(section.brightness, section.contrast, section.saturation, section.hue, section.noise,
                       section.gamma)
