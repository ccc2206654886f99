"""arl-probe's config (conf/probe.yaml)."""

from dataclasses import dataclass
from pathlib import Path
from typing import Any, List, Optional

from omegaconf import MISSING, OmegaConf

from arl.config import ConfigError, conf_dir
from arl.schema.fields import above, at_least, needed, one_of, within, word_or_count
from arl.schema.train import Section, check_open_sections
from arl.words import AUGMENTS, BALANCES, INPUTS, ON_ERROR, PROBE_MODES


@dataclass
class LabelledData:
    """``data``: the labelled subset the heads learn from and the set they are tested on."""

    train: str = needed("the labelled subset (arl data subset), e.g. data.train=LABELLED")
    test: str = needed("the test set, e.g. data.test=TEST")
    num_workers: Any = word_or_count("auto")
    shuffle_buffer: int = at_least(0)
    on_error: str = one_of(*ON_ERROR)


@dataclass
class Augment:
    """``augment``: photometric jitter of the fine-tuning batches (arl.probe.augment)."""

    name: str = one_of(*AUGMENTS)
    brightness: float = within(0, 1)
    contrast: float = within(0, 1)
    saturation: float = within(0, 1)
    hue: float = within(0, 0.5)
    gamma: float = within(0, 3)
    noise: float = within(0, 1)


def check_augment(section, prefix: str = "augment.") -> None:
    """With ``name: none`` nothing is drawn, so a strength set away from conf/probe.yaml's
    would train what the default trains under another name (a sweep over ``augment.gamma``
    with ``augment.name`` left at none runs copies of one fine-tuning)."""
    if section.name != "none":
        return
    defaults = OmegaConf.load(Path(conf_dir()) / "probe.yaml").augment
    for key, value in section.items():
        if key != "name" and value != defaults[key]:
            raise ConfigError(f"{prefix}{key}: {value} does nothing with {prefix}name=none "
                              f"(set {prefix}name=photometric, or leave {prefix}{key} at {defaults[key]})")


@dataclass
class Probe:
    stage: str = MISSING
    seed: int = at_least(0)
    out_dir: str = MISSING
    encoder_ckpt: str = needed("the encoder of an arl-train run, e.g. encoder_ckpt=RUN/encoder.pt")
    mode: str = one_of(*PROBE_MODES)
    inputs: str = one_of(*INPUTS)
    affordances: List[str] = MISSING
    data: LabelledData = MISSING
    steps: int = at_least(1)
    batch_size: int = at_least(1)
    lr: float = above(0)
    lr_milestones: List[int] = MISSING
    lr_gamma: float = within(0, 1)
    freeze_bn: bool = MISSING
    resume: str = one_of("auto", "never")
    speed_loss: float = at_least(0)
    speed_dropout: float = within(0, 1)
    balance: str = one_of(*BALANCES)
    augment: Augment = MISSING
    feature_cache: Optional[str] = MISSING
    label: Optional[str] = MISSING
    progress: bool = MISSING
    trainer: Section = MISSING
    logger: Section = MISSING
    callbacks: Section = MISSING

    @staticmethod
    def extra_checks(cfg) -> None:
        check_finetune_options(cfg)
        check_open_sections(cfg)


def check_inputs(inputs: str, mode: str) -> str:
    if inputs not in INPUTS:
        raise ConfigError(f"inputs: '{inputs}' is not one of {', '.join(INPUTS)}")
    if inputs == "classes_on_image" and mode != "finetune":
        raise ConfigError(f"inputs: classes_on_image needs mode=finetune, not mode={mode} (a linear probe's "
                          f"controls are inputs=image and inputs=joint)")
    return inputs


def check_finetune_options(cfg) -> None:
    """The measures against the inertia problem act on fine-tuning's batches: a linear
    probe (cached features) would ignore them, and only the joint heads see a speed to drop."""
    check_inputs(cfg.inputs, cfg.mode)
    check_augment(cfg.augment)
    used = [(key, value) for key, value in (("speed_loss", cfg.speed_loss), ("speed_dropout", cfg.speed_dropout),
                                            ("augment.name", cfg.augment.name), ("balance", cfg.balance))
            if value not in (0, "none", "label")]
    if used and cfg.mode != "finetune":
        key, value = used[0]
        raise ConfigError(f"{key}: {value} trains only with mode=finetune, not mode={cfg.mode} "
                          f"(a linear probe fits cached features)")
    if cfg.speed_dropout > 0 and cfg.inputs != "joint":
        raise ConfigError(f"speed_dropout: {cfg.speed_dropout} needs inputs=joint; the heads of "
                          f"inputs={cfg.inputs} never see the speed")
