"""The Lightning ``Trainer`` of a run: loggers and callbacks built from the config, the
composed config stored in every checkpoint, checkpoints written atomically
(:mod:`arl.train.checkpoints`), and a run folder's ``last.ckpt`` resumed."""

from __future__ import annotations

from pathlib import Path

import lightning as L
from lightning.pytorch.callbacks import ProgressBar
from hydra.errors import InstantiationException
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from arl.config import ConfigError, accepted_parameters, check_keys, check_target, check_types, to_kwargs
from arl.train.checkpoints import AtomicCheckpointIO, check_resumable, last_checkpoint


class ConfigInCheckpoint(L.Callback):
    """Stores the composed config (as plain containers) in every checkpoint."""

    def __init__(self, cfg: DictConfig):
        self.config = OmegaConf.to_container(cfg, resolve=True)

    def on_save_checkpoint(self, trainer, pl_module, checkpoint):
        checkpoint["arl_config"] = self.config


#: the Trainer arguments arl sets itself (build_trainer)
SET_HERE = {"logger", "callbacks", "default_root_dir"}


def check_trainer_config(cfg: DictConfig) -> None:
    """``trainer``, ``logger`` and ``callbacks`` as ``build_trainer`` will build them: each
    key a parameter of Lightning's Trainer or of its section's ``_target_``, of the type
    it annotates, checked before a run writes anything (their ranges are the schema's:
    arl.schema.train.check_open_sections)."""
    trainer = to_kwargs(cfg.trainer)
    check_keys(trainer, accepted_parameters(L.Trainer) - SET_HERE, "trainer.")
    check_types(L.Trainer, trainer, "trainer.")
    for group in ("logger", "callbacks"):
        for name in cfg[group]:
            check_target(cfg[group][name], f"{group}.{name}.")


def build_trainer(cfg: DictConfig, run_dir: Path, **overrides) -> L.Trainer:
    """The run's Trainer; ``progress=false`` (every stage's switch for its bars) leaves
    out the progress bar callback too, which Lightning refuses beside ``enable_progress_bar=False``."""
    progress = cfg.get("progress", True)
    loggers = [_instantiate(cfg, "logger", name) for name in cfg.logger]
    callbacks = [_instantiate(cfg, "callbacks", name) for name in cfg.callbacks] + [ConfigInCheckpoint(cfg)]
    callbacks = [c for c in callbacks if progress or not isinstance(c, ProgressBar)]
    kwargs = {**to_kwargs(cfg.trainer), **({} if progress else {"enable_progress_bar": False}), **overrides}
    plugins = list(kwargs.pop("plugins", None) or []) + [AtomicCheckpointIO()]
    return L.Trainer(**kwargs, logger=loggers, callbacks=callbacks, plugins=plugins, default_root_dir=str(run_dir))


def _instantiate(cfg: DictConfig, group: str, name: str):
    """``cfg[group][name]`` built; a constructor refusing its values (a ConfigError, or the
    ValueError of a Lightning callback) is one line naming the section, not Hydra's
    "Error in call to target" and its traceback."""
    try:
        return instantiate(cfg[group][name])
    except InstantiationException as exc:
        cause, where = exc.__cause__, f"{group}.{name}"
        if not isinstance(cause, (ValueError, TypeError)):  # ConfigError included
            raise
        message = str(cause).splitlines()[0] if str(cause) else type(cause).__name__
        raise ConfigError(message if message.startswith(where) else f"{where}: {message}") from None


def resume_checkpoint(cfg: DictConfig, run_dir: Path) -> str | None:
    """The checkpoint a run resumes from, if any (``resume``: auto or never, arl.schema.train)."""
    last = last_checkpoint(run_dir)
    if last.exists():
        if cfg.resume == "never":
            raise ConfigError(f"{last}: the run folder already holds a run; use another out_dir or resume=auto")
        check_resumable(last)
        return str(last)
    return None
