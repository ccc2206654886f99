"""Attention maps as in the paper's Fig. 4: where an encoder's features are strong.

Mean absolute activation over the channels of one stage (the paper: ResNet's third),
normalised by its maximum, upsampled to the image and overlaid in a colour map.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from torch.nn import functional as F

from arl.config import ConfigError
from arl.data.datamodule import ShardDataModule
from arl.nn.load import load_encoder
from arl.probe.run import describe_encoder
from arl.progress import bar
from arl.report.probes import row_label


def attention(encoder, images: torch.Tensor, stage: str = "layer3") -> torch.Tensor:
    """[B, H, W] in [0, 1] for uint8 images [B, 3, H, W]."""
    with torch.no_grad():
        maps = encoder.eval().feature_maps(images)
        if stage not in maps:
            raise ConfigError(f"stage: the encoder has no stage '{stage}'; stages: {', '.join(maps)}")
        a = maps[stage].abs().mean(1, keepdim=True)
        a = a / a.flatten(1).max(1).values.clamp(min=1e-12).view(-1, 1, 1, 1)
        return F.interpolate(a, size=images.shape[-2:], mode="bilinear", align_corners=False)[:, 0]


def pick_frames(data: str, n: int, progress: bool | None = False) -> dict:
    """``n`` central frames spread evenly over the dataset (file order)."""
    dm = ShardDataModule(data, batch_size=256, num_workers=0, shuffle_buffer=0)
    dm.setup()
    stream = dm.stream(data, shuffle=False, drop_last=False)
    batches = list(bar(stream, total=stream.epoch_batches(), desc=f"frames of {Path(data).name}", unit="batch",
                       enabled=progress))
    images = torch.cat([b["image"] for b in batches])
    keys = [k for b in batches for k in b["key"]]
    idx = np.linspace(0, len(keys) - 1, n).round().astype(int)
    return {"image": images[idx], "key": [keys[i] for i in idx]}


def sheet(encoder_ckpts: list[str], data: str, out: str, frames: int = 6, stage: str = "layer3",
          labels: list[str] | None = None, cmap: str = "inferno", alpha: float = 0.55,
          progress: bool | None = False) -> Path:
    """One row of input frames, then one row of overlays per encoder; written as PNG."""
    import matplotlib  # lazy: matplotlib, only when a sheet is drawn
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    picked = pick_frames(data, frames, progress)
    rgb = picked["image"].permute(0, 2, 3, 1).numpy()
    labels = labels or [_label(p) for p in encoder_ckpts]
    fig, axes = plt.subplots(len(encoder_ckpts) + 1, frames, figsize=(2.6 * frames, 1.3 * (len(encoder_ckpts) + 1)),
                             squeeze=False)
    colour = plt.get_cmap(cmap)
    for j in range(frames):
        axes[0, j].imshow(rgb[j])
        axes[0, j].set_title(picked["key"][j], fontsize=7)
    for i, ckpt in enumerate(bar(encoder_ckpts, desc="attention maps", unit="encoder", enabled=progress), 1):
        att = attention(load_encoder(ckpt), picked["image"], stage).numpy()
        for j in range(frames):
            heat = colour(att[j])[..., :3]
            axes[i, j].imshow((1 - alpha) * rgb[j] / 255.0 + alpha * heat)
        axes[i, 0].set_ylabel(labels[i - 1], fontsize=8)
    for ax in axes.flat:
        ax.set_xticks([])
        ax.set_yticks([])
    axes[0, 0].set_ylabel("input", fontsize=8)
    fig.suptitle(f"mean |activation| of {stage}, normalised per image", fontsize=9)
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def _label(ckpt: str) -> str:
    return row_label(describe_encoder(ckpt)["label"])
