"""Closed-loop driving during training: a short benchmark every N steps.

Offline losses say little about how a policy drives (small errors compound on the
road), so a model that can drive (an objective with an ``action_head``: BC, or a
fine-tuned driver) is put on a few fixed routes every ``every_n_steps`` and the success
rate and infractions go to the trainer's loggers under ``drive/``. Episodes run in the
training process, one after another, with the module in eval mode; routes can be cut
to ``max_route_m`` (and episodes to ``max_steps``) so that a check costs seconds.
"""

from __future__ import annotations

import logging

import lightning as L

from arl.config import ConfigError
from arl.drive.benchmark import Condition, check_condition
from arl.drive.episode import make_env, run_episode
from arl.drive.policy import PolicyAgent
from arl.drive.results import summarise
from arl.drive.routes import route_spec, select_routes

log = logging.getLogger("arl.drive")


class DrivingEvalCallback(L.Callback):
    def __init__(self, every_n_steps: int = 5000, routes: int = 3, town: str = "town01", traffic: str = "regular",
                 weather: str = "train", max_route_m: float | None = 150.0, max_steps: int | None = None,
                 seed: int = 0):
        if every_n_steps < 1:
            raise ConfigError(f"callbacks.driving.every_n_steps: must be at least 1, not {every_n_steps}")
        self.every_n_steps = every_n_steps
        self.condition = Condition(agent={}, town=town, traffic=traffic, weather=weather,
                                   routes=select_routes(town, routes), seed=seed, max_route_m=max_route_m,
                                   max_steps=max_steps, weathers_per_route="one")
        self.env = None
        self.history: list[dict] = []

    def on_fit_start(self, trainer, pl_module) -> None:
        if not hasattr(pl_module, "action_head"):
            raise ConfigError(f"callbacks.driving: objective {type(pl_module).__name__} predicts no actions and "
                              f"cannot drive; use it with objective=bc (or leave callbacks=default)")

        check_condition(self.condition)

    def on_train_batch_end(self, trainer, pl_module, outputs, batch, batch_idx) -> None:
        step = trainer.global_step
        if step % self.every_n_steps or not trainer.is_global_zero:
            return
        metrics = self.evaluate(pl_module)
        metrics = {f"drive/{k}": float(v) for k, v in metrics.items()}
        for logger in trainer.loggers:
            logger.log_metrics(metrics, step=step)
        self.history.append({"step": step, **metrics})
        log.info("step %d: driving success %.0f %%, red lights %.0f %%", step, metrics["drive/success_rate"],
                 metrics["drive/red_light_rate"])

    def evaluate(self, pl_module) -> dict:
        t = self.condition
        if self.env is None:
            self.env = make_env(t.town, t.traffic, PolicyAgent.sensors, t.max_steps)
        agent = PolicyAgent(pl_module)
        was_training = pl_module.training
        pl_module.eval()
        try:
            episodes = [run_episode(self.env, agent, t.town, t.traffic, r, route_spec(t.town, r, t.max_route_m),
                                    weather, seed, k) for r, k, weather, seed in t.episodes()]
        finally:
            pl_module.train(was_training)
        res = summarise(episodes, {})
        return {"success_rate": res["success_rate"], "red_light_rate": res["red_light_rate"],
                "route_completion": res["route_completion"], "timeouts": res["timeouts"],
                "off_route": res["off_route"], **{f"collisions_{k}": v for k, v in res["collisions"].items()}}
