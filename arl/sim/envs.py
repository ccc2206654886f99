"""Gymnasium environments over :class:`arl.sim.world.World`, one id per town.

The observation is a dict of the requested sensors' images plus ``speed`` and
``command``; with ``sensors=[]`` nothing is rendered and a step costs only the
simulation. Labels and infractions go in ``info`` so that collection, probing and
driving read the same ground truth. Importing this module pulls in gymnasium and numpy only
(highway-env is loaded when a town is first built), so ``import arl`` registers the ids
cheaply.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from arl.sim.scene import WEATHER_SETS
from arl.sim.world import COMMANDS, World, check_action

AFFORDANCES = ("pedestrian_hazard", "vehicle_hazard", "red_light", "relative_angle")


class TownEnv(gym.Env):
    """Drive the ego of one town.

    ``weather``: a weather name, a set of ``WEATHER_SETS`` (``"train"``, ``"new"``, ``"all"``:
    one of the set, drawn per episode), or a list. ``sensors``: plugin names of the ``arl.sensors`` group, built with
    ``sensor_params[name]``. An episode ends on a collision (``terminate_on_collision``),
    on reaching the goal, or when the ego is more than ``max_route_distance_m`` off its
    route; it is truncated after ``timeout_s_per_m`` seconds per metre of route (or
    ``max_steps``). Other keywords go to :class:`arl.sim.world.World` (``lookahead_m``:
    how far ahead lies the route point that psi aims at). ``info["affordances"]`` holds
    the four affordances, ``info["labels"]`` them and every other label of the world.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(self, town: str = "town01", traffic: str = "regular", weather="clear_noon",
                 sensors=(), sensor_params: dict | None = None, terminate_on_collision: bool = True,
                 timeout_s_per_m: float = 0.8, max_route_distance_m: float = 30.0,
                 max_steps: int | None = None, render_mode: str | None = None, **world_kwargs):
        from arl.registry import registry

        self.world = World(town, traffic, **world_kwargs)
        self.town, self.traffic = self.world.spec.name, traffic
        if isinstance(weather, str):
            weather = WEATHER_SETS.get(weather, (weather,))
        self.weathers = tuple(weather)
        self.weather = self.weathers[0]
        params = sensor_params or {}
        self.sensor_names = list(sensors)
        self.sensors = {}
        for name in self.sensor_names:
            sensor = registry("sensors").get(name)(**params.get(name, {}))
            sensor.setup(self.world.static)
            self.sensors[name] = sensor
        obs = {name: spaces.Box(0, 255, tuple(s.shape), np.uint8) for name, s in self.sensors.items()}
        obs["speed"] = spaces.Box(0.0, 100.0, (1,), np.float32)  # m/s; the car tops out at 25
        obs["command"] = spaces.Discrete(len(COMMANDS))
        self.observation_space = spaces.Dict(obs)
        self.action_space = spaces.Box(np.array([-1, 0, 0], np.float32), np.array([1, 1, 1], np.float32))
        self.terminate_on_collision = terminate_on_collision
        self.timeout_s_per_m, self.max_route_distance_m = timeout_s_per_m, max_route_distance_m
        self.max_steps, self.render_mode = max_steps, render_mode

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = options or {}
        episode_seed = int(self.np_random.integers(2**31))
        labels = self.world.reset(episode_seed, route=options.get("route"))
        self.weather = options.get("weather") or self.weathers[int(self.np_random.integers(len(self.weathers)))]
        self.steps = 0
        self.time_limit_s = self.timeout_s_per_m * self.world.route.length
        return self._obs(labels), self._info(labels)

    def step(self, action):
        """A non-finite action is an ``ActionError`` (one line naming the value), never clipped."""
        a = np.clip(check_action(action).astype(np.float32), self.action_space.low, self.action_space.high)
        labels = self.world.step(a)
        self.steps += 1
        terminated = bool(labels["route_completed"]
                          or (self.terminate_on_collision and labels["collision"])
                          or labels["distance_from_route"] > self.max_route_distance_m)
        truncated = bool(labels["time_s"] > self.time_limit_s
                         or (self.max_steps is not None and self.steps >= self.max_steps))
        reward = float(labels["route_progress"] - self._progress)
        return self._obs(labels), reward, terminated, truncated, self._info(labels)

    def expert_action(self) -> np.ndarray:
        return self.world.expert_action()

    def random_action(self) -> np.ndarray:
        return self.world.random_action()

    def render(self):
        if not self.sensors:
            return None
        return self._images()[self.sensor_names[0]]

    def _images(self) -> dict:
        if not self.sensors:
            return {}
        frame = self.world.frame_state()
        return {name: s.render(frame, self.weather) for name, s in self.sensors.items()}

    def _obs(self, labels) -> dict:
        self._progress = labels["route_progress"]
        obs = self._images()
        obs["speed"] = np.array([labels["speed"]], np.float32)
        obs["command"] = COMMANDS.index(labels["command"])
        return obs

    def _info(self, labels) -> dict:
        return {
            "affordances": {k: labels[k] for k in AFFORDANCES},
            "labels": labels,
            "infractions": self.world.infractions,
            "weather": self.weather,
            "town": self.town,
        }


def env_id(town: str) -> str:
    return f"arl/{town[:1].upper()}{town[1:]}-v0"


def register_envs() -> None:
    """``arl/Town01-v0``, ``arl/Town02-v0`` and one id per installed town plugin."""
    names = {"town01", "town02"}
    from arl.registry import PluginError, registry

    try:
        names |= set(registry("towns").names())
    except PluginError:  # a town registered twice must not break `import arl`; it fails on use
        pass
    for name in sorted(names):
        if env_id(name) not in gym.registry:
            gym.register(env_id(name), entry_point="arl.sim.envs:TownEnv", kwargs={"town": name})
