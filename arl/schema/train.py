"""arl-train's config (conf/train.yaml and what its groups put in it)."""

from dataclasses import dataclass
from typing import Any, Dict, List, Optional

from omegaconf import MISSING

from arl.config import to_kwargs
from arl.schema.fields import above, at_least, given_later, one_of, word_or_count
from arl.schema.typed import check_ranges
from arl.words import DECODE, ON_ERROR

#: a plugin's, Lightning's or a ``_target_``'s parameters: their keys and types are its signature's
Section = Dict[str, Any]


@dataclass
class Shards:
    """``data``: the dataset folder and its loader (arl.data.datamodule.ShardDataModule)."""

    train: str = given_later("the dataset folder, e.g. data.train=DATA")
    batch_size: int = at_least(1)
    num_workers: Any = word_or_count("auto")
    offset: int = at_least(1)
    cameras: List[str] = MISSING
    shuffle_buffer: int = at_least(0)
    on_error: str = one_of(*ON_ERROR)
    pin_memory: Any = one_of("auto", True, False)
    decode: str = one_of(*DECODE)


@dataclass
class Train:
    stage: str = MISSING
    seed: int = at_least(0)
    out_dir: str = MISSING
    resume: str = one_of("auto", "never")
    compile: Any = MISSING  # false, true or a mode name (arl.nn.compile.compile_mode)
    progress: bool = MISSING
    encoder: Section = MISSING
    objective: Section = MISSING
    data: Shards = MISSING
    trainer: Section = MISSING
    logger: Section = MISSING
    callbacks: Section = MISSING

    @staticmethod
    def extra_checks(cfg) -> None:
        check_open_sections(cfg)


@dataclass
class TrainerRanges:
    """The ranges of ``trainer`` keys that Lightning's signature types but does not bound
    (it fails on them mid-fit with a traceback, or trains nothing); -1 is its "no limit"."""

    max_steps: int = word_or_count(-1, low=1)
    max_epochs: Optional[int] = word_or_count(-1, low=1)
    min_steps: Optional[int] = at_least(0)
    min_epochs: Optional[int] = at_least(0)
    log_every_n_steps: Optional[int] = at_least(0)
    accumulate_grad_batches: int = at_least(1)
    num_nodes: int = at_least(1)
    num_sanity_val_steps: Optional[int] = at_least(-1)
    check_val_every_n_epoch: Optional[int] = at_least(1)
    gradient_clip_val: Optional[float] = at_least(0)
    limit_train_batches: Optional[float] = at_least(0)
    limit_val_batches: Optional[float] = at_least(0)


@dataclass
class LastCheckpointRanges:
    """``arl.train.checkpoints.LastCheckpoint``'s triggers: null turns one off, 0 is no interval."""

    every_n_train_steps: Optional[int] = at_least(1)
    every_n_minutes: Optional[float] = above(0)


@dataclass
class ProbeCallbackRanges:
    """``arl.probe.callback.ProbeCallback``: probes every N steps, each trained M steps."""

    every_n_steps: int = at_least(1)
    steps: int = at_least(1)
    batch_size: int = at_least(1)
    max_frames: int = at_least(1)


#: the ranges of the keys of a ``logger`` or ``callbacks`` section, by its ``_target_``
TARGET_RANGES = {"arl.train.checkpoints.LastCheckpoint": LastCheckpointRanges,
                 "arl.probe.callback.ProbeCallback": ProbeCallbackRanges}


def check_open_sections(cfg) -> None:
    """The ranges above of the keys of ``trainer``, ``logger`` and ``callbacks`` that a stage
    has; the keys and types there are Lightning's and the targets' signatures, which
    arl.train.trainer.check_trainer_config checks once they load."""
    check_ranges(to_kwargs(cfg.trainer), TrainerRanges, "trainer.")
    for group in ("logger", "callbacks"):
        for name in cfg[group]:
            section = cfg[group][name]
            if section.get("_target_") in TARGET_RANGES:
                check_ranges(to_kwargs(section), TARGET_RANGES[section._target_], f"{group}.{name}.")
