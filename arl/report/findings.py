"""``docs/results/findings.md``: each of the paper's claims, tested on run folders.

A verdict is computed from the runs, never typed in. The claims are data: each recipe
declares those its table tests (``claims:`` in its YAML; ``arl.report.claims`` builds
their comparisons), and the recipes come from the config composition, so a recipe of an
``arl.conf`` package brings its own. ``arl.report.stats`` has the tests, Holm's correction
over a claim's comparisons and the verdict rule (``RULE`` states them on the page). This
module reads the run folders and writes the page.
"""

from __future__ import annotations

import csv
import functools
import json
from dataclasses import dataclass
from pathlib import Path
from typing import List

from omegaconf import MISSING, DictConfig, OmegaConf

from arl.atomic import write_bytes
from arl.config import ConfigError, conf_dir
from arl.report.claims import Finding, Runs, check, finding, recipes_read, stage_of
from arl.report.driving import encoder_seed, technique
from arl.report.probes import find_runs
from arl.report.stats import ALPHA, RULE, TESTS
from arl.schema.experiment import Claim
from arl.schema.typed import typed

# ---- reading the runs


def probe_rows(folder: Path, inputs: str = "joint") -> dict[str, list[dict]]:
    """Row label -> the metrics.json of each of its runs (an experiment's probe/ folder)
    whose probe saw ``inputs`` (the paper's ``joint``, or the ``image``-only control)."""
    rows: dict[str, list[dict]] = {}
    if not folder.exists():
        return rows
    for run in find_runs([folder]):
        about = json.loads((run / "probe.json").read_text())
        if about.get("inputs", "joint") == inputs:
            rows.setdefault(about["label"], []).append(json.loads((run / "metrics.json").read_text()))
    return rows


@dataclass
class DriveRun:
    """One results.json and its episodes.csv: (route, weather, episode seed, repetition) ->
    the episode's row, the key by which two rows' episodes pair."""

    result: dict
    episodes: dict[tuple[str, str, str, str], dict]


def drive_rows(folder: Path) -> dict[str, dict[tuple[str, str, int], DriveRun]]:
    """Row label -> (condition "town weather", traffic, seed) -> its run (an experiment's
    drive/ folder). ``seed`` is the rank of the run's pre-training seed among its row's
    (arl.report.driving.encoder_seed; 0 for a row driven from one), so that two rows pair
    seed by seed whatever seeds each was pre-trained with."""
    found: dict = {}
    if not folder.exists():
        return {}
    for path in sorted(folder.rglob("results.json")):
        r = json.loads(path.read_text())
        with open(path.parent / "episodes.csv", newline="") as fh:
            episodes = {(e["route"], e["weather"], e["seed"], e["repetition"]): e for e in csv.DictReader(fh)}
        seed = encoder_seed(path.relative_to(folder))
        found.setdefault(technique(r), {})[(f"{r['town']} {r['weather']}", r["traffic"], seed)] = DriveRun(r, episodes)
    rows = {}
    for label, runs in found.items():
        rank = {s: i for i, s in enumerate(sorted({s for *_, s in runs}, key=lambda s: -1 if s is None else s))}
        rows[label] = {(c, t, rank[s]): run for (c, t, s), run in runs.items()}
    return rows


def _rows(folder: Path, stage: str) -> dict:
    return probe_rows(folder) if stage == "probe" else drive_rows(folder)


# ---- the recipes and their claims


@dataclass
class _Claims:
    """A recipe's claims, typed on their own (a recipe built in code holds only what its claims read)."""

    claims: List[Claim] = MISSING


def claims_of(name: str, recipes: dict[str, DictConfig]) -> list:
    """Recipe ``name``'s declared claims (of ``recipes``, name -> config), typed
    (``arl.schema.experiment.Claim``) and checked: a wrong key or value is one line naming
    the recipe and the key."""
    declared = OmegaConf.to_container(recipes[name], resolve=False).get("claims") or []
    try:
        checked = typed(OmegaConf.create({"claims": declared}), _Claims)
        found = OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(_Claims), checked)).claims  # with defaults
        for i, claim in enumerate(found):
            check(claim, f"claims[{i}]", name, recipes)
    except ConfigError as exc:
        raise ConfigError(f"recipe {name}: {exc}") from None
    return list(found)


