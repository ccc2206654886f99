"""One factory for the ``arl-*`` console scripts: each is a Hydra app over one stage."""

from __future__ import annotations

import copy
import importlib
import os
import shutil
import sys
from pathlib import Path
from typing import Any, Callable

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.errors import HydraException, MissingConfigException, OverrideParseException
from hydra.types import RunMode
from hydra._internal.config_loader_impl import ConfigLoaderImpl
from hydra.core.override_parser.types import OverrideType
from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf, open_dict

from arl.atomic import WriteError, holder, write_bytes
from arl.cli.errors import check_run_folder, friendly_errors
from arl.cli.quiet import quiet
from arl.config import conf_dir
from arl.schema.typed import typed

_ABSENT = object()


def _appending_unknown_keys(apply: Callable) -> Callable:
    """Hydra's overrides with a key the composed config lacks taken as if given with
    ``+``: Hydra would refuse ``trainer.max_step=5`` with "To append to your config use
    +trainer.max_step=5", advice that is wrong for a misspelt key; appended, the stage's
    own check names it (``trainer.max_step: unknown key; did you mean trainer.max_steps?``),
    the same line with or without ``+``. Hydra's own ``hydra.*`` keys keep Hydra's message."""

    def apply_overrides(overrides: list, cfg: DictConfig) -> None:
        for override in overrides:
            key = override.key_or_group
            if (override.type is OverrideType.CHANGE and override.package is None and not key.startswith("hydra.")
                    and OmegaConf.select(cfg, key, default=_ABSENT) is _ABSENT):
                override.type = OverrideType.ADD
        apply(overrides, cfg)

    apply_overrides.arl_appends = True
    return apply_overrides


# a Hydra without the private method (pyproject pins 1.3) keeps Hydra's own message
_apply = getattr(ConfigLoaderImpl, "_apply_overrides_to_config", None)
if _apply is not None and not getattr(_apply, "arl_appends", False):
    ConfigLoaderImpl._apply_overrides_to_config = staticmethod(
        _appending_unknown_keys(ConfigLoaderImpl._apply_overrides_to_config))

#: where a run folder keeps the config Hydra composed (conf/hydra/default.yaml leaves
#: Hydra's own writing of it off: RunFolder writes it)
HYDRA_SUBDIR = ".hydra"


#: the nearest folder above the run folder that existed before Hydra made it: a run that
#: a user error stops takes away what it made below (default out_dir: ``runs/STAGE/``)
_existing: list[Path] = []
#: a sweep's folder, which Hydra makes before it composes the jobs
_sweep: list[Path] = []


class RunFolder(Callback):
    """Hydra's run folder without Hydra's tracebacks and partial files: one that cannot
    be made (out_dir given or by default) is one line before anything is written, and
    ``.hydra/`` holds each file whole (a full disk is one line, not a 0-byte config.yaml)."""

    def on_run_start(self, config: DictConfig, **kwargs: Any) -> None:
        _existing[:] = [check_run_folder(config.hydra.run.dir)]

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        _existing[:] = [check_run_folder(config.hydra.sweep.dir)]
        _sweep[:] = [Path(config.hydra.sweep.dir).resolve()]

    def on_job_start(self, config: DictConfig, **kwargs: Any) -> None:
        task = copy.deepcopy(config)
        with open_dict(task):
            del task["hydra"]
        folder = Path(config.hydra.runtime.output_dir) / HYDRA_SUBDIR
        files = {"config.yaml": task, "hydra.yaml": HydraConfig.instance().cfg,
                 "overrides.yaml": config.hydra.overrides.task}
        with friendly_errors(on_error=lambda: forget_run_folder(folder.parent)):
            pid = holder(folder.parent)
            if pid is not None:  # its .hydra/ files say what it runs: a second run leaves them
                raise WriteError(f"{folder.parent}: a run (pid {pid}) is writing here; wait for it to end, "
                                 f"or use another folder")
            try:
                folder.mkdir(exist_ok=True)
            except OSError as exc:
                raise WriteError(f"{folder}: cannot create ({exc.strerror or exc})") from None
            for name, cfg in files.items():
                write_bytes(folder / name, OmegaConf.to_yaml(cfg).encode())


