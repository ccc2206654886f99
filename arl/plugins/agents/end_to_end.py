"""The CILRS-style baseline: a behaviour-cloning network drives the car directly."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from arl.config import ConfigError, build_plugin
from arl.drive.policy import PolicyAgent
from arl.nn.threads import torch_threads
from arl.probe.model import SPEC


def load_driving_objective(run_dir: str | Path):
    """The trained objective of an ``arl-train objective=bc`` run, in eval mode.

    Only an objective with an ``action_head`` can drive; anything else is refused with
    one line naming what the checkpoint holds."""
    path = Path(run_dir)
    ckpt_path = path if path.is_file() else path / "checkpoints" / "last.ckpt"
    if path.is_dir() and (path / SPEC).exists():
        raise ConfigError(f"model_ckpt: {path} is an arl-probe run (an affordance model); agent=end_to_end "
                          f"expects an arl-train objective=bc run (use agent=affordances affordances=model)")
    if not ckpt_path.exists():
        raise ConfigError(f"model_ckpt: {ckpt_path} does not exist (expected an arl-train run folder "
                          f"with checkpoints/last.ckpt)")
    try:
        ckpt = torch.load(ckpt_path, map_location="cpu", weights_only=True)
    except Exception as exc:  # any unpickling failure: not a checkpoint we wrote
        raise ConfigError(f"model_ckpt: {ckpt_path} is not a Lightning checkpoint ({type(exc).__name__})") from None
    cfg = ckpt.get("arl_config") if isinstance(ckpt, dict) else None
    if not cfg or "objective" not in cfg or "encoder" not in cfg:
        raise ConfigError(f"model_ckpt: {ckpt_path} has no arl_config (not written by arl-train); "
                          f"expected an arl-train objective=bc checkpoint")
    name = cfg["objective"].get("name")
    encoder = build_plugin("encoders", cfg["encoder"])
    objective = build_plugin("objectives", cfg["objective"], encoder)
    if not hasattr(objective, "action_head"):
        raise ConfigError(f"model_ckpt: {ckpt_path} is an arl-train objective={name} checkpoint, which predicts "
                          f"no actions; expected objective=bc (behaviour cloning)")
    objective.load_state_dict(ckpt["state_dict"])
    return objective.eval()


class EndToEndAgent(PolicyAgent):
    """CILRS-style baseline: a BC network drives directly (``model_ckpt``: an arl-train bc run)."""

    def __init__(self, model_ckpt: str | None = None, threads: int = 1):
        if not model_ckpt:
            raise ConfigError("model_ckpt: agent=end_to_end needs an arl-train objective=bc run folder")
        self.threads = threads
        super().__init__(load_driving_objective(model_ckpt), f"the model {model_ckpt}")

    def answers(self, observations: list[dict]) -> list[np.ndarray]:
        """A forward pass on ``threads`` threads (a frame or a few: more would only wait on
        each other), the process's own count restored after it."""
        with torch_threads(self.threads):
            return super().answers(observations)
