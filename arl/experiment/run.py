"""arl-experiment: one of the paper's experiments, end to end, as one resumable command.

Each stage is run as the stage's own command (``arl-collect``, ``arl data subset``,
``arl-train -m``, ``arl-probe -m``, ``arl-drive -m``, ``arl-report``), so that a
Hydra launcher (``launcher=submitit_slurm``) sends the training and probing sweeps to
a cluster unchanged, and so that what ran can be rerun by hand from the log. A stage
whose outputs exist is not redone: rerunning the command after an interruption picks
up where it stopped (arl-train itself resumes a half-trained encoder). The stages are
planned first (``queue``), so that a run shows its count and time left, and
``status=true`` what is done and left, without running anything.
"""

from __future__ import annotations

import logging
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from arl.config import ConfigError, check_keys
from arl.experiment.runner import Runner
from arl.experiment.stages import collect_datasets, drive, labelled_subsets, pretrain, pretrain_seeds, probe
from arl.experiment.status import report as status_report
from arl.experiment.summary import Summary

log = logging.getLogger("arl.experiment")
TOP_LEVEL = {"stage", "recipe", "scale", "name", "title", "datasets", "pretrain", "labelled", "test",
             "probe", "drive", "report", "out_dir", "dataset_dir", "pretrain_dir", "launcher", "workers", "dry_run",
             "status"}
# the sections of a recipe that are lists or maps of their own
PRETRAIN_ROW = {"label", "objective", "dataset", "package"}
DRIVE = {"traffic", "conditions", "end_to_end"}
PROBE = {"mode", "seeds", "inputs", "encoder_seeds"}


def check_recipe(cfg: DictConfig) -> None:
    check_keys(cfg, TOP_LEVEL, "")
    for i, row in enumerate(cfg.pretrain):
        check_keys(row, PRETRAIN_ROW, f"pretrain[{i}].")
    if cfg.drive:
        check_keys(cfg.drive, DRIVE, "drive.")
    if cfg.probe:
        check_keys(cfg.probe, PROBE, "probe.")
        if cfg.probe.get("encoder_seeds", "all") not in ("all", "first"):
            raise ConfigError(f"probe.encoder_seeds: '{cfg.probe.encoder_seeds}' is not one of all, first")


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
        results = list(probes.values())
    else:
        encoders = pretrain(cfg, datasets, runner) if cfg.pretrain else {}
        if cfg.probe:
            probes = probe(cfg, encoders, labelled_subsets(cfg, datasets, runner), test, runner)
            results = list(probes.values())
    if cfg.drive:
        results = drive(cfg, encoders, probes, runner)
    if results:  # the rows' folders in the config's order, which the table keeps
        title = cfg.title.replace("\\", "\\\\").replace("'", "\\'")  # quoted: titles hold , ( ) :
        runner("report", ["arl-report", f"runs=[{','.join(map(str, results))}]", f"title='{title}'",
                          f"name={cfg.name}_{cfg.scale.name}",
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
    check_recipe(cfg)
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
