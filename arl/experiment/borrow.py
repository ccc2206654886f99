"""Rows that a driving recipe borrows from another (``drive.borrows``).

Table 4's "five hours labels" rows on no data and on 50 h fine-tune the same encoders on
the same labelled set as Table 3's none and BC rows, and the BC-driving supplement's BC
row is Table 3's: the same arl-probe and arl-drive commands but for the label and the
folder, each an hour or more at cpu scale per pre-training seed. A row is borrowed only
where the lender plans it with the same commands and drives the same conditions alike;
it then runs once, in the lender's folders under the lender's name, whichever of the two
experiments gets there first, and this experiment's table shows it under its own name.
"""

from __future__ import annotations

import copy
import logging
from pathlib import Path

from omegaconf import DictConfig, open_dict

from arl.config import ConfigError
from arl.experiment.stages import (ProbeRow, collect_datasets, drive_args, labelled_subsets, pretrain, pretrain_seeds,
                                   probe_rows, probe_seeds)

log = logging.getLogger("arl.experiment")
#: what the lender takes from the borrower, so that both plan in the same folders at the same sizes
SHARED = ("scale", "dataset_dir", "pretrain_dir", "workers", "launcher")


def lent_rows(cfg, ours: dict[str, ProbeRow]) -> dict[str, ProbeRow]:
    """This experiment's rows (``ours``, by name) that a recipe of ``drive.borrows`` plans
    with the same commands: our name -> the lender's row."""
    names = list(cfg.drive.get("borrows") or []) if cfg.get("drive") else []
    lent: dict[str, ProbeRow] = {}
    for name in names:
        lender = lender_config(cfg, name)
        if _drives(lender) != _drives(cfg):
            log.info("drive.borrows: %s drives other conditions or seeds; no row borrowed from it", name)
            continue
        theirs = {_commands(row): row for row in planned_rows(lender).values()}
        for row_name, row in ours.items():
            if row_name not in lent and _commands(row) in theirs:
                lent[row_name] = theirs[_commands(row)]
    return lent


def borrowed_runs(experiments: Path, scale: str, recipes: dict | None = None) -> list[tuple[str, str, Path]]:
    """(experiment, row, folder) of each row a recipe (``recipes``, name -> config; default
    every recipe at ``scale``) borrows whose lender has driven it under ``experiments``,
    the folders laid out as arl-experiment lays them: what ``arl findings`` reads for them."""
    from arl.experiment.run import check_recipe
    from arl.report.findings import composed_recipes

    found = []
    for name, cfg in (_composed(composed_recipes, scale) if recipes is None else recipes).items():
        if not (cfg.get("drive") and cfg.drive.get("borrows")):
            continue
        cfg = copy.deepcopy(cfg)
        with open_dict(cfg):
            cfg.out_dir = str(Path(experiments) / f"{name}_{scale}")
        cfg = check_recipe(cfg)
        found += [(name, row, lent.driven()) for row, lent in lent_rows(cfg, planned_rows(cfg)).items()
                  if lent.driven().is_dir()]
    return found


def planned_rows(cfg) -> dict[str, ProbeRow]:
    """An experiment's probe rows as it would plan them, running nothing."""
    def nothing(stage, args):
        pass

    datasets = collect_datasets(cfg, nothing)
    encoders = pretrain(cfg, datasets, nothing, quiet=True) if cfg.pretrain else {}
    return probe_rows(cfg, encoders, labelled_subsets(cfg, datasets, nothing), datasets.get(cfg.test))


def lender_config(cfg, name: str) -> DictConfig:
    """Recipe ``name`` composed at this experiment's scale, with its folder beside this
    one's (``<name>_<scale>``) and this one's datasets, encoders, sizes and workers."""
    from arl.experiment.run import check_recipe
    from arl.report.findings import composed_recipes

    if name == cfg.name:
        raise ConfigError(f"drive.borrows: '{name}' is this recipe; name another")
    recipes = _composed(composed_recipes, cfg.scale.name)
    if name not in recipes:
        raise ConfigError(f"drive.borrows: '{name}' is not a recipe ({', '.join(sorted(recipes))})")
    lender = copy.deepcopy(recipes[name])
    with open_dict(lender):
        for key in SHARED:
            lender[key] = copy.deepcopy(cfg[key])
        lender.out_dir = str(Path(cfg.out_dir).parent / f"{name}_{cfg.scale.name}")
    return check_recipe(lender)


def _composed(compose, scale: str) -> dict:
    """``compose(scale)`` with Hydra's global state kept: arl-experiment runs inside a
    Hydra app, whose state the compose API would replace."""
    from hydra.core.singleton import Singleton

    state = Singleton.get_state()
    try:
        return compose(scale)
    finally:
        Singleton.set_state(state)


def _commands(row: ProbeRow) -> tuple:
    return tuple(sorted((seed, tuple(args)) for seed, args in row.commands.items()))


def _drives(cfg) -> tuple:
    """What a borrowed row's driving depends on besides its model."""
    d = cfg.drive
    return (tuple(d.traffic), tuple(tuple(drive_args(cfg, c.town, c.weather)) for c in d.conditions),
            len(pretrain_seeds(cfg)) > 1, probe_seeds(cfg)[0], tuple(probe_seeds(cfg)))
