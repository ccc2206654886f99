"""The ``arl-experiment`` console script.

``status=true`` composes the config with Hydra's compose API instead of running the
app: an app run would create the experiment folder, its ``.hydra/`` and a log file,
and the status must leave the folder as it is.
"""

import itertools
import sys
from pathlib import Path

from hydra import compose, initialize_config_dir
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.errors import HydraException
from omegaconf import OmegaConf

from arl.cli.app import composition_error, stage_main
from arl.cli.errors import friendly_errors
from arl.config import ConfigError, conf_dir
from arl.experiment.run import run

_app = stage_main("reproduce", "arl.experiment.run:run", "arl.schema.experiment:Experiment")


def _status(argv: list[str]) -> None:
    with friendly_errors():
        for job in _jobs(argv):
            cfg = _compose(job)
            if not any(arg.lstrip("+").startswith("scale=") for arg in job):
                cfg = _scale_of_folder(job, cfg)
            run(cfg, Path(cfg.out_dir))


def _jobs(argv: list[str]) -> list[list[str]]:
    """The command lines of a sweep's jobs (``-m recipe=a,b``: one status per experiment),
    or the command line itself when it is no sweep."""
    if not {"-m", "--multirun"} & set(argv):
        return [argv]
    try:
        overrides = OverridesParser.create().parse_overrides([a for a in argv if a not in ("-m", "--multirun")])
    except HydraException as exc:
        raise ConfigError(composition_error(exc)) from None
    choices = [[f"{o.get_key_element()}={value}" for value in o.sweep_string_iterator()]
               if o.is_sweep_override() else [o.input_line] for o in overrides]
    return [list(job) for job in itertools.product(*choices)]


def _compose(argv: list[str]):
    try:
        with initialize_config_dir(config_dir=conf_dir(), version_base="1.3"):
            return compose("reproduce", overrides=argv)
    except HydraException as exc:
        raise ConfigError(composition_error(exc)) from None


def _scale_of_folder(argv: list[str], default):
    """The config at the scale whose experiment folder exists (its ``config.yaml`` says
    which scale made it), when no ``scale=`` is given: the default scale (mini) is
    seldom the one a folder was run at. Which scale was taken, and why, goes to stderr."""
    found = []
    for scale in sorted(p.stem for p in (Path(conf_dir()) / "scale").glob("*.yaml")):
        cfg = _compose([*argv, f"scale={scale}"])
        saved = Path(cfg.out_dir) / "config.yaml"
        if saved.is_file() and OmegaConf.select(OmegaConf.load(saved), "scale.name") == scale:
            found.append(cfg)
    if len(found) == 1:
        print(f"scale={found[0].scale.name}: the scale of {found[0].out_dir}", file=sys.stderr)
        return found[0]
    why = (f"folders of scales {', '.join(c.scale.name for c in found)} exist" if found
           else "no folder of this experiment exists at any scale")
    print(f"scale={default.scale.name} assumed ({why}); scale= picks one", file=sys.stderr)
    return default


def main() -> None:
    if any(arg.lstrip("+").lower() == "status=true" for arg in sys.argv[1:]):
        _status(sys.argv[1:])
    else:
        _app()


if __name__ == "__main__":
    main()
