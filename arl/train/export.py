"""The encoder a run hands the later stages: ``encoder.pt`` (its ``state_dict``, loadable
with ``torch.load(..., weights_only=True)``) beside ``encoder.yaml`` (its kind and
parameters, so that :func:`arl.nn.load.load_encoder` can rebuild it)."""

from __future__ import annotations

from pathlib import Path

import torch
from omegaconf import OmegaConf

from arl.atomic import save_torch
from arl.config import to_kwargs


def save_encoder(encoder: torch.nn.Module, section, run_dir: Path) -> Path:
    path = run_dir / "encoder.pt"
    save_torch({k: v.detach().cpu().contiguous() for k, v in encoder.state_dict().items()}, path)
    (run_dir / "encoder.yaml").write_text(OmegaConf.to_yaml(OmegaConf.create(to_kwargs(section))))
    return path
