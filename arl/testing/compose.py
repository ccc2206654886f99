"""Stage configs composed in-process, as the console scripts compose them (arl.conf
entry points included: Hydra's search path plugin adds them)."""

from __future__ import annotations

import importlib
from pathlib import Path

import yaml
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.core.hydra_config import HydraConfig
from hydra.errors import MissingConfigException
from omegaconf import DictConfig, OmegaConf, open_dict

from arl.config import conf_dir


def compose_stage(stage: str, *overrides: str, hydra: bool = False) -> DictConfig:
    """``conf/<stage>.yaml`` with the command line ``overrides``."""
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=conf_dir(), version_base="1.3"):
        return compose(stage, overrides=list(overrides), return_hydra_config=hydra)


def stage_config(stage: str, run_dir: Path, *overrides: str) -> DictConfig:
    """The config a stage's run() gets, with Hydra's run-time state set up for ``run_dir``
    (callbacks resolve ``${hydra:runtime.output_dir}``), as under the console script."""
    cfg = compose_stage(stage, f"out_dir={run_dir}", *overrides, hydra=True)
    with open_dict(cfg):
        cfg.hydra.runtime.output_dir = str(run_dir)
    HydraConfig.instance().set_config(cfg)
    with open_dict(cfg):
        del cfg["hydra"]
    return cfg


#: the stage config whose defaults hold each plugin config group
STAGE_OF = {"objective": "train", "encoder": "train", "agent": "drive"}


def plugin_config(kind: str, name: str, *overrides: str) -> dict:
    """The ``<kind>`` section of its stage's config with ``<kind>=<name>``, resolved: the
    plugin's own yaml, wherever it ships (``overrides``: more of the stage's, such as
    ``model_ckpt=RUN`` for an agent)."""
    try:
        cfg = compose_stage(STAGE_OF[kind], f"{kind}={name}", *overrides)
    except MissingConfigException:
        raise AssertionError(f"{kind} '{name}' ships no config {kind}/{name}.yaml in arl's configs or an "
                             f"arl.conf package, so `{kind}={name}` fails in every stage") from None
    return OmegaConf.to_container(cfg[kind], resolve=True)


#: the function each stage's run() starts with: the config typed and checked, nothing written
STAGE_CHECKS = {"train": "arl.train.run:check_config", "probe": "arl.probe.run:check_config",
                "drive": "arl.drive.run:check_config", "collect": "arl.collect.spec:spec_from_config",
                "report": "arl.report.run:check_config", "reproduce": "arl.experiment.run:check_recipe"}


def check_stage(stage: str, cfg: DictConfig):
    """Runs the stage's checks (``STAGE_CHECKS``) on ``cfg``; a bad key or value raises."""
    module, function = STAGE_CHECKS[stage].split(":")
    return getattr(importlib.import_module(module), function)(cfg)


def stage_groups(stage: str) -> list[str]:
    """The config groups ``conf/<stage>.yaml`` takes (its defaults list, Hydra's own left out)."""
    defaults = yaml.safe_load((Path(conf_dir()) / f"{stage}.yaml").read_text()).get("defaults", [])
    return [next(iter(d)) for d in defaults if isinstance(d, dict) and next(iter(d)) != "hydra"]


def group_options(group: str) -> list[str]:
    """Every config of ``group``: arl's and those of the installed ``arl.conf`` packages."""
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=conf_dir(), version_base="1.3"):
        return sorted(GlobalHydra.instance().config_loader().get_group_options(group))
