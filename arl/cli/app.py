"""One factory for the ``arl-*`` console scripts: each is a Hydra app over one stage."""

from __future__ import annotations

import contextlib
import importlib
import shutil
import sys
from pathlib import Path
from typing import Callable

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from arl.cli.errors import check_out_dir, friendly_errors
from arl.config import conf_dir


def forget_run_folder(run_dir: Path) -> None:
    """A run that a user error stopped before it wrote anything leaves no folder: Hydra's
    own files in it (``.hydra/``, the job's log) go, and the folder if they were all it held."""
    hydra_cfg = HydraConfig.get()
    own = {f"{hydra_cfg.job.name}.log"} | ({hydra_cfg.output_subdir} if hydra_cfg.output_subdir else set())
    if not run_dir.is_dir() or not {p.name for p in run_dir.iterdir()} <= own:
        return
    for name in own:
        path = run_dir / name
        if path.is_dir():
            shutil.rmtree(path, ignore_errors=True)
        else:
            path.unlink(missing_ok=True)
    if run_dir.resolve() != Path.cwd().resolve():
        with contextlib.suppress(OSError):
            run_dir.rmdir()


def stage_main(config_name: str, target: str) -> Callable[[], None]:
    """``main()`` of a stage: compose ``conf/<config_name>.yaml`` with the command line and
    call ``target`` ('module:function', imported only then) with the config and the run
    folder; user errors end in one line."""

    @hydra.main(version_base="1.3", config_path=conf_dir(), config_name=config_name)
    def _app(cfg: DictConfig) -> None:
        module, function = target.split(":")
        run_dir = Path(HydraConfig.get().runtime.output_dir)
        with friendly_errors(on_error=lambda: forget_run_folder(run_dir)):
            getattr(importlib.import_module(module), function)(cfg, run_dir)

    def main() -> None:
        check_out_dir(sys.argv[1:])
        _app()

    return main
