"""The paper's driver: affordances (predicted, or ground truth) into the PID controller."""

from __future__ import annotations

import copy

import numpy as np
from omegaconf import OmegaConf

from arl.config import ConfigError, accepted_parameters, check_keys, check_types, conf_dir
from arl.drive.agent import LastAnswer, require_finite
from arl.drive.batch import BatchOfOnes
from arl.drive.controller import NEEDED, AffordanceController
from arl.probe.model import AffordanceModel
from arl.sim.sensor import CENTRAL

SOURCES = ("ground_truth", "model")


def controller_config() -> dict:
    """The committed controller (conf/agent/affordances.yaml) with its source unset: what
    the tools that drive outside arl-drive (psi_sensitivity, drive_diagnosis) start from."""
    agent = OmegaConf.to_container(OmegaConf.load(f"{conf_dir()}/agent/affordances.yaml"))
    agent.pop("affordances"), agent.pop("model_ckpt")
    return agent


class AffordanceAgent:
    """The paper's PID controller on affordances: predicted, or the ground truth.

    ``affordances``: ``ground_truth`` reads info["affordances"] (no camera needed);
    ``model`` predicts them from the central camera with the arl-probe run ``model_ckpt``,
    which must have probed the four the controller reads (``NEEDED``; more are fine).
    The remaining parameters are the controller's (see AffordanceController)."""

    def __init__(self, lateral: dict, longitudinal: dict, affordances: str = "ground_truth",
                 model_ckpt: str | None = None, **controller):
        check_keys(controller, accepted_parameters(AffordanceController) - {"lateral", "longitudinal"}, "agent.")
        check_types(AffordanceController, controller, "agent.")
        if affordances not in SOURCES:
            raise ConfigError(f"affordances: '{affordances}' is not one of {', '.join(SOURCES)}")
        self.model, self.model_ckpt = None, model_ckpt
        if affordances == "model":
            if not model_ckpt:
                raise ConfigError("model_ckpt: affordances=model needs an arl-probe run folder")

            self.model = AffordanceModel.load(model_ckpt)
            probed = [a.name for a in self.model.affordances]
            lacking = [n for n in NEEDED if n not in probed]
            if lacking:
                raise ConfigError(f"model_ckpt: {model_ckpt} probed {', '.join(probed)}; the controller "
                                  f"also needs {', '.join(lacking)} (probe with every one of {', '.join(NEEDED)})")
        self.sensors = [CENTRAL] if self.model is not None else []
        self.controller = AffordanceController(lateral, longitudinal, **controller)
        self.last_affordances: dict | None = None
        self.answer = LastAnswer(CENTRAL)

    def reset(self) -> None:
        self.controller.reset()
        self.answer.reset()

    def slot(self) -> "AffordanceAgent":
        """Another car on the same model: its own controller and kept answer (arl.drive.agent)."""
        twin = copy.copy(self)
        twin.controller, twin.answer, twin.last_affordances = copy.deepcopy(self.controller), LastAnswer(CENTRAL), None
        twin.reset()
        return twin

    def affordances(self, obs: dict, info: dict) -> dict:
        if self.model is None:
            return info["affordances"]
        return dict(self.answer.get(obs, lambda: self.predict(obs)))

    def predict(self, obs: dict) -> dict:
        return self.answers([obs])[0]

    def answers(self, observations: list[dict]) -> list[dict]:
        """The affordances of each frame, from one forward pass (arl.drive.batch.BatchOfOnes)."""
        with BatchOfOnes():
            out = self.model.predict(np.stack([o[CENTRAL] for o in observations]),
                                     np.array([np.asarray(o["speed"], np.float32).reshape(-1)[0]
                                               for o in observations]),
                                     np.array([o["command"] for o in observations]))
        answers = [{k: v[i].item() for k, v in out.items()} for i in range(len(observations))]
        for predicted in answers:
            require_finite(predicted, "affordances", f"the model {self.model_ckpt}")
        return answers

    def act(self, obs: dict, info: dict) -> np.ndarray:
        self.last_affordances = self.affordances(obs, info)
        return self.controller.act(self.last_affordances, float(np.asarray(obs["speed"]).reshape(-1)[0]))
