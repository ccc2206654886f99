"""Driving with a live objective that predicts actions (BC): what the end_to_end agent
plugin drives with, and what the training callback puts on the road."""

from __future__ import annotations

import numpy as np
import torch

from arl.sim.sensor import CENTRAL


class PolicyAgent:
    """Drives with a live objective that has an ``action_head`` (BC): central camera,
    speed and command in, (steer, throttle, brake) out."""

    sensors = [CENTRAL]
    last_affordances = None

    def __init__(self, objective):
        self.objective = objective

    def reset(self) -> None:
        pass

    @torch.no_grad()
    def act(self, obs: dict, info: dict) -> np.ndarray:
        obj = self.objective
        device = next(obj.parameters()).device
        image = torch.from_numpy(np.ascontiguousarray(obs[CENTRAL])).permute(2, 0, 1)[None].to(device)
        speed = torch.as_tensor(np.asarray(obs["speed"], np.float32).reshape(1), device=device)
        command = torch.tensor([int(obs["command"])], device=device)
        action = obj.action_head(obj.encoder(image, speed, command))[0].float().cpu().numpy()
        return np.clip(action, [-1, 0, 0], [1, 1, 1]).astype(np.float32)