def forget_run_folder(run_dir: Path) -> None:
    """A run that a user error stopped before it wrote a result leaves no folder: Hydra's
    own files in it (``.hydra/``, the job's log) and the stage's copy of the config go
    (a model file that is not there is found only once the config is written, in the
    driving workers), the folder if they were all it held, and the empty folders above
    it that the run made."""
    hydra_cfg = HydraConfig.get()
    own = {f"{hydra_cfg.job.name}.log", HYDRA_SUBDIR, "config.yaml"}
    if not run_dir.is_dir() or not {p.name for p in run_dir.iterdir()} <= own:
        return
    for name in own:
        path = run_dir / name
        if path.is_dir():
            shutil.rmtree(path, ignore_errors=True)
        else:
            path.unlink(missing_ok=True)
    sweep = Path(hydra_cfg.sweep.dir).resolve() if hydra_cfg.mode == RunMode.MULTIRUN else None
    _forget_made_folders(run_dir, sweep)


def _forget_made_folders(folder: Path, sweep: Path | None) -> None:
    """The empty folders from ``folder`` up that the run made, the sweep's among them
    (with the multirun.yaml Hydra wrote into it before any job, when that is all it holds)."""
    folder, cwd = folder.resolve(), Path.cwd().resolve()
    stop = _existing[0].resolve() if _existing else folder.parent
    while True:
        if folder == sweep and [p.name for p in folder.iterdir()] == ["multirun.yaml"]:
            (folder / "multirun.yaml").unlink()  # Hydra's record of the sweep, written before any job
        if folder in (cwd, stop) or not folder.is_relative_to(stop):  # there before the run
            return
        try:
            folder.rmdir()
        except OSError:  # not empty: another run's, or this one wrote there
            return
        folder = folder.parent


def _attribute(path: str):
    module, name = path.split(":")
    return getattr(importlib.import_module(module), name)


def stage_main(config_name: str, target: str, schema: str) -> Callable[[], None]:
    """``main()`` of a stage: compose ``conf/<config_name>.yaml`` with the command line,
    check it against ``schema`` ('module:Dataclass' of arl.schema, which imports no torch)
    and call ``target`` ('module:function', imported only then) with the config and the
    run folder; user errors end in one line. A mistyped key or a bad value is so refused
    in about a second, before torch and Lightning load (the target checks again, with
    what only the plugins and Lightning know)."""

    @hydra.main(version_base="1.3", config_path=conf_dir(), config_name=config_name)
    def _app(cfg: DictConfig) -> None:
        if _raising:  # composed: the stage's own errors, and its child processes, as the user set them
            os.environ.pop(_RAISES, None)
        quiet()
        run_dir = Path(HydraConfig.get().runtime.output_dir)
        with friendly_errors(on_error=lambda: forget_run_folder(run_dir)):
            typed(cfg, _attribute(schema))
            _attribute(target)(cfg, run_dir)

    def main() -> None:
        global _raising
        if _RAISES in os.environ:  # the user asked for Hydra's whole traceback
            return _app()
        # Hydra then raises what stops its composition here, instead of printing it over
        # several lines (an unknown option: the group's options one per line, and its
        # config search path) and exiting 1
        os.environ[_RAISES], _raising = "1", True
        try:
            _app()
        except HydraException as exc:
            if _sweep:  # a job of the sweep that cannot be composed: it made nothing but the sweep's folder
                _forget_made_folders(_sweep[0], _sweep[0])
            print(f"error: {composition_error(exc)}", file=sys.stderr)
            raise SystemExit(2) from None
        finally:
            if _raising:
                os.environ.pop(_RAISES, None)
                _raising = False

    return main


_RAISES = "HYDRA_FULL_ERROR"
#: whether main() set _RAISES, to be taken back once the config is composed
_raising = False


def composition_error(exc: HydraException) -> str:
    """A command line Hydra cannot compose, in one line: an option a config group lacks
    as arl's other unknown values read (``objective: 'bogus' is not one of aco, bc, ...``),
    anything else Hydra's message on one line."""
    if isinstance(exc, MissingConfigException) and exc.options and exc.missing_cfg_file:
        group, _, option = exc.missing_cfg_file.rpartition("/")
        return f"{group}: '{option}' is not one of {', '.join(exc.options)}"
    lines = [line.strip() for line in str(exc).splitlines()]
    text = " ".join(line for line in lines if line and not line.startswith("See https://hydra.cc"))
    return f"{exc.override}: {text}" if isinstance(exc, OverrideParseException) else text
