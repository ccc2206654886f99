"""ACO's pseudo-labels: steer predicted by an inverse dynamics model from (o_t, o_{t+k}).

ACO labels unlabelled video with an inverse model trained on a small labelled share.
Here that model is arl's own: the run folder of ``arl-train objective=inverse`` (on,
say, an ``arl data subset`` of the data), rebuilt from its ``checkpoints/last.ckpt``
and the composed config stored in it. Any objective with an ``inverse_head`` over
``cat(z_t, z_{t+k})`` serves (``inverse``; ``forward`` has one as its regulariser).
"""

from __future__ import annotations

from pathlib import Path

import torch
from torch import nn

from arl.api import ConfigError, PluginError, build_plugin


class InverseLabeller(nn.Module):
    """A frozen inverse model; ``forward(pairs)`` gives each pair's steer at t.

    It stays in eval mode whatever its parent is set to (Lightning sets the whole
    module to train mode), so its batch-norm statistics never move.
    """

    def __init__(self, encoder: nn.Module, inverse_head: nn.Module, offset: int, source: str):
        super().__init__()
        self.encoder, self.inverse_head, self.offset, self.source = encoder, inverse_head, offset, source
        self.requires_grad_(False)
        self.train(False)
        self._offset_checked = False

    def train(self, mode: bool = True):
        return super().train(False)

    @classmethod
    def from_run(cls, run_dir: str | Path) -> "InverseLabeller":
        run_dir = Path(run_dir)
        where = f"objective.inverse_run={run_dir}"
        ckpt_path = run_dir / "checkpoints" / "last.ckpt"
        if not ckpt_path.exists():
            raise ConfigError(f"{where}: no checkpoints/last.ckpt in it (give the run folder of "
                              f"arl-train objective=inverse)")
        try:
            ckpt = torch.load(ckpt_path, map_location="cpu", weights_only=True)
            cfg, state = ckpt["arl_config"], ckpt["state_dict"]
        except Exception as exc:  # every kind of unreadable checkpoint: name the file
            raise ConfigError(f"{ckpt_path}: not an arl-train checkpoint with its config ({exc})") from None
        try:
            objective = build_plugin("objectives", cfg["objective"], build_plugin("encoders", cfg["encoder"]))
        except (PluginError, ConfigError) as exc:
            raise ConfigError(f"{where}: cannot rebuild its model ({exc})") from None
        if not hasattr(objective, "inverse_head"):
            raise ConfigError(f"{where}: its objective '{cfg['objective']['name']}' has no inverse model; "
                              f"train one with arl-train objective=inverse")
        try:
            objective.load_state_dict(state)
        except RuntimeError as exc:
            raise ConfigError(f"{ckpt_path}: weights do not fit its own config ({str(exc).splitlines()[0]})") from None
        return cls(objective.encoder, objective.inverse_head, int(cfg["data"]["offset"]), str(run_dir))

    def check_offset(self, pairs: dict) -> None:
        """The pairs must span the k the inverse model learnt; checked on the first batch."""
        if self._offset_checked:
            return
        k = pairs["tk"]["meta"][0]["frame"] - pairs["t"]["meta"][0]["frame"]
        if k != self.offset:
            raise ConfigError(f"objective.inverse_run={self.source}: its inverse model was trained on "
                              f"(t, t+{self.offset}) pairs, these are (t, t+{k}); set data.offset={self.offset}")
        self._offset_checked = True

    @torch.no_grad()
    def forward(self, pairs: dict) -> torch.Tensor:
        self.check_offset(pairs)
        t, tk = pairs["t"], pairs["tk"]
        z_t = self.encoder(t["image"], t["speed"], t["command"])
        z_tk = self.encoder(tk["image"], tk["speed"], tk["command"])
        return self.inverse_head(torch.cat([z_t, z_tk], 1))[:, 0].clamp(-1, 1)
