"""The stages of an experiment as stage commands: collect (or reuse) its datasets, cut
the labelled subsets, pre-train, probe, drive. Each function skips what exists already
and returns the folders the next stage reads."""

from __future__ import annotations

import hashlib
import logging
from pathlib import Path

from arl.experiment.runner import Runner

log = logging.getLogger("arl.experiment")


def _hydra_value(value) -> str:
    return "null" if value is None else str(value)


def _launcher(cfg) -> list[str]:
    return [] if cfg.launcher in (None, "basic") else [f"hydra/launcher={cfg.launcher}"]


def collect_datasets(cfg, run: Runner) -> dict[str, Path]:
    paths = {}
    for key, preset in cfg.datasets.items():
        name = f"{cfg.scale.prefix}{preset}"
        path = Path(cfg.dataset_dir) / name
        paths[key] = path
        if (path / "manifest.json").exists():
            continue
        run(f"collect {name}", ["arl-collect", f"dataset={name}", f"out_dir={path}", f"workers={cfg.workers}",
                                "progress=true"])
    return paths


def labelled_subsets(cfg, datasets: dict[str, Path], run: Runner) -> dict[str, Path]:
    """Labelled sets by scale.labels key: a number is a fraction of the source, 'Nh' hours."""
    keys = cfg.labelled.labels
    keys = [keys] if isinstance(keys, str) else list(keys)
    src, out = datasets[cfg.labelled["from"]], {}
    for key in keys:
        size = str(cfg.scale.labels[key])
        flag = ["--hours", size[:-1]] if size.endswith("h") else ["--fraction", size]
        path = Path(cfg.dataset_dir) / f"{src.name}_labelled_{size}"
        if not (path / "manifest.json").exists():
            run(f"subset {key}", ["arl", "data", "subset", str(src), *flag, "--out", str(path), "--seed", "0",
                                  "--progress"])
        out[key] = path
    return out


def _folder_name(row: str) -> str:
    return row.replace(",", "").replace(" ", "_")


def _args_hash(args: list[str]) -> str:
    return hashlib.sha256("\n".join(sorted(args)).encode()).hexdigest()[:10]


def pretrain(cfg, datasets: dict[str, Path], run: Runner) -> dict[str, Path]:
    """Encoders by row label; one arl-train multirun per pre-training dataset.

    Encoders live in ``pretrain_dir``, shared between experiments, in a folder named
    after the dataset and a hash of the training arguments: Tables 1, 3 and 4 pre-train
    the same encoders on the same data, and each is trained once.
    """
    s = cfg.scale
    encoders, todo, folders = {}, {}, {}
    for row in cfg.pretrain:
        if row.objective == "imagenet" and not s.imagenet:
            log.info("row %s skipped: the %s encoder has no ImageNet weights", row.label, s.encoder)
            continue
        if row.dataset not in folders:
            args = [f"encoder={s.encoder}", f"trainer={s.trainer}", f"trainer.max_steps={s.pretrain_steps}",
                    f"data.batch_size={s.batch_size}", f"data.train={datasets[row.dataset]}",
                    f"data.num_workers={s.loader_workers}", f"data.cameras=[{','.join(s.cameras)}]",
                    f"++objective.lr_milestones=[{s.lr_halve_at}]"]
            folders[row.dataset] = (Path(cfg.pretrain_dir) / f"{datasets[row.dataset].name}_{_args_hash(args)}", args)
        folder, _ = folders[row.dataset]
        encoders[row.label] = folder / row.objective / "encoder.pt"
        if not encoders[row.label].exists() and row.objective not in todo.get(row.dataset, []):
            todo.setdefault(row.dataset, []).append(row.objective)
    for key, objectives in todo.items():
        folder, args = folders[key]
        run(f"pretrain {key}", ["arl-train", "-m", f"objective={','.join(objectives)}", *args, f"out_dir={folder}",
                                "hydra.sweep.subdir=${objective.name}", *_launcher(cfg)])
    return encoders


def probe(cfg, encoders: dict[str, Path], labelled: dict[str, Path], test: Path, run: Runner) -> dict[str, Path]:
    """Probe runs by row name (one row per encoder and labelled set); seeds in subfolders."""
    s, p = cfg.scale, cfg.probe
    rows = {}
    for key, labels in labelled.items():
        for label, ckpt in encoders.items():
            row = label if len(labelled) == 1 else f"{key.replace('_', ' ')} labels, {label}"
            folder = Path(cfg.out_dir) / "probe" / _folder_name(row)
            rows[row] = folder
            seeds = [seed for seed in p.seeds if not (folder / f"seed{seed}" / "metrics.json").exists()]
            if not seeds:
                continue
            run(f"probe {row}", [
                "arl-probe", "-m", f"seed={','.join(map(str, seeds))}", f"encoder_ckpt={ckpt}", f"mode={p.mode}",
                f"data.train={labels}", f"data.test={test}", f"steps={s.probe_steps[p.mode]}",
                f"batch_size={s.probe_batch_size}", f"label={row}", f"trainer={s.trainer}",
                f"data.num_workers={s.loader_workers}", f"out_dir={folder}", "hydra.sweep.subdir=seed${seed}",
                "progress=true", *_launcher(cfg)])
    return rows


def drive_agents(cfg, encoders: dict[str, Path], probes: dict[str, Path]) -> list[tuple[str, list[str]]]:
    """(row name, arl-drive arguments): an affordance driver per fine-tuned probe run, and
    the end-to-end driver of a BC pre-training run when asked for."""
    agents = []
    for row, folder in probes.items():
        agents.append((row, ["agent=affordances", "affordances=model",
                             f"model_ckpt={folder / f'seed{cfg.probe.seeds[0]}'}"]))
    for extra in cfg.drive.get("end_to_end", []):
        agents.append((f"{extra} end_to_end", ["agent=end_to_end",
                                               f"model_ckpt={Path(encoders[extra]).parent}"]))
    return agents


def drive(cfg, encoders: dict[str, Path], probes: dict[str, Path], run: Runner) -> list[Path]:
    """One arl-drive multirun over the traffic levels per (agent, condition); the agents'
    folders in row order."""
    root, d, rows = Path(cfg.out_dir) / "drive", cfg.drive, []
    for label, args in drive_agents(cfg, encoders, probes):
        rows.append(root / _folder_name(label))
        for cond in d.conditions:
            folder = rows[-1] / f"{cond.town}_{cond.weather}"
            if all((folder / traffic / "results.json").exists() for traffic in d.traffic):
                continue
            run(f"drive {label} {cond.town} {cond.weather}", [
                "arl-drive", "-m", f"traffic={','.join(d.traffic)}", *args, f"town={cond.town}",
                f"weather={cond.weather}", f"routes={cfg.scale.routes}",
                f"max_route_m={_hydra_value(cfg.scale.max_route_m)}",
                f"repetitions={cfg.scale.repetitions}",
                f"workers={cfg.workers}", f"label={label}", f"out_dir={folder}", "hydra.sweep.subdir=${traffic}",
                "progress=true",
                *_launcher(cfg)])
    return rows
