"""What a driving agent is: the interface ``arl-drive`` and the training callback use.

An agent is a plugin of the ``arl.agents`` entry-point group, built as ``cls(**params)``
from the ``agent`` config section. It provides:

- ``sensors``: the sensor names (``arl.sensors`` plugins) it needs rendered; empty for
  an agent that reads ground truth, so that a benchmark costs no rendering.
- ``reset()``: forget the last episode (controller integrals, say).
- ``act(obs, info) -> np.ndarray[3]``: (steer, throttle, brake) for this frame, from
  the env's observation (images by sensor name, ``speed`` m/s, ``command`` index) and
  its ``info`` (ground truth: only ground-truth agents may read it).
- optionally ``last_affordances``: the affordances behind the last action, which the
  video strip shows beside the true ones.
- optionally, for the benchmark's lockstep of several cars (``batch``), a camera agent
  that keeps its model's answers in ``answer`` (a ``LastAnswer``) provides
  ``answers(observations) -> list``, the answer to each frame from one forward pass
  over all of them (as the per-frame path computes one), and ``slot()``, another car
  driven by the same model with its own per-episode state (controller, kept answer).

Agents are built in each worker process, so their parameters must be plain config
values (paths, numbers), never live objects.
"""

from __future__ import annotations

import math
from typing import Protocol, runtime_checkable

import numpy as np

from arl.config import build_plugin


@runtime_checkable
class Agent(Protocol):
    sensors: list[str]

    def reset(self) -> None: ...

    def act(self, obs: dict, info: dict) -> np.ndarray: ...


class AgentError(ValueError):
    """An agent that cannot drive on; the message names the agent and the value."""


def require_finite(values: dict, agent: str, source: str) -> None:
    """An agent whose model predicts NaN (a diverged checkpoint, say) stops with one line,
    rather than hand the car a NaN, which would drive it on full lock."""
    bad = [f"{k}={float(v)}" for k, v in values.items() if not math.isfinite(float(v))]
    if bad:
        raise AgentError(f"agent {agent}: {source} predicted {', '.join(bad)}, not a finite number; "
                         f"it cannot drive on that")


class LastAnswer:
    """A camera model's answer to the last (picture, speed, command) it saw, kept: a car
    standing in an empty street sees the same picture frame after frame (in a standing
    learned car's empty-traffic episode under clear noon, 1,492 of 1,500 frames; drawn
    rain changes every picture), and the same input gives the same answer, so the forward
    pass is skipped and the drive is the same to the bit."""

    def __init__(self, sensor: str):
        self.sensor = sensor
        self.reset()

    def reset(self) -> None:
        self.key, self.value = None, None

    def key_of(self, obs: dict) -> tuple:
        return obs[self.sensor].tobytes(), np.asarray(obs["speed"]).tobytes(), int(obs["command"])

    def holds(self, obs: dict) -> bool:
        return self.key_of(obs) == self.key

    def put(self, obs: dict, value) -> None:
        self.key, self.value = self.key_of(obs), value

    def get(self, obs: dict, answer):
        """``answer()`` unless ``obs`` holds the input of the last call."""
        if not self.holds(obs):
            self.put(obs, answer())
        return self.value


def answer_all(agents: list, observations: list[dict]) -> None:
    """Give each agent (``slot()``s of one agent) its answer to its frame, from one forward
    pass over all the frames: its ``act`` then finds the answer kept."""
    for agent, obs, value in zip(agents, observations, agents[0].answers(observations)):
        agent.answer.put(obs, value)


def build_agent(section) -> Agent:
    return build_plugin("agents", section)
