"""The fine-tuning's hue shift (arl.probe.augment): torchvision's ``adjust_hue`` with a
shift per image, in one compiled pass over the batch.

torchvision shifts one image per call, through some thirty whole-image tensor ops (RGB to
HSV, the shift, HSV back). On 2 cores a cpu-scale batch (120 frames, 88x200) took 160 ms
of jitter with them against 122 ms with this, beside a 190 ms fine-tuning step: 1.12x on
the step and jitter together (medians of 5, alternated, the host otherwise idle:
``arl bench probe``'s probe_jitter row). The kernel does those ops pixel by pixel, each
in float32 and in torchvision's order (no fast math, so nothing reassociated or fused):
the images are torchvision's to the bit (tests/probe/test_hue.py), so a fine-tuning is
the same with numba as without. Its two ``% 1`` are ``h - floor(h)``, which is exact,
as fmod and remainder are, for every h they see. Without numba, or for a batch on a
GPU, torchvision's op runs image by image.
"""

from __future__ import annotations

import numpy as np
import torch
from torchvision.transforms.v2 import functional as TF

from arl.compiled import compiled, numba_imports


def shift_hue(image: torch.Tensor, shifts: torch.Tensor) -> torch.Tensor:
    """Float [B, 3, H, W] in [0, 1], each image's hue turned by its shift in [-0.5, 0.5]."""
    if image.device.type == "cpu" and image.dtype == torch.float32 and numba_imports():
        out = torch.empty_like(image)
        _shift(image.detach().numpy(), shifts.to(torch.float32).numpy(), out.numpy())
        return out
    return torch.stack([TF.adjust_hue(img, float(h)) for img, h in zip(image, shifts.tolist())])


def _pixels(x, shifts, out):
    """torchvision's _rgb_to_hsv, ``h.add_(shift).remainder_(1.0)`` and _hsv_to_rgb per pixel."""
    one, zero, two, four, six = np.float32(1.0), np.float32(0.0), np.float32(2.0), np.float32(4.0), np.float32(6.0)
    sixth = np.float32(1.0 / 6.0)
    n, _, height, width = x.shape
    for k in range(n):
        shift = shifts[k]
        for row in range(height):
            for col in range(width):
                r, g, b = x[k, 0, row, col], x[k, 1, row, col], x[k, 2, row, col]
                maxc, minc = max(r, g, b), min(r, g, b)
                eqc = maxc == minc
                spread = maxc - minc
                s = spread / (one if eqc else maxc)
                d = one if eqc else spread
                rc, gc, bc = (maxc - r) / d, (maxc - g) / d, (maxc - b) / d
                neq_r, eq_g = maxc != r, maxc == g
                hg = ((rc + two) - bc) * np.float32(eq_g and neq_r)
                hr = (bc - gc) * np.float32(not neq_r)
                hb = ((gc + four) - rc) * np.float32(neq_r and not eq_g)
                h = (hr + hg + hb) * sixth + one
                h = h - np.floor(h)  # torchvision's fmod(h, 1): h is in [5/6, 2] here
                h = h + shift
                h = h - np.floor(h)  # remainder(h, 1)
                h6 = h * six
                whole = np.floor(h6)
                f = h6 - whole
                sector = int(whole) % 6
                sxf = s * f
                one_minus_s = one - s
                q = min(max((one - sxf) * maxc, zero), one)
                t = min(max((sxf + one_minus_s) * maxc, zero), one)
                p = min(max(one_minus_s * maxc, zero), one)
                if sector == 0:
                    rgb = (maxc, t, p)
                elif sector == 1:
                    rgb = (q, maxc, p)
                elif sector == 2:
                    rgb = (p, maxc, t)
                elif sector == 3:
                    rgb = (p, q, maxc)
                elif sector == 4:
                    rgb = (t, p, maxc)
                else:
                    rgb = (maxc, p, q)
                out[k, 0, row, col], out[k, 1, row, col], out[k, 2, row, col] = rgb


_shift = compiled(_pixels)
