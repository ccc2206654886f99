"""Running an experiment's stage commands, each logged before it runs."""

from __future__ import annotations

import logging
import shlex
import subprocess
import time
from pathlib import Path

from arl.config import ConfigError
from arl.experiment.summary import Summary

log = logging.getLogger("arl.experiment")


class Runner:
    """Runs stage commands, logging each into the experiment folder and its time into the
    summary (none on a dry run, which runs nothing)."""

    def __init__(self, out: Path, summary: Summary | None):
        self.log_path, self.summary = out / "commands.log", summary

    def __call__(self, stage: str, cmd: list[str]) -> None:
        line = " ".join(shlex.quote(c) for c in cmd)
        log.info("[%s] %s", stage, line)
        with open(self.log_path, "a") as fh:
            fh.write(f"# {stage}\n{line}\n")
        if self.summary is None:
            return
        t0 = time.perf_counter()
        try:
            proc = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        except BaseException:  # Ctrl-C: the invocation's time so far is kept
            self.summary.write()
            raise
        if proc.returncode != 0:
            self.summary.write()
            tail = proc.stderr.strip().splitlines()[-1:] or ["(no output)"]
            raise ConfigError(f"stage {stage} failed ({proc.returncode}): {tail[0]}  [command: {line}]")
        self.summary.stage_done(stage, time.perf_counter() - t0)
