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

Agents are built in each worker process, so their parameters must be plain config
values (paths, numbers), never live objects.
"""

from __future__ import annotations

import math
from typing import Protocol, runtime_checkable

import numpy as np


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


def build_agent(section) -> Agent:
    from arl.config import build_plugin

    return build_plugin("agents", section)
