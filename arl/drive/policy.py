"""Driving with a live objective that predicts actions (BC): what the end_to_end agent
plugin drives with, and what the training callback puts on the road."""

from __future__ import annotations

import copy

import numpy as np
import torch

from arl.drive.agent import LastAnswer, require_finite
from arl.drive.batch import BatchOfOnes
from arl.sim.sensor import CENTRAL
from arl.words import ACTION_KEYS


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

    def slot(self) -> "PolicyAgent":
        """Another car on the same network, with its own kept answer (arl.drive.agent)."""
        twin = copy.copy(self)
        twin.answer = LastAnswer(CENTRAL)
        return twin

    def act(self, obs: dict, info: dict) -> np.ndarray:
        return self.answer.get(obs, lambda: self.action(obs)).copy()

    def action(self, obs: dict) -> np.ndarray:
        return self.answers([obs])[0]

    @torch.no_grad()
    def answers(self, observations: list[dict]) -> list[np.ndarray]:
        """The action of each frame, from one forward pass (arl.drive.batch.BatchOfOnes)."""
        obj = self.objective
        device = next(obj.parameters()).device
        image = torch.from_numpy(np.stack([o[CENTRAL] for o in observations])).permute(0, 3, 1, 2).to(device)
        speed = torch.as_tensor(np.array([np.asarray(o["speed"], np.float32).reshape(-1)[0] for o in observations]),
                                device=device)
        command = torch.tensor([int(o["command"]) for o in observations], device=device)
        with BatchOfOnes():
            actions = obj.action_head(obj.encoder(image, speed, command)).float().cpu().numpy()
        for action in actions:
            require_finite(dict(zip(ACTION_KEYS, action)), "end_to_end", self.source)
        return list(np.clip(actions, [-1, 0, 0], [1, 1, 1]).astype(np.float32))
