"""The fine-tuning's hue shift is torchvision's adjust_hue, image by image, to the bit."""

from __future__ import annotations

import pytest
import torch
from torchvision.transforms.v2 import functional as TF

import arl.probe.hue
from arl.probe.hue import shift_hue


def images(kind: str) -> torch.Tensor:
    g = torch.Generator().manual_seed(3)
    x = torch.rand(6, 3, 44, 50, generator=g)
    if kind == "levels":  # pixels with two or three equal channels: grey, and each branch's ties
        x = (x * 4).floor() / 4
    if kind == "channels_last":
        x = x.contiguous(memory_format=torch.channels_last)
    return x


@pytest.mark.parametrize("kind", ["random", "levels", "channels_last"])
@pytest.mark.parametrize("compiled", [True, False])
def test_shift_hue_is_torchvisions_adjust_hue_per_image(kind, compiled, monkeypatch):
    if not compiled:
        monkeypatch.setattr(arl.probe.hue, "numba_imports", lambda: False)
    x = images(kind)
    shifts = torch.tensor([-0.5, -0.31, 0.0, 0.07, 0.25, 0.5])
    want = torch.stack([TF.adjust_hue(img, float(h)) for img, h in zip(x, shifts.tolist())])
    assert torch.equal(shift_hue(x, shifts), want)
