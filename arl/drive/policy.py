"""Driving with a live objective that predicts actions (BC): what the end_to_end agent
plugin drives with, and what the training callback puts on the road."""

from __future__ import annotations

import numpy as np
import torch

from arl.drive.agent import LastAnswer, require_finite
from arl.sim.sensor import CENTRAL
from arl.sim.world import ACTION_KEYS


class PolicyAgent:
    """Drives with a live objective that has an ``action_head`` (BC): central camera,
    speed and command in, (steer, throttle, brake) out; ``source`` names the model in
    the one line that stops a drive on a NaN action."""

    sensors = [CENTRAL]
    last_affordances = None

    def __init__(self, objective, source: str = "the objective being trained"):
        self.objective, self.source = objective, source
        self.answer = LastAnswer(CENTRAL)

    def reset(self) -> None:
        self.answer.reset()

    def act(self, obs: dict, info: dict) -> np.ndarray:
        return self.answer.get(obs, lambda: self.action(obs)).copy()

    @torch.no_grad()
    def action(self, obs: dict) -> np.ndarray:
        obj = self.objective
        device = next(obj.parameters()).device
        image = torch.from_numpy(np.ascontiguousarray(obs[CENTRAL])).permute(2, 0, 1)[None].to(device)
        speed = torch.as_tensor(np.asarray(obs["speed"], np.float32).reshape(1), device=device)
        command = torch.tensor([int(obs["command"])], device=device)
        action = obj.action_head(obj.encoder(image, speed, command))[0].float().cpu().numpy()
        require_finite(dict(zip(ACTION_KEYS, action)), "end_to_end", self.source)
        return np.clip(action, [-1, 0, 0], [1, 1, 1]).astype(np.float32)
