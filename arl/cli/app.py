"""One factory for the ``arl-*`` console scripts: each is a Hydra app over one stage."""

from __future__ import annotations

import importlib
import sys
from pathlib import Path
from typing import Callable

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from arl.cli.errors import check_out_dir, friendly_errors
from arl.config import conf_dir


def stage_main(config_name: str, target: str) -> Callable[[], None]:
    """``main()`` of a stage: compose ``conf/<config_name>.yaml`` with the command line and
    call ``target`` ('module:function', imported only then) with the config and the run
    folder; user errors end in one line."""

    @hydra.main(version_base="1.3", config_path=conf_dir(), config_name=config_name)
    def _app(cfg: DictConfig) -> None:
        module, function = target.split(":")
        with friendly_errors():
            getattr(importlib.import_module(module), function)(cfg, Path(HydraConfig.get().runtime.output_dir))

    def main() -> None:
        check_out_dir(sys.argv[1:])
        _app()

    return main
