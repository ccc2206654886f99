"""The stages of an experiment as stage commands: collect (or reuse) its datasets, cut
the labelled subsets, pre-train, probe, drive. Each function skips what exists already
and returns the folders the next stage reads."""

from __future__ import annotations

import hashlib
import logging
import re
from pathlib import Path
from typing import NamedTuple

from arl.config import ConfigError
from arl.experiment.runner import Runner
from arl.report.probes import INPUTS_SUFFIX, labelled_row

log = logging.getLogger("arl.experiment")


def _hydra_value(value) -> str:
    return "null" if value is None else str(value)


def _hydra_string(value: str) -> str:
    """A string as one Hydra override value: under ``-m`` an unquoted comma is a sweep
    ("label=five hours labels, 5 h data" would launch a job per side of it). Plain words
    stay unquoted, so that commands.log reads as a user would type it."""
    if re.fullmatch(r"[\w./-]+( [\w./-]+)*", value):
        return value
    # Hydra's quoted strings: a quote is escaped, and so are the backslashes before one
    # (or before the closing quote); any other backslash is kept as it is
    escaped = re.sub(r"(\\+)(?='|$)", lambda m: m.group(1) * 2, value).replace("'", "\\'")
    return f"'{escaped}'"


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
    """"half hour labels, 50 h data (no speed)" -> half_hour_labels_50_h_data_no_speed."""
    return re.sub(r"[(),]", "", row).replace(" ", "_")


def _args_hash(args: list[str]) -> str:
    return hashlib.sha256("\n".join(sorted(args)).encode()).hexdigest()[:10]


def pretrain_seeds(cfg) -> list[int]:
    """The pre-training seeds of this experiment: the scale's, or only its first where the
    recipe drives (the paper drives one encoder per row)."""
    seeds = [int(x) for x in cfg.scale.pretrain_seeds]
    return seeds[:1] if cfg.probe and cfg.probe.get("encoder_seeds") == "first" else seeds


def row_seeds(cfg, row) -> list[int]:
    """A pre-training row's seeds: the experiment's, or only its first where the row says
    ``encoder_seeds: first``."""
    seeds = pretrain_seeds(cfg)
    return seeds[:1] if row.get("encoder_seeds") == "first" else seeds


def _installed(row) -> bool:
    """Whether a row's objective is installed. A row that names the ``package`` its
    objective comes from (an outside one, such as arl-peers) is left out without it; any
    other objective must be installed."""
    from arl.registry import registry

    objectives = registry("objectives")
    if row.objective in objectives:
        return True
    if row.get("package"):
        return False
    raise ConfigError(f"pretrain: row '{row.label}': unknown objective '{row.objective}'; "
                      f"installed: {', '.join(objectives.names())} (a row of an outside package's objective "
                      f"says package: NAME, and is left out where it is not installed)")


def pretrain(cfg, datasets: dict[str, Path], run: Runner, seeds: list[int] | None = None,
             quiet: bool = False) -> dict[str, dict[int, Path]]:
    """Encoders by row label and pre-training seed; one arl-train multirun per dataset and seed.

    Encoders live in ``pretrain_dir``, shared between experiments, in a folder named
    after the dataset and a hash of the training arguments (the seed excluded), one
    subfolder per objective and seed: Tables 1, 3 and 4 pre-train the same encoders on
    the same data, and each is trained once. ``seeds``: only these (default: all the
    experiment's). ``quiet``: no line for the rows left out (another experiment's plan).
    """
    s = cfg.scale
    several = len(pretrain_seeds(cfg)) > 1
    seeds = pretrain_seeds(cfg) if seeds is None else seeds
    encoders, todo, folders = {}, {}, {}
    # queue() passes here once per seed: a row left out is said on the first pass only
    first_pass = seeds[:1] == pretrain_seeds(cfg)[:1] and not quiet

    def skip(row, why: str, *args) -> None:
        if first_pass:
            log.info("row %s skipped: " + why, row.label, *args)

    for row in cfg.pretrain:
        if row.objective == "imagenet" and not s.imagenet:
            skip(row, "the %s encoder has no ImageNet weights", s.encoder)
            continue
        if not _installed(row):
            skip(row, "objective '%s' comes from %s, which is not installed", row.objective, row.package)
            continue
        if row.dataset not in folders:
            args = [f"encoder={s.encoder}", f"trainer={s.trainer}", f"trainer.max_steps={s.pretrain_steps}",
                    f"data.batch_size={s.batch_size}", f"data.train={datasets[row.dataset]}",
                    f"data.num_workers={s.loader_workers}", f"data.cameras=[{','.join(s.cameras)}]",
                    f"++objective.lr_milestones=[{s.lr_halve_at}]"]
            folders[row.dataset] = (Path(cfg.pretrain_dir) / f"{datasets[row.dataset].name}_{_args_hash(args)}", args)
        folder, _ = folders[row.dataset]
        encoders[row.label] = {seed: folder / row.objective / f"seed{seed}" / "encoder.pt" for seed in seeds
                               if seed in row_seeds(cfg, row)}
        for seed, path in encoders[row.label].items():
            if not path.exists():
                todo.setdefault((seed, row.dataset), []).append(row.objective)
    # one multirun per seed, the first seed first: a table cut short has every objective
    # of its first seeds, and its mean over them
    for (seed, key), objectives in sorted(todo.items(), key=lambda item: item[0][0]):
        folder, args = folders[key]
        objectives = list(dict.fromkeys(objectives))
        run(f"pretrain {key}" + (f" seed {seed}" if several else ""), [
            "arl-train", "-m", f"objective={','.join(objectives)}", f"seed={seed}", *args, f"out_dir={folder}",
            "hydra.sweep.subdir=${objective.name}/seed${seed}", *_launcher(cfg)])
    return encoders