@functools.lru_cache(maxsize=4)
def composed_recipes(scale: str) -> dict[str, DictConfig]:
    """Every recipe of the config group ``recipe`` (arl's and those of ``arl.conf``
    packages) composed as arl-experiment composes it at ``scale``: name -> config."""
    from hydra import compose, initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra
    from hydra.errors import HydraException

    GlobalHydra.instance().clear()
    try:
        with initialize_config_dir(config_dir=conf_dir(), version_base="1.3"):
            names = GlobalHydra.instance().config_loader().get_group_options("recipe")
            found = {}
            for option in names:
                cfg = compose("reproduce", overrides=[f"recipe={option}", f"scale={scale}"])
                found[str(cfg.name)] = cfg
    except HydraException as exc:
        raise ConfigError(str(exc).strip().splitlines()[0]) from None
    finally:
        GlobalHydra.instance().clear()
    return found


def borrowed_row(spec: str) -> tuple[str, str, Path]:
    """``EXPERIMENT:LABEL=FOLDER`` -> (experiment, label, folder): a row of EXPERIMENT that
    another experiment ran with the same commands (Table 4's "five hours labels, 50 h data"
    is Table 3's BC row), read from FOLDER under EXPERIMENT's name for it."""
    name, sep, rest = spec.partition(":")
    label, eq, folder = rest.partition("=")
    if not (sep and eq and label.strip() and folder.strip()):
        raise ConfigError(f"--row {spec!r}: expected EXPERIMENT:LABEL=FOLDER")
    return name, label.strip(), Path(folder.strip())


def _borrow(rows: dict, label: str, folder: Path, stage: str) -> None:
    """``rows[label]``: the one row whose runs ``folder`` holds."""
    found = _rows(folder, stage)
    if len(found) != 1:
        what = f"the rows {', '.join(map(repr, found))}" if found else f"no {stage} runs"
        raise FileNotFoundError(f"{folder}: one row's {stage} runs expected for {label!r}, found {what}")
    rows[label] = next(iter(found.values()))


def findings(experiments: Path, scale: str, ground_truth: Path | None,
             borrowed: list[tuple[str, str, Path]] = (), recipes: dict[str, DictConfig] | None = None) -> list[Finding]:
    """Every claim the recipes declare (``recipes``: name -> config; default every recipe
    composed at ``scale``), tested on the runs of ``experiments/<name>_<scale>``, in the
    order of their keys. A claim whose comparisons are all of optional rows not run (the
    later peers without arl-peers) is left off."""
    recipes = composed_recipes(scale) if recipes is None else recipes
    declared = {name: claims_of(name, recipes) for name in recipes}
    read = list(dict.fromkeys(r for name, claims in declared.items() for r in recipes_read(claims, name)))
    runs = {name: Runs(recipes[name], stage_of(recipes[name]),
                       _rows(Path(experiments) / f"{name}_{scale}" / stage_of(recipes[name]), stage_of(recipes[name])))
            for name in read}
    for name, label, folder in borrowed:
        if name not in runs:
            raise ConfigError(f"--row {name}:{label}={folder}: unknown experiment {name!r}; the claims read "
                              f"{', '.join(runs)}")
        _borrow(runs[name].rows, label, folder, runs[name].stage)
    gt = [json.loads(p.read_text()) for p in sorted(Path(ground_truth).rglob("results.json"))] if ground_truth else []
    out = [finding(claim, runs, name, gt) for name, claims in declared.items() for claim in claims]
    keys = [f.key for f in out if f is not None]
    if len(set(keys)) != len(keys):
        twice = sorted({k for k in keys if keys.count(k) > 1})
        raise ConfigError(f"claims: key {twice[0]!r} is declared twice; each claim needs its own")
    return sorted((f for f in out if f is not None), key=lambda f: f.key)


