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

from arl.config import ConfigError
from arl.registry import PluginError, registry
from arl.sim.scene import weather_set
from arl.sim.sensor import build_sensor, check_image
from arl.sim.world import World, check_action
from arl.words import AFFORDANCES, COMMANDS

RESET_OPTIONS = ("route", "weather")


class TownEnv(gym.Env):
    """Drive the ego of one town.

    ``weather``: a weather name, a set of ``WEATHER_SETS`` (``"train"``, ``"new"``, ``"all"``:
    one of the set, drawn per episode), or a list. ``sensors``: plugin names of the ``arl.sensors`` group, built with
    ``sensor_params[name]`` (arl.sim.sensor); every image is checked against what its
    sensor declares. An episode ends on a collision (``terminate_on_collision``),
    on reaching the goal, or when the ego is more than ``max_route_distance_m`` off its
    route; it is truncated after ``timeout_s_per_m`` seconds per metre of route (or
    ``max_steps``). Other keywords go to :class:`arl.sim.world.World` (``lookahead_m``:
    how far ahead lies the route point that psi aims at; ``expert``: the expert's
    human-like delays and steering noise, off unless given). ``info["affordances"]`` holds
    the four affordances, ``info["labels"]`` them and every other label of the world.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(self, town: str = "town01", traffic: str = "regular", weather="clear_noon",
                 sensors=(), sensor_params: dict | None = None, terminate_on_collision: bool = True,
                 timeout_s_per_m: float = 0.8, max_route_distance_m: float = 30.0,
                 max_steps: int | None = None, render_mode: str | None = None, **world_kwargs):
        self.weathers = weather_set(weather)
        self.weather = self.weathers[0]
        self.world = World(town, traffic, **world_kwargs)
        self.town, self.traffic = self.world.spec.name, traffic
        params = sensor_params or {}
        self.sensor_names = list(sensors)
        self.sensors, self.sensor_specs = {}, {}
        for name in self.sensor_names:
            sensor, spec = build_sensor(name, params.get(name))
            sensor.setup(self.world.static)
            self.sensors[name], self.sensor_specs[name] = sensor, spec
        obs = {name: _space(spec) for name, spec in self.sensor_specs.items()}
        obs["speed"] = spaces.Box(0.0, 100.0, (1,), np.float32)  # m/s; the car tops out at 25
        obs["command"] = spaces.Discrete(len(COMMANDS))
        self.observation_space = spaces.Dict(obs)
        self.action_space = spaces.Box(np.array([-1, 0, 0], np.float32), np.array([1, 1, 1], np.float32))
        self.terminate_on_collision = terminate_on_collision
        self.timeout_s_per_m, self.max_route_distance_m = timeout_s_per_m, max_route_distance_m
        self.max_steps, self.render_mode = max_steps, render_mode

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """``options``: ``route`` (start lane, start s, goal lane), ``weather`` (one name);
        both are checked before anything changes, so a refused reset (a ConfigError naming
        the value) leaves the env as it was, ready for the next."""
        options = dict(options or {})
        unknown = sorted(set(options) - set(RESET_OPTIONS))
        if unknown:
            raise ConfigError(f"options: unknown key {unknown[0]!r}; keys: {', '.join(RESET_OPTIONS)}")
        route = self.world.check_route(options.get("route"), 'options["route"]')
        weather = options.get("weather")
        if weather is not None:
            weather = weather_set(weather, 'options["weather"]', one=True)[0]
        super().reset(seed=seed)
        episode_seed = int(self.np_random.integers(2**31))
        labels = self.world.reset(episode_seed, route=route)
        self.weather = weather or self.weathers[int(self.np_random.integers(len(self.weathers)))]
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
        images = {name: s.render(frame, self.weather) for name, s in self.sensors.items()}
        for name, image in images.items():
            check_image(self.sensor_specs[name], image)
        return images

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


def _space(spec) -> spaces.Box:
    dtype = np.dtype(spec.dtype)
    if dtype.kind in "ui":
        return spaces.Box(np.iinfo(dtype).min, np.iinfo(dtype).max, spec.shape, dtype)
    return spaces.Box(-np.inf, np.inf, spec.shape, dtype)


def env_id(town: str) -> str:
    return f"arl/{town[:1].upper()}{town[1:]}-v0"


def register_envs() -> None:
    """One id per installed town plugin: ``arl/Town01-v0``, ``arl/Town02-v0``, ...

    Without gymnasium's passive checker: it takes a first reset that raises (a refused
    option) as done and fails the next step; tests/sim runs ``check_env`` on the envs."""
    try:
        names = registry("towns").names()
    except PluginError:  # a town registered twice must not break `import arl`; it fails on use
        names = []
    for name in names:
        if env_id(name) not in gym.registry:
            gym.register(env_id(name), entry_point="arl.sim.envs:TownEnv", kwargs={"town": name},
                         disable_env_checker=True)