def probe_seeds(cfg) -> list[int]:
    """Probe seeds per encoder: the scale's where it sets them (one per encoder when it
    pre-trains several), else the recipe's."""
    seeds = cfg.scale.get("probe_seeds") or cfg.probe.seeds
    return [int(x) for x in seeds]


def probe_folder(cfg, name: str, encoder_seed: int, probes: Path | None = None) -> Path:
    """probe/NAME/seedP with one pre-training seed; probe/NAME/encoder_seedE/seedP with
    several (``probes``: the probe/ folder, by default this experiment's)."""
    folder = (Path(cfg.out_dir) / "probe" if probes is None else probes) / name
    return folder / f"encoder_seed{encoder_seed}" if len(pretrain_seeds(cfg)) > 1 else folder


def _finetune(scale, mode: str, inputs: str) -> list[str]:
    """The scale's measures against the inertia problem, for a fine-tuning: speed dropout
    only where the heads see the speed (arl-probe refuses it elsewhere)."""
    if mode != "finetune":
        return []
    f = scale.finetune
    args = [f"speed_loss={f.speed_loss}", *(f"augment.{k}={v}" for k, v in f.augment.items()), f"balance={f.balance}"]
    return [*args, f"speed_dropout={f.speed_dropout}"] if inputs == "joint" else args


class ProbeRow(NamedTuple):
    folder: Path  # probe/NAME, the row's runs
    encoder_seeds: tuple[int, ...]  # the pre-training seeds it is fine-tuned from
    label: str  # the row's name in its runs: this experiment's, or its lender's (arl.experiment.borrow)
    base: str  # the label arl-probe is given (the row's name less its probe input's suffix)
    commands: dict  # encoder seed -> its arl-probe arguments less the seeds, label and folder

    def driven(self) -> Path:
        """The folder of the row's drives, beside its probe folder."""
        return experiment_of(self.folder) / "drive" / _folder_name(self.label)


def experiment_of(row_folder: Path) -> Path:
    """The experiment folder of a row's folder, ``<experiment>/probe/NAME`` or
    ``<experiment>/drive/NAME``: a borrowed row's is its lender's."""
    return row_folder.parent.parent


def _lender(cfg, row) -> str:
    """What a borrowed row's (ProbeRow's or Agent's) stage names add: " (table3_driving_cpu's)"."""
    experiment = experiment_of(row.folder)
    return "" if experiment == Path(cfg.out_dir) else f" ({experiment.name}'s)"


def probe_rows(cfg, encoders: dict[str, dict[int, Path]], labelled: dict[str, Path], test: Path) -> dict[str, ProbeRow]:
    """The probe rows this experiment plans, by name (one per encoder, labelled set and
    probe input), whatever of them is done."""
    s, p = cfg.scale, cfg.probe
    inputs = p.get("inputs") or ["joint"]
    rows = {}
    for key, labels in labelled.items():
        for label, ckpts in encoders.items():
            for what in [inputs] if isinstance(inputs, str) else inputs:
                base = label if len(labelled) == 1 else labelled_row(key, label)
                row = base + INPUTS_SUFFIX.get(what, f" ({what})")
                commands = {seed: [f"encoder_ckpt={ckpt}", f"mode={p.mode}", f"inputs={what}", f"data.train={labels}",
                                   f"data.test={test}", f"steps={s.probe_steps[p.mode]}",
                                   f"batch_size={s.probe_batch_size}", *_finetune(s, p.mode, what),
                                   f"trainer={s.trainer}", f"data.num_workers={s.loader_workers}"]
                            for seed, ckpt in ckpts.items()}
                rows[row] = ProbeRow(Path(cfg.out_dir) / "probe" / _folder_name(row), tuple(ckpts), row, base,
                                     commands)
    return rows


