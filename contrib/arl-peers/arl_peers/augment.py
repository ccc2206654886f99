"""Colour augmentation of a batch, drawn per image, on the batch's device.

torchvision's transforms draw one set of parameters per call, so a batch would share
one augmentation (and two views of a batch would differ by one global change). Here
every image draws its own: colour jitter (brightness, contrast, saturation, hue, in
that order, applied with probability ``jitter_p``), grayscale (``grayscale_p``) and a
Gaussian blur (``blur_p``, sigma drawn from ``blur_sigma`` in pixels). Nothing moves
pixels: no crop and no flip, since both would change what action the image calls for
(ACO leaves them out for that reason; PPGeo's photometric geometry cannot have them).

The hue shift rotates the chroma plane of YIQ by ``2 pi h`` (h drawn from
[-hue, hue], the same fraction of the colour circle as torchvision's ``hue``), a
linear map close to HSV's hue shift. Every colour step is then linear, so an image's
whole colour change is one 3x3 matrix and an offset, applied in one pass and clamped
to [0, 1] once at the end (torchvision clamps after each step: the two differ only
where an intermediate value leaves [0, 1]). That pass costs about what one of
torchvision's steps does, which matters when augmenting is as dear as the tiny
encoder's forward and backward.
"""

from __future__ import annotations

import math

import torch
from torch import nn
from torch.nn import functional as F

_GRAY = (0.299, 0.587, 0.114)
_RGB_TO_YIQ = torch.tensor([[0.299, 0.587, 0.114], [0.596, -0.274, -0.322], [0.211, -0.523, 0.312]],
                           dtype=torch.float64)


class ColourAugment(nn.Module):
    """Per-image colour jitter, grayscale and blur of float [B,3,H,W] in [0,1] (or uint8)."""

    def __init__(self, brightness: float = 0.4, contrast: float = 0.4, saturation: float = 0.4,
                 hue: float = 0.1, jitter_p: float = 0.8, grayscale_p: float = 0.2, blur_p: float = 0.5,
                 blur_sigma: tuple[float, float] | list[float] = (0.1, 2.0)):
        super().__init__()
        for name, value in (("brightness", brightness), ("contrast", contrast), ("saturation", saturation)):
            if not 0 <= value <= 1:
                raise ValueError(f"augment.{name}: {value} is not in [0, 1]")
        if not 0 <= hue <= 0.5:
            raise ValueError(f"augment.hue: {hue} is not in [0, 0.5]")
        for name, value in (("jitter_p", jitter_p), ("grayscale_p", grayscale_p), ("blur_p", blur_p)):
            if not 0 <= value <= 1:
                raise ValueError(f"augment.{name}: {value} is not a probability")
        lo, hi = (float(s) for s in blur_sigma)
        if not 0 < lo <= hi:
            raise ValueError(f"augment.blur_sigma: [{lo}, {hi}] is not a range of positive sigmas")
        self.strength = (brightness, contrast, saturation)
        self.hue, self.jitter_p, self.grayscale_p, self.blur_p = hue, jitter_p, grayscale_p, blur_p
        self.blur_sigma = (lo, hi)
        self.radius = math.ceil(3 * hi)
        yiq = _RGB_TO_YIQ.float()
        self.register_buffer("to_yiq", yiq, persistent=False)
        self.register_buffer("from_yiq", torch.linalg.inv(yiq), persistent=False)
        # every row the luma weights: ``gray @ rgb`` is the grayscale image in all three channels
        self.register_buffer("gray", torch.tensor(_GRAY).expand(3, 3).clone(), persistent=False)

    def forward(self, image: torch.Tensor, generator: torch.Generator | None = None) -> torch.Tensor:
        x = image.float().div(255.0) if image.dtype == torch.uint8 else image.float()
        b, dev = x.shape[0], x.device

        def uniform(*shape):
            return torch.rand(*shape, generator=generator, device=dev)

        jitter = (uniform(b) < self.jitter_p).float()
        bri, con, sat = (1 + jitter.unsqueeze(1) * torch.tensor(self.strength, device=dev)
                         * (2 * uniform(b, 3) - 1)).unbind(1)
        eye = torch.eye(3, device=dev).expand(b, 3, 3)
        gray = self.gray.expand(b, 3, 3)
        colour = (sat.view(-1, 1, 1) * eye + (1 - sat.view(-1, 1, 1)) * gray) * (con * bri).view(-1, 1, 1)
        colour = colour + self._hue_delta(jitter * self.hue * (2 * uniform(b) - 1)) @ colour
        colour = torch.where((uniform(b) < self.grayscale_p).view(-1, 1, 1), gray @ colour, colour)
        # contrast pulls towards the mean luma, which every later step maps to itself
        offset = ((1 - con) * bri * (x.mean((2, 3)) @ self.gray[0])).view(-1, 1, 1, 1)
        x = (torch.einsum("bij,bjhw->bihw", colour, x) + offset).clamp(0, 1)
        blur = uniform(b) < self.blur_p
        if blur.any():
            lo, hi = self.blur_sigma
            sigma = lo + (hi - lo) * uniform(b)
            x[blur] = self._blur(x[blur], sigma[blur])
        return x

    def _hue_delta(self, turns: torch.Tensor) -> torch.Tensor:
        """[B, 3, 3] hue rotation minus the identity (exactly 0 for no shift)."""
        angle = 2 * math.pi * turns
        cos, sin = torch.cos(angle), torch.sin(angle)
        turn = torch.zeros(len(turns), 3, 3, device=turns.device)
        turn[:, 1, 1], turn[:, 1, 2], turn[:, 2, 1], turn[:, 2, 2] = cos - 1, -sin, sin, cos - 1
        return self.from_yiq @ turn @ self.to_yiq

    def _blur(self, x: torch.Tensor, sigma: torch.Tensor) -> torch.Tensor:
        """Separable Gaussian per image (reflected borders)."""
        n, c, h, w = x.shape
        r = self.radius
        t = torch.arange(-r, r + 1, device=x.device, dtype=x.dtype)
        kernel = torch.exp(-t.view(1, -1) ** 2 / (2 * sigma.view(-1, 1) ** 2))
        kernel = (kernel / kernel.sum(1, keepdim=True)).repeat_interleave(c, 0)  # [n*c, 2r+1]
        y = F.pad(x.reshape(1, n * c, h, w), (r, r, r, r), mode="reflect")
        y = F.conv2d(y, kernel.view(n * c, 1, 1, -1), groups=n * c)
        y = F.conv2d(y, kernel.view(n * c, 1, -1, 1), groups=n * c)
        return y.reshape(n, c, h, w)
