"""arl-report: turn run folders into the paper's tables (markdown, LaTeX, CSV)."""

from __future__ import annotations

import logging
from pathlib import Path

from omegaconf import DictConfig, ListConfig

from arl.config import ConfigError, check_keys
from arl.report.probes import probe_table
from arl.report.table import to_csv, to_latex, to_markdown

log = logging.getLogger("arl.report")
TOP_LEVEL = {"task", "runs", "kind", "title", "name", "out_dir"}


def _folders(runs) -> list[str]:
    if isinstance(runs, (list, ListConfig)):
        return [str(r) for r in runs]
    return [s for s in str(runs).split(",") if s]


def build(kind: str, folders: list[str]):
    if kind == "auto":
        kind = "drive" if any(list(Path(f).rglob("results.json")) or Path(f, "results.json").exists()
                              for f in folders) else "probe"
    if kind == "probe":
        return probe_table(folders)
    if kind == "drive":
        from arl.drive.report import driving_table
        return driving_table(folders)
    raise ConfigError(f"kind: '{kind}' is not one of auto, probe, drive")


def run(cfg: DictConfig, out: Path) -> str:
    check_keys(cfg, TOP_LEVEL, "")
    folders = _folders(cfg.runs)
    for f in folders:
        if not Path(f).exists():
            raise ConfigError(f"runs: {f} does not exist")
    rows, columns = build(cfg.kind, folders)
    out.mkdir(parents=True, exist_ok=True)
    md = to_markdown(rows, columns, cfg.title)
    (out / f"{cfg.name}.md").write_text(md)
    (out / f"{cfg.name}.tex").write_text(to_latex(rows, columns, cfg.title))
    (out / f"{cfg.name}.csv").write_text(to_csv(rows, columns))
    print(md)
    log.info("wrote %s/%s.{md,tex,csv}", out, cfg.name)
    return md
