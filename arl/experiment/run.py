"""arl-experiment: one of the paper's experiments, end to end, as one resumable command.

Each stage is run as the stage's own command (``arl-collect``, ``arl data subset``,
``arl-train -m``, ``arl-probe -m``, ``arl-drive -m``, ``arl-report``), so that a
Hydra launcher (``launcher=submitit_slurm``) sends the training and probing sweeps to
a cluster unchanged, and so that what ran can be rerun by hand from the log. A stage
whose outputs exist is not redone: rerunning the command after an interruption picks
up where it stopped (arl-train resumes a half-trained encoder, arl-probe a half-done fine-tuning). The stages are
planned first (``queue``), so that a run shows its count and time left, and
``status=true`` what is done and left, without running anything.
"""

from __future__ import annotations

import logging
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from arl.config import ConfigError, check_keys
from arl.experiment.runner import Runner
from arl.experiment.borrow import lent_rows
from arl.experiment.stages import (collect_datasets, drive, labelled_subsets, pretrain, pretrain_seeds, probe,
                                   probe_rows, report_labels)
from arl.experiment.status import report as status_report
from arl.experiment.summary import Summary
from arl.schema.experiment import Experiment
from arl.schema.probe import check_augment
from arl.schema.typed import typed

log = logging.getLogger("arl.experiment")
LABELLED = {"from", "labels"}  # a recipe's labelled: section ('from' can be no schema field's name)


def check_recipe(cfg: DictConfig) -> DictConfig:
    """The config typed (arl.schema.experiment), and each of the recipe's references to
    its datasets and to the scale's label sizes one that exists: the stages that read
    them may start hours later."""
    cfg = typed(cfg, Experiment)
    datasets = set(cfg.datasets)
    where = [(f"pretrain[{i}].dataset", row.dataset) for i, row in enumerate(cfg.pretrain)]
    where.append(("test", cfg.test))
    if cfg.labelled is not None:
        check_keys(cfg.labelled, LABELLED, "labelled.")
        where.append(("labelled.from", cfg.labelled["from"]))
        labels = cfg.labelled.labels
        for key in [labels] if isinstance(labels, str) else labels:
            if key not in cfg.scale.labels:
                raise ConfigError(f"labelled.labels: '{key}' is not a key of scale.labels "
                                  f"({', '.join(cfg.scale.labels)})")
    rows = {row.label for row in cfg.pretrain}
    for extra in (cfg.drive.get("end_to_end") or []) if cfg.drive is not None else []:
        if extra not in rows:
            raise ConfigError(f"drive.end_to_end: '{extra}' is not the label of a pretrain row "
                              f"({', '.join(sorted(rows))})")
    for key, value in where:
        if value is not None and value not in datasets:
            raise ConfigError(f"{key}: '{value}' is not a key of datasets ({', '.join(sorted(datasets))})")
    check_augment(cfg.scale.finetune.augment, "scale.finetune.augment.")
    for key, size in cfg.scale.labels.items():
        if not _label_size(size):
            raise ConfigError(f"scale.labels.{key}: must be a fraction in (0, 1] or hours as '5h', not {size!r}")
    return cfg


def _label_size(size) -> bool:
    """A labelled subset's size as arl data subset takes it: a fraction, or hours ('0.5h')."""
    text = str(size)
    try:
        value = float(text[:-1] if text.endswith("h") else text)
    except ValueError:
        return False
    return value > 0 and (text.endswith("h") or value <= 1)


def queue(cfg: DictConfig, runner: Runner) -> None:
    """The stages that are still to run, in order, into ``runner``."""
    datasets = collect_datasets(cfg, runner)
    test = datasets.get(cfg.test) if cfg.test else None
    results, probes = [], {}
    encoders = {}
    if cfg.probe and not cfg.drive:
        # each pre-training seed's encoders probed as soon as they are trained: an
        # experiment cut short has its first seeds' rows whole
        labelled = labelled_subsets(cfg, datasets, runner)
        for seed in pretrain_seeds(cfg):
            trained = pretrain(cfg, datasets, runner, seeds=[seed]) if cfg.pretrain else {}
            for label, by_seed in trained.items():
                encoders.setdefault(label, {}).update(by_seed)
            probes = probe(cfg, trained, labelled, test, runner)
        results = [p.folder for p in probes.values()]
    else:
        encoders = pretrain(cfg, datasets, runner) if cfg.pretrain else {}
        if cfg.probe:
            labelled = labelled_subsets(cfg, datasets, runner)
            lent = lent_rows(cfg, probe_rows(cfg, encoders, labelled, test)) if cfg.drive else {}
            probes = probe(cfg, encoders, labelled, test, runner, lent)
            results = [p.folder for p in probes.values()]
    labels = []
    if cfg.drive:
        driven = drive(cfg, encoders, probes, runner)
        results = [folder for folder, _ in driven]
        labels = report_labels(driven)
    if results:  # the rows' folders in the config's order, which the table keeps
        title = cfg.title.replace("\\", "\\\\").replace("'", "\\'")  # quoted: titles hold , ( ) :
        runner("report", ["arl-report", f"runs=[{','.join(map(str, results))}]", f"title='{title}'",
                          f"name={cfg.name}_{cfg.scale.name}", *labels,
                          f"out_dir={cfg.report.dir}"])
    # the pre-training loss curves, one picture per table: every encoder that has its
    # training logs, or gets them in this invocation (an untrained one's folder is passed
    # over by the report)
    trained = [str(p.parent) for seeds in encoders.values() for p in seeds.values()
               if p.parent.joinpath("logs").is_dir() or not p.exists()]
    if trained and cfg.pretrain:
        runner("report loss", ["arl-report", "kind=loss", f"runs=[{','.join(dict.fromkeys(trained))}]",
                               f"name={cfg.name}_{cfg.scale.name}_loss", f"out_dir={cfg.report.dir}"])


def run(cfg: DictConfig, out: Path) -> dict:
    cfg = check_recipe(cfg)
    runner = Runner(out)
    queue(cfg, runner)
    if cfg.status:  # reads the folder, writes nothing
        print(status_report(cfg.name, out, cfg.scale.name, runner.stages))
        return {"experiment": cfg.name, "scale": cfg.scale.name, "left": [s.name for s in runner.stages]}
    out.mkdir(parents=True, exist_ok=True)
    (out / "config.yaml").write_text(OmegaConf.to_yaml(cfg, resolve=True))
    if cfg.dry_run:
        runner.dry_run()
        return {"experiment": cfg.name, "scale": cfg.scale.name, "commands": str(runner.log_path)}
    report = Path(cfg.report.dir)
    summary = Summary(out / "summary.json", cfg, report)
    runner.run(summary)
    done = summary.write(finished=True)
    log.info("%s done in %.0f s (%.0f s over all invocations); tables in %s", cfg.name,
             summary.invocation["seconds"], done["seconds"], report)
    return done
