"""The two baselines that train nothing and only export an encoder.

Making them objectives means every later stage (probe, drive, report) receives an
``encoder.pt`` from ``arl-train`` whatever the pre-training was.
"""

from __future__ import annotations

from arl.objectives.module import Objective


class NoPretraining(Objective):
    """No pre-training: the encoder at its seeded random initialisation."""

    trains = False


class ImageNet(Objective):
    """ImageNet: the encoder's trunk with torchvision's ImageNet weights (read from the local cache)."""

    trains = False

    def __init__(self, encoder, **optim):
        load = getattr(encoder, "load_imagenet", None)
        if load is None:
            raise ValueError(f"objective=imagenet: encoder '{type(encoder).__name__}' has no ImageNet weights; "
                             "use encoder=resnet34")
        load()
        super().__init__(encoder, **optim)
