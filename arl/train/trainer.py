"""The Lightning ``Trainer`` of a run: loggers and callbacks built from the config, the
composed config stored in every checkpoint, and a run folder's ``last.ckpt`` resumed."""

from __future__ import annotations

from pathlib import Path

import lightning as L
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from arl.config import ConfigError, to_kwargs


class ConfigInCheckpoint(L.Callback):
    """Stores the composed config (as plain containers) in every checkpoint."""

    def __init__(self, cfg: DictConfig):
        self.config = OmegaConf.to_container(cfg, resolve=True)

    def on_save_checkpoint(self, trainer, pl_module, checkpoint):
        checkpoint["arl_config"] = self.config


def build_trainer(cfg: DictConfig, run_dir: Path, **overrides) -> L.Trainer:
    loggers = [instantiate(c) for c in cfg.logger.values()]
    callbacks = [instantiate(c) for c in cfg.callbacks.values()] + [ConfigInCheckpoint(cfg)]
    return L.Trainer(**{**to_kwargs(cfg.trainer), **overrides}, logger=loggers, callbacks=callbacks,
                     default_root_dir=str(run_dir))


def resume_checkpoint(cfg: DictConfig, run_dir: Path) -> str | None:
    last = run_dir / "checkpoints" / "last.ckpt"
    if cfg.resume not in ("auto", "never"):
        raise ConfigError(f"resume: '{cfg.resume}' is not one of auto, never")
    if last.exists():
        if cfg.resume == "never":
            raise ConfigError(f"{last}: the run folder already holds a run; use another out_dir or resume=auto")
        return str(last)
    return None
