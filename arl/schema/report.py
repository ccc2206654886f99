"""arl-report's config (conf/report.yaml)."""

from dataclasses import dataclass
from typing import Any

from omegaconf import MISSING

from arl.schema.fields import needed, one_of


@dataclass
class Report:
    stage: str = MISSING
    runs: Any = needed("a folder of run folders or a list of them, e.g. runs=runs/probe")  # one or a list
    kind: str = one_of("auto", "probe", "drive", "loss")
    labels: list[str] = MISSING  # a driving table's row name per entry of runs ('' keeps the run's)
    title: str = MISSING
    name: str = MISSING
    progress: bool = MISSING
    out_dir: str = MISSING
