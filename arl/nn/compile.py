"""``torch.compile`` for training: the encoder's image trunk, where the time goes.

Every objective reaches the trunk through ``Encoder.feature_maps`` (``image_features``,
``encode`` and ST-DIM's local maps all call it), so compiling that one method speeds up
all of them, built-in or plugin, and leaves the module, its ``state_dict`` and the
exported ``encoder.pt`` exactly as they were. Shapes are fixed in training (batch x 3 x
88 x 200), so it compiles once; the heads are small and stay eager.
"""

from __future__ import annotations

import torch

from arl.config import ConfigError

MODES = ("default", "reduce-overhead", "max-autotune", "max-autotune-no-cudagraphs")


def compile_mode(value) -> str | None:
    """``compile`` of the config: false (off), true (torch's default mode) or a mode name."""
    if value is False or value is None:
        return None
    if value is True:
        return "default"
    if value in MODES:
        return value
    raise ConfigError(f"compile: '{value}' is not one of false, true, {', '.join(MODES)}")


def compile_encoder(encoder: torch.nn.Module, mode: str) -> torch.nn.Module:
    """Replaces ``encoder.feature_maps`` by its compiled version (once)."""
    if not getattr(encoder, "_arl_compiled", False):
        encoder.feature_maps = torch.compile(encoder.feature_maps, mode=mode)
        encoder._arl_compiled = True
    return encoder
