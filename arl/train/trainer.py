"""The Lightning ``Trainer`` of a run: loggers and callbacks built from the config, the
composed config stored in every checkpoint, checkpoints written atomically
(:mod:`arl.train.checkpoints`), and a run folder's ``last.ckpt`` resumed."""

from __future__ import annotations

from pathlib import Path

import lightning as L
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from arl.config import ConfigError, to_kwargs
from arl.train.checkpoints import AtomicCheckpointIO, check_resumable, last_checkpoint


class ConfigInCheckpoint(L.Callback):
    """Stores the composed config (as plain containers) in every checkpoint."""

    def __init__(self, cfg: DictConfig):
        self.config = OmegaConf.to_container(cfg, resolve=True)

    def on_save_checkpoint(self, trainer, pl_module, checkpoint):
        checkpoint["arl_config"] = self.config


def build_trainer(cfg: DictConfig, run_dir: Path, **overrides) -> L.Trainer:
    loggers = [instantiate(c) for c in cfg.logger.values()]
    callbacks = [instantiate(c) for c in cfg.callbacks.values()] + [ConfigInCheckpoint(cfg)]
    kwargs = {**to_kwargs(cfg.trainer), **overrides}
    plugins = list(kwargs.pop("plugins", None) or []) + [AtomicCheckpointIO()]
    return L.Trainer(**kwargs, logger=loggers, callbacks=callbacks, plugins=plugins, default_root_dir=str(run_dir))


def resume_checkpoint(cfg: DictConfig, run_dir: Path) -> str | None:
    last = last_checkpoint(run_dir)
    if cfg.resume not in ("auto", "never"):
        raise ConfigError(f"resume: '{cfg.resume}' is not one of auto, never")
    if last.exists():
        if cfg.resume == "never":
            raise ConfigError(f"{last}: the run folder already holds a run; use another out_dir or resume=auto")
        check_resumable(last)
        return str(last)
    return None
