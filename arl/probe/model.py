"""The affordance model: an encoder with one head per affordance, saved as one unit.

``arl-probe`` writes it (``affordance_model.pt`` + ``affordance_model.yaml``) and the
driving agent loads it, so a probe run folder is everything a driver needs.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
import yaml
from torch import nn

from arl.atomic import save_torch
from arl.config import ConfigError, build_plugin
from arl.registry import PluginError, registry
from arl.schema.probe import check_inputs
from arl.words import COMMANDS, PROBE_MODES

WEIGHTS, SPEC = "affordance_model.pt", "affordance_model.yaml"
# INPUTS, what the heads see: the encoder's z of image, speed and command (the paper); the
# image features alone (a control: how much of a score the measurements give away); or z
# with the speed held at 0, so image and command only (a control for stops learnt from the
# car's own speed, which can hold a fine-tuned car at its spawn point); or, classes_on_image,
# the class heads (hazards, red light) on the image features and the regression heads
# (relative_angle, which needs the command at a junction) on z: a stop head then cannot
# read a stop from the speed or the command (fine-tuning only: a linear probe has both
# controls already, inputs=image and inputs=joint)


def affordances_by_name(names) -> list:
    """The affordance plugins of these names; one named otherwise is refused (heads,
    metrics and saved models go by the name)."""
    out = []
    for name in names:
        aff = registry("affordances").get(name)
        if getattr(aff, "name", None) != name:
            raise PluginError(f"{registry('affordances').origin(name)}: is named '{getattr(aff, 'name', None)}'; "
                              f"an affordance's name must be its registered name")
        out.append(aff)
    return out


def on_image(affordance, inputs: str) -> bool:
    """Whether this affordance's head sees the image features rather than z."""
    return inputs == "image" or (inputs == "classes_on_image" and affordance.kind in ("binary", "classes"))


def heads_input(encoder: nn.Module, inputs: str, image, speed, command, return_image_features: bool = False):
    """What the heads of an ``inputs`` model see; ``image`` never looks at speed or command,
    ``no_speed`` never at speed (a constant speed input leaves the heads nothing of it),
    ``classes_on_image`` gives both z and the image features ({"z": ..., "image": ...},
    each head takes its own). ``return_image_features`` adds the pooled image features of
    the same trunk pass (for fine-tuning's speed branch, which must not see the speed it
    predicts)."""
    if inputs == "image":
        feat = encoder.image_features(image)
        return (feat, feat) if return_image_features else feat
    if inputs == "no_speed":
        speed = torch.zeros_like(speed, dtype=torch.float32)
    if inputs == "classes_on_image":
        z, feat = encoder.encode(image, speed, command, True)
        both = {"z": z, "image": feat}
        return (both, feat) if return_image_features else both
    return encoder.encode(image, speed, command, return_image_features)


class AffordanceModel(nn.Module):
    """Encoder -> z (or, with ``inputs="image"``, its image features) -> one head per
    affordance (linear probe or the fine-tuning MLP)."""

    def __init__(self, encoder: nn.Module, encoder_spec: dict, affordances: list, mode: str, inputs: str = "joint"):
        super().__init__()
        if mode not in PROBE_MODES:
            raise ConfigError(f"mode: '{mode}' is not one of {', '.join(PROBE_MODES)}")
        self.encoder, self.encoder_spec, self.mode = encoder, dict(encoder_spec), mode
        self.inputs = check_inputs(inputs, mode)
        self.affordances = list(affordances)
        self.sees_image = {a.name: on_image(a, inputs) for a in self.affordances}
        self.heads = nn.ModuleDict({a.name: a.head(encoder.image_dim if self.sees_image[a.name] else encoder.out_dim,
                                                   mode) for a in self.affordances})
        if inputs == "image":  # the measurement branches take no part: nothing trains them (DDP wants to know)
            encoder.measurement_parameters_requires_grad_(False)

    def forward_features(self, z) -> dict[str, torch.Tensor]:
        """``z``: what ``heads_input`` gave, one tensor or, for ``classes_on_image``, both."""
        if isinstance(z, dict):
            return {name: head(z["image" if self.sees_image[name] else "z"]) for name, head in self.heads.items()}
        return {name: head(z) for name, head in self.heads.items()}

    def forward(self, image, speed, command) -> dict[str, torch.Tensor]:
        return self.forward_features(heads_input(self.encoder, self.inputs, image, speed, command))

    @torch.no_grad()
    def predict(self, images: np.ndarray, speed: np.ndarray, command: np.ndarray) -> dict[str, np.ndarray]:
        """Camera images uint8 [B, 88, 200, 3] RGB, speed m/s, command index -> per affordance
        0/1 (binary) or the value (regression)."""
        if self.training:  # a drive calls this every frame, and eval() walks every module (about 3 % of a frame)
            self.eval()
        device = next(self.parameters()).device
        image = torch.from_numpy(np.ascontiguousarray(images)).to(device).permute(0, 3, 1, 2)
        out = self(image, torch.as_tensor(speed, dtype=torch.float32, device=device),
                   torch.as_tensor(command, dtype=torch.long, device=device))
        return {a.name: a.predict(out[a.name]).cpu().numpy() for a in self.affordances}

    def save(self, run_dir: Path) -> None:
        run_dir = Path(run_dir)
        state = {k: v.detach().cpu().contiguous() for k, v in self.state_dict().items()}
        save_torch(state, run_dir / WEIGHTS)
        spec = {"encoder": self.encoder_spec, "affordances": [a.name for a in self.affordances],
                "mode": self.mode, "inputs": self.inputs, "commands": list(COMMANDS)}
        (run_dir / SPEC).write_text(yaml.safe_dump(spec, sort_keys=False))

    @classmethod
    def load(cls, run_dir: str | Path, map_location: str = "cpu") -> "AffordanceModel":
        run_dir = Path(run_dir)
        spec_path, weights = run_dir / SPEC, run_dir / WEIGHTS
        if not spec_path.exists() or not weights.exists():
            raise ConfigError(f"{run_dir}: not an arl-probe run (no {SPEC} and {WEIGHTS} in it)")
        spec = yaml.safe_load(spec_path.read_text())
        model = cls(build_plugin("encoders", spec["encoder"]), spec["encoder"],
                    affordances_by_name(spec["affordances"]), spec["mode"], spec.get("inputs", "joint"))
        try:
            model.load_state_dict(torch.load(weights, map_location=map_location, weights_only=True))
        except Exception as exc:
            raise ConfigError(f"{weights}: does not fit the model that {spec_path} describes ({exc})") from None
        return model.eval()
