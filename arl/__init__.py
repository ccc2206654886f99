"""arl: action-based representation learning for autonomous driving."""

__version__ = "0.1.0"

from arl.sim.envs import register_envs as _register_envs; _register_envs()  # noqa: E702  gym ids arl/Town01-v0, ...
