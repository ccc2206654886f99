"""arl-train: build encoder, objective, data and trainer from a composed config; run it.

Writes the contract's outputs into the run folder: ``encoder.pt`` (state_dict),
``encoder.yaml`` (which encoder kind with which parameters, so later stages can rebuild
it), ``checkpoints/last.ckpt`` and ``config.yaml`` (the composed config).
"""

from __future__ import annotations

import logging
from pathlib import Path

import lightning as L
import torch
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from arl.config import ConfigError, accepted_parameters, build_plugin, check_keys, to_kwargs
from arl.data.datamodule import ShardDataModule

log = logging.getLogger("arl.train")

TOP_LEVEL = {"stage", "seed", "out_dir", "resume", "encoder", "objective", "data", "trainer",
             "logger", "callbacks", "experiment", "debug"}


class ConfigInCheckpoint(L.Callback):
    """Stores the composed config (as plain containers) in every checkpoint."""

    def __init__(self, cfg: DictConfig):
        self.config = OmegaConf.to_container(cfg, resolve=True)

    def on_save_checkpoint(self, trainer, pl_module, checkpoint):
        checkpoint["arl_config"] = self.config


def build_encoder(section):
    return build_plugin("encoders", section)


def save_encoder(encoder: torch.nn.Module, section, run_dir: Path) -> Path:
    path = run_dir / "encoder.pt"
    state = {k: v.detach().cpu().contiguous() for k, v in encoder.state_dict().items()}
    tmp = path.with_name(".encoder.pt.tmp")
    torch.save(state, tmp)
    tmp.replace(path)
    (run_dir / "encoder.yaml").write_text(OmegaConf.to_yaml(OmegaConf.create(to_kwargs(section))))
    return path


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


def check_config(cfg: DictConfig) -> None:
    """Every key must be one something reads: typos in files fail like typos on the command line."""
    check_keys(cfg, TOP_LEVEL, "")
    check_keys(cfg.trainer, accepted_parameters(L.Trainer) - {"logger", "callbacks", "default_root_dir"}, "trainer.")
    check_keys(cfg.data, accepted_parameters(ShardDataModule) - {"pairs", "seed"}, "data.")


def _one_log_stream() -> None:
    """Lightning adds its own console handler; under Hydra, whose root handlers also print
    and write train.log, every line would appear twice."""
    for name in ("lightning", "lightning.pytorch", "lightning.fabric"):
        logger = logging.getLogger(name)
        for handler in list(logger.handlers):
            logger.removeHandler(handler)
        logger.propagate = True


def run(cfg: DictConfig, run_dir: Path) -> dict:
    check_config(cfg)
    _one_log_stream()
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "config.yaml").write_text(OmegaConf.to_yaml(cfg, resolve=True))
    L.seed_everything(cfg.seed, workers=True, verbose=False)

    encoder = build_encoder(cfg.encoder)
    objective = build_plugin("objectives", cfg.objective, encoder)
    if not objective.trains:
        path = save_encoder(objective.encoder, cfg.encoder, run_dir)
        log.info("objective '%s' trains nothing; wrote %s", cfg.objective.name, path)
        return {"encoder": str(path), "steps": 0}

    data = ShardDataModule(**to_kwargs(cfg.data), pairs=objective.needs_pairs, seed=cfg.seed)
    trainer = build_trainer(cfg, run_dir)
    ckpt = resume_checkpoint(cfg, run_dir)
    if ckpt:
        log.info("resuming from %s", ckpt)
    trainer.fit(objective, datamodule=data, ckpt_path=ckpt, weights_only=True)
    # last.ckpt is the state at the end of the run, not at the last periodic save
    trainer.save_checkpoint(run_dir / "checkpoints" / "last.ckpt", weights_only=False)
    result = {"steps": trainer.global_step}
    if trainer.is_global_zero:
        result["encoder"] = str(save_encoder(objective.encoder, cfg.encoder, run_dir))
        log.info("wrote %s after %d steps", result["encoder"], trainer.global_step)
    return result
