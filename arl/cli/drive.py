"""The ``arl-drive`` console script (a Hydra app)."""

from __future__ import annotations

import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from arl.cli.errors import check_out_dir, friendly_errors
from arl.config import conf_dir


@hydra.main(version_base="1.3", config_path=conf_dir(), config_name="drive")
def _app(cfg: DictConfig) -> None:
    from arl.drive.run import run

    with friendly_errors():
        run(cfg, Path(HydraConfig.get().runtime.output_dir))


def main() -> None:
    check_out_dir(sys.argv[1:])
    _app()


if __name__ == "__main__":
    main()
