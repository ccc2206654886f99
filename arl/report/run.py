"""arl-report: turn run folders into the paper's tables (markdown, LaTeX, CSV)."""

from __future__ import annotations

import json
import logging
from pathlib import Path

from omegaconf import DictConfig, ListConfig

from arl.config import ConfigError
from arl.report.driving import driving_table, format_table, results_files
from arl.report.probes import find_runs, probe_table
from arl.report.table import SMOKE_NOTE, latex_text, smoke_scale, to_csv, to_latex, to_markdown
from arl.schema.report import Report
from arl.schema.typed import typed

log = logging.getLogger("arl.report")


def _folders(runs) -> list[str]:
    if isinstance(runs, (list, ListConfig)):
        return [str(r) for r in runs]
    return [s for s in str(runs).split(",") if s]


def tables(kind: str, folders: list[str], title: str, progress: bool | None = False,
           labels: list[str] | None = None) -> dict[str, str]:
    """The table in each format: probe runs give Tables 1/2, driving runs Tables 3/4
    (whose markdown adds the mean route completion below the success rates)."""
    if kind == "auto":
        kind = "drive" if any(next(Path(f).rglob("results.json"), None) for f in folders) else "probe"
    if kind == "probe":
        if labels:
            raise ConfigError("labels: row names are for driving tables; these are probe runs (named by their label)")
        rows, columns = probe_table(folders, progress)
        note = SMOKE_NOTE if smoke_scale(_probe_sources(folders)) else ""
        return {"md": to_markdown(rows, columns, title, note), "tex": to_latex(rows, columns, title, note),
                "csv": to_csv(rows, columns)}
    if kind == "drive":
        rows = driving_table(folders, progress=progress, labels=labels)
        if not rows:
            raise FileNotFoundError(f"no arl-drive runs (results.json) under {', '.join(folders)}")
        note = f"\n{SMOKE_NOTE}\n" if smoke_scale(_drive_sources(folders)) else ""
        md = format_table(rows, "markdown")
        md = f"**{title}**\n\n{md}" if title else md
        completion = format_table(driving_table(folders, "route_completion", labels=labels), "markdown",
                                  "route_completion")
        tex = format_table(rows, "latex")
        if note:
            tex += f"{{\\footnotesize {latex_text(SMOKE_NOTE)}\\par}}\n"
        return {"md": f"{md}\nMean route completion (%):\n\n{completion}{note}", "tex": tex,
                "csv": format_table(rows, "csv")}
    raise ConfigError(f"kind: '{kind}' is not one of auto, probe, drive, loss")


def _probe_sources(folders: list[str]) -> list[str]:
    """The run folders, their data sets and encoders: what says a table's scale."""
    out = list(folders)
    for run in find_runs(folders):
        about = json.loads((run / "probe.json").read_text())
        out += [str(run), *(str(about.get(k) or "") for k in ("train", "test", "encoder_ckpt"))]
    return out


def _drive_sources(folders: list[str]) -> list[str]:
    out = list(folders)
    for path in results_files(folders):
        agent = json.loads(path.read_text()).get("agent")
        out += [str(path.parent), str(agent.get("model_ckpt") or "") if isinstance(agent, dict) else ""]
    return out


def _labels(cfg: DictConfig, folders: list[str]) -> list[str]:
    """A row name per run folder, or none."""
    labels = [str(x) for x in cfg.labels]
    if labels and len(labels) != len(folders):
        raise ConfigError(f"labels: {len(labels)} given for {len(folders)} runs; give one per entry of runs "
                          "('' keeps a run's own label)")
    return labels


def check_config(cfg: DictConfig) -> DictConfig:
    """The config typed (arl.schema.report)."""
    return typed(cfg, Report)


def run(cfg: DictConfig, out: Path) -> str:
    cfg = check_config(cfg)
    folders = _folders(cfg.runs)
    for f in folders:
        if not Path(f).exists():
            raise ConfigError(f"runs: {f} does not exist")
    labels = _labels(cfg, folders)
    out.mkdir(parents=True, exist_ok=True)
    if cfg.kind == "loss":  # the pre-training loss curves of arl-train runs: a figure and its plateau table
        if labels:
            raise ConfigError("labels: row names are for driving tables, not kind=loss")
        from arl.report import curves

        rows = curves.summary(folders)
        curves.plot(rows, out / f"{cfg.name}.png", cfg.title)
        (out / f"{cfg.name}.csv").write_text(curves.to_csv(rows))
        log.info("wrote %s/%s.{png,csv}", out, cfg.name)
        return curves.to_csv(rows)
    written = tables(cfg.kind, folders, cfg.title, None if cfg.progress else False, labels)  # a bar on a terminal
    for ext, text in written.items():
        (out / f"{cfg.name}.{ext}").write_text(text)
    md = written["md"]
    print(md)
    log.info("wrote %s/%s.{md,tex,csv}", out, cfg.name)
    return md