def probe(cfg, encoders: dict[str, dict[int, Path]], labelled: dict[str, Path], test: Path,
          run: Runner, lent: dict[str, ProbeRow] | None = None) -> dict[str, ProbeRow]:
    """Probe runs by row name, the encoders' seeds and the probe seeds in subfolders.
    ``probe.inputs`` (default joint, the paper's) may add the image-only control, whose
    rows arl-report names "... (image only)". ``lent``: rows another experiment runs with
    the same commands, by this experiment's row name, run (once) in that one's folders."""
    several = len(pretrain_seeds(cfg)) > 1
    rows = {name: (lent or {}).get(name, row) for name, row in probe_rows(cfg, encoders, labelled, test).items()}
    for row in rows.values():
        for encoder_seed, args in row.commands.items():
            folder = probe_folder(cfg, row.folder.name, encoder_seed, row.folder.parent)
            seeds = [x for x in probe_seeds(cfg) if not (folder / f"seed{x}" / "metrics.json").exists()]
            if not seeds:
                continue
            run(f"probe {row.label}" + (f" encoder seed {encoder_seed}" if several else "") + _lender(cfg, row), [
                "arl-probe", "-m", f"seed={','.join(map(str, seeds))}", *args, f"label={_hydra_string(row.base)}",
                f"out_dir={folder}", "hydra.sweep.subdir=seed${seed}", "progress=true", *_launcher(cfg)])
    return rows


class Agent(NamedTuple):
    row: str  # its line in this experiment's table
    label: str  # the name its runs carry (its lender's, where the row is borrowed)
    seed: int | None  # the pre-training seed it drives from (None: the experiment has one)
    args: list[str]  # arl-drive's arguments that choose the agent
    folder: Path  # its drives' folder, a subfolder per pre-training seed where there are several


def drive_agents(cfg, encoders: dict[str, dict[int, Path]], probes: dict[str, ProbeRow]) -> list[Agent]:
    """An affordance driver per fine-tuned probe run, and the end-to-end driver of a BC
    pre-training run when asked for. With several pre-training seeds (``probe.encoder_seeds:
    all``) each row drives the model of every seed, so that a driving table compares
    pre-training methods over their seeds rather than one model each (the tables pool the
    seeds' results into mean and spread), a row of ``encoder_seeds: first`` from its first
    only; with one, the seed is None. A borrowed row drives in its lender's drive/ folder."""
    agents = []
    seeds, first_probe = pretrain_seeds(cfg), probe_seeds(cfg)[0]
    several, own = len(seeds) > 1, Path(cfg.out_dir) / "drive"
    for seed in seeds:
        tag = seed if several else None
        for row, p in probes.items():
            if seed in p.encoder_seeds:
                ckpt = probe_folder(cfg, p.folder.name, seed, p.folder.parent) / f"seed{first_probe}"
                agents.append(Agent(row, p.label, tag, ["agent=affordances", "affordances=model", f"model_ckpt={ckpt}"],
                                    p.driven()))
        for extra in cfg.drive.get("end_to_end") or []:
            if seed in encoders[extra]:
                name = f"{extra} end_to_end"
                agents.append(Agent(name, name, tag, ["agent=end_to_end", f"model_ckpt={encoders[extra][seed].parent}"],
                                    own / _folder_name(name)))
    return agents


def drive_args(cfg, town: str, weather: str) -> list[str]:
    """arl-drive's arguments for a condition that do not choose the agent or its folder."""
    s = cfg.scale
    return [f"town={town}", f"weather={weather}", f"routes={s.routes}", f"max_route_m={_hydra_value(s.max_route_m)}",
            f"repetitions={s.repetitions}", f"weathers_per_route={s.weathers_per_route}",
            f"blocked_s={_hydra_value(s.blocked_s)}", f"workers={cfg.workers}"]


def drive(cfg, encoders: dict[str, dict[int, Path]], probes: dict[str, ProbeRow],
          run: Runner) -> list[tuple[Path, str | None]]:
    """One arl-drive multirun per (agent, pre-training seed, condition) over the traffic
    levels it has no results.json for (a drive cut short runs again only its missing
    levels: each is tens of minutes at cpu scale). Returns the agents' folders in row
    order, the first seed's first (a table cut short has every row of its first seeds),
    each with the name this table gives it where its runs carry another (a borrowed row)."""
    d, rows = cfg.drive, {}
    for agent in drive_agents(cfg, encoders, probes):
        row = agent.folder
        rows.setdefault(row, agent.row if agent.row != agent.label else None)
        for cond in d.conditions:
            folder = (row if agent.seed is None else row / f"encoder_seed{agent.seed}") / f"{cond.town}_{cond.weather}"
            missing = [traffic for traffic in d.traffic if not (folder / traffic / "results.json").exists()]
            if not missing:
                continue
            seed = "" if agent.seed is None else f" encoder seed {agent.seed}"
            run(f"drive {agent.label}{seed} {cond.town} {cond.weather}" + _lender(cfg, agent), [
                "arl-drive", "-m", f"traffic={','.join(missing)}", *agent.args,
                *drive_args(cfg, cond.town, cond.weather), f"label={_hydra_string(agent.label)}", f"out_dir={folder}",
                "hydra.sweep.subdir=${traffic}", "progress=true", *_launcher(cfg)])
    return list(rows.items())


def report_labels(driven: list[tuple[Path, str | None]]) -> list[str]:
    """arl-report's ``labels`` argument for ``drive``'s rows: a borrowed row under this
    table's name for it, "" (its runs' label) for the others; none where nothing is borrowed."""
    if not any(name for _, name in driven):
        return []
    names = [_hydra_string(name) if name else "''" for _, name in driven]
    return [f"labels=[{','.join(names)}]"]
