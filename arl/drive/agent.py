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
import torch
from torch.nn import functional as F
from torch.overrides import TorchFunctionMode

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


class BatchOfOnes(TorchFunctionMode):
    """A forward pass over a batch that gives each frame the bits a batch of one gives it,
    so that a lockstep of cars drives as each would alone. Torch on the CPU computes the
    same numbers by different sums for different batch sizes: a matrix product sums in
    another order for one row than for many, and a convolution that ATen runs with its
    native kernel for one small frame it runs with oneDNN for a batch. So those run frame
    by frame here, as a batch of one runs them; the convolutions that ATen gives oneDNN
    for one frame too run batched, oneDNN's sums per output pixel not depending on the
    batch (tests/drive/test_batched.py checks the encoders, frame for frame)."""

    def __torch_function__(self, func, types, args=(), kwargs=None):
        kwargs = kwargs or {}
        if (func is F.linear and args[0].dim() == 2 or func is F.conv2d and not _onednn_for_one(*args, **kwargs)) \
                and args[0].shape[0] > 1:
            return torch.cat([func(frame, *args[1:], **kwargs) for frame in args[0].split(1)])
        return func(*args, **kwargs)


def _onednn_for_one(input, weight, bias=None, stride=1, padding=0, dilation=1, groups=1) -> bool:
    """Whether ATen convolves one frame of ``input`` with oneDNN (a padding by name, or a
    torch without the private selector, taken as not: frame by frame is exact, only slower)."""
    def pair(v):
        return list(v) if isinstance(v, (tuple, list)) else [v, v]

    if isinstance(padding, str) or not hasattr(torch._C, "_select_conv_backend"):
        return False
    backend = torch._C._select_conv_backend(input[:1], weight, bias, pair(stride), pair(padding), pair(dilation),
                                            False, [0, 0], groups)
    return backend == torch._C._ConvBackend.Mkldnn


def build_agent(section) -> Agent:
    return build_plugin("agents", section)