# ---- the page


def sources(experiments: Path, ground_truth: Path | None, borrowed: list[tuple[str, str, Path]] = ()) -> str:
    """Where the page's runs are, so that the page says what made it."""
    text = f"Runs: the experiment folders under `{experiments}`"
    text += f", the ground truth in `{ground_truth}`" if ground_truth else ", no ground-truth run"
    if borrowed:
        text += "; rows run by another experiment: " + "; ".join(
            f"{name}'s \"{label}\" from `{folder}`" for name, label, folder in borrowed)
    return text + "."


def to_markdown(items: list[Finding], scale: str, source: str = "") -> str:
    lines = [f"# The paper's findings on ARL-Town, {scale} scale", "", RULE]
    lines += [source, ""] if source else []
    lines += ["| | claim | verdict |", "|---|---|---|"]
    lines += [f"| ({f.key}) | {f.claim} | **{f.verdict}** |" for f in items]
    for f in items:
        lines += ["", f"## ({f.key}) {f.claim}: {f.verdict}", "", f"> {f.quote}", "", f"From {f.source}."]
        if f.comparisons:
            tests = dict.fromkeys(c.test for c in f.comparisons if c.tested)  # in the order the table meets them
            judged = f.outcomes()
            lines += [f"Tests: {'; '.join(f'{t}: {TESTS[t]}' for t in tests) or 'none yet'}; Holm's correction over "
                      f"the claim's, alpha {ALPHA}.", "",
                      "| metric | row | mean ± std | against | mean ± std | | test | p | Holm p | outcome "
                      "| runs for 80 % power |", "|---|---|---|---|---|---|---|---|---|---|---|"]
            lines += [c.line(outcome, q) for c, (outcome, q) in zip(f.comparisons, judged)]
            missing = sum(outcome == "missing" for outcome, _ in judged)
            if missing:
                lines += ["", f"{missing} of {len(f.comparisons)} comparisons missing: the verdict waits for their "
                          "runs."]
            for state, why in (("no events", "the rows never met what is counted; not counted"),
                               ("no spread", "no seed-to-seed spread to test against; counted as neither")):
                hit = [c for c, (outcome, _) in zip(f.comparisons, judged) if outcome == state]
                if hit:
                    lines += ["", f"{len(hit)} of {len(f.comparisons)} comparisons with {state} ({why}: "
                              f"{', '.join(f'{c.metric} {c.a} vs {c.b}' for c in hit)})."]
        if f.note:
            lines += ["", f.note]
    return "\n".join(lines) + "\n"


def write(experiments: Path, scale: str, out: Path, ground_truth: Path | None = None,
          borrowed: list[tuple[str, str, Path]] = (), recipes: dict[str, DictConfig] | None = None) -> str:
    """The page, written whole to ``out``; a mistyped folder is refused before it is
    written, as a page of nothing but "missing" would replace a page of results."""
    recipes = composed_recipes(scale) if recipes is None else recipes
    folders = [Path(experiments) / f"{name}_{scale}" for name in recipes]
    if not Path(experiments).is_dir():
        raise ConfigError(f"--experiments: {experiments} is not a folder")
    if not any(folder.is_dir() for folder in folders):
        example = next(name for name in recipes if claims_of(name, recipes))
        raise ConfigError(f"--experiments: {experiments} holds no experiment folder of scale {scale} "
                          f"(such as {example}_{scale})")
    if ground_truth is not None and not Path(ground_truth).is_dir():
        raise ConfigError(f"--ground-truth: {ground_truth} is not a folder")
    text = to_markdown(findings(experiments, scale, ground_truth, borrowed, recipes), scale,
                       sources(experiments, ground_truth, borrowed))
    write_bytes(out, text.encode())
    return text
