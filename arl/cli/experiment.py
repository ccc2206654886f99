"""The ``arl-experiment`` console script.

``status=true`` composes the config with Hydra's compose API instead of running the
app: an app run would create the experiment folder, its ``.hydra/`` and a log file,
and the status must leave the folder as it is.
"""

import sys
from pathlib import Path

from arl.cli.app import stage_main

_app = stage_main("reproduce", "arl.experiment.run:run")


def _status(argv: list[str]) -> None:
    from hydra import compose, initialize_config_dir
    from hydra.errors import HydraException

    from arl.cli.errors import friendly_errors
    from arl.config import ConfigError, conf_dir
    from arl.experiment.run import run

    with friendly_errors():
        try:
            with initialize_config_dir(config_dir=conf_dir(), version_base="1.3"):
                cfg = compose("reproduce", overrides=argv)
        except HydraException as exc:
            raise ConfigError(str(exc).strip().splitlines()[0]) from None
        run(cfg, Path(cfg.out_dir))


def main() -> None:
    if any(arg.lstrip("+").lower() == "status=true" for arg in sys.argv[1:]):
        _status(sys.argv[1:])
    else:
        _app()


if __name__ == "__main__":
    main()
