"""arl-train's config (conf/train.yaml and what its groups put in it)."""

from dataclasses import dataclass
from typing import Any, Dict, List

from omegaconf import MISSING

from arl.data.jpeg import DECODE
from arl.schema.fields import at_least, given_later, one_of, word_or_count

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
    on_error: str = one_of("raise", "skip")
    pin_memory: Any = one_of("auto", True, False)
    decode: str = one_of(*DECODE)


@dataclass
class Train:
    stage: str = MISSING
    seed: int = at_least(0)
    out_dir: str = MISSING
    resume: str = one_of("auto", "never")
    compile: Any = MISSING  # false, true or a mode name (arl.nn.compile.compile_mode)
    encoder: Section = MISSING
    objective: Section = MISSING
    data: Shards = MISSING
    trainer: Section = MISSING
    logger: Section = MISSING
    callbacks: Section = MISSING
