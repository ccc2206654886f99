"""Running an experiment's stage commands where a person can follow them.

The stage functions queue the commands (``runner(stage, cmd)``); ``run`` then runs them
in order, so that the count of stages and the time they will take are known before the
first starts. Each stage's whole output (stdout and stderr, its progress bars on) goes
to ``RUN/logs/<stage>.log``; the terminal gets a stage counter and one overall bar with
the time left and the stage's latest line, and a failure shows the stage's last lines
and its log. Without a terminal (a batch job, CI) the bar is off and a line starts and
ends each stage.
"""

from __future__ import annotations

import codecs
import collections
import logging
import os
import re
import shlex
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from tqdm import tqdm
from tqdm.contrib.logging import logging_redirect_tqdm

from arl.config import ConfigError
from arl.experiment.estimate import Estimates, Size, duration, stage_records, stage_size
from arl.experiment.status import Lock
from arl.experiment.summary import Summary

log = logging.getLogger("arl.experiment")
TAIL_LINES = 20     # shown when a stage fails
SNAPSHOT_S = 10.0   # a progress bar's redrawn line goes to the log at most this often
_ANSI = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]")
_BREAK = re.compile(r"(\r\n|\n|\r)")
_RECORD = re.compile(r"^\[\d{4}-[^\]]*\](\[[^\]]*\])*\s*(- )?")  # a log record's [time][logger][LEVEL] -
_ERROR = re.compile(r"error|exception|could not|cannot|failed", re.IGNORECASE)  # the line a failure names


def log_name(stage: str) -> str:
    """``drive bc town02 new`` -> ``drive_bc_town02_new.log``: a stage's name, file-safe."""
    return re.sub(r"[^A-Za-z0-9.-]+", "_", stage).strip("_.") + ".log"


@dataclass(frozen=True)
class Stage:
    name: str
    cmd: list[str]

    @property
    def line(self) -> str:
        return " ".join(shlex.quote(c) for c in self.cmd)


class Output:
    """A stage's output read as a terminal shows it: whole lines go to the log and the
    tail; a line that a progress bar redraws (ended by a bare carriage return) goes to
    the log only every ``SNAPSHOT_S`` seconds, and is the stage's current line."""

    def __init__(self, fh):
        self.fh, self.tail = fh, collections.deque(maxlen=TAIL_LINES)
        self.decoder = codecs.getincrementaldecoder("utf-8")(errors="replace")
        self.partial, self.current, self.snapshot_at = "", "", 0.0

    def feed(self, data: bytes) -> None:
        parts = _BREAK.split(self.partial + self.decoder.decode(data))
        self.partial = parts.pop()
        for text, end in zip(parts[0::2], parts[1::2]):
            text = _ANSI.sub("", text).rstrip()
            if end == "\r":
                self.current = text or self.current
                if text and time.monotonic() - self.snapshot_at >= SNAPSHOT_S:
                    self.snapshot_at = time.monotonic()
                    self.fh.write(text + "\n")
                continue
            self.fh.write(text + "\n")
            self.tail.append(text)
            self.current = text or self.current
        self.fh.flush()

    def close(self) -> None:
        if self.partial.strip():
            self.feed(b"\n")

    @property
    def latest(self) -> str:
        """The line a terminal would show now, without a log record's time and source."""
        return _RECORD.sub("", _ANSI.sub("", self.partial).strip() or self.current)


class _Display:
    """The overall bar on stderr (only on a terminal): the stage counter, the share of
    the estimated time done, the time left and the running stage's latest line. tqdm
    draws the line (and keeps log lines above it); the text is composed here."""

    def __init__(self):
        self.bar = tqdm(total=1, file=sys.stderr, disable=None, dynamic_ncols=True, bar_format="{desc}")
        self.enabled = not self.bar.disable
        self.t0, self.shown_at = time.perf_counter(), 0.0

    def show(self, desc: str, done_s: float, total_s: float, latest: str = "", force: bool = False) -> None:
        if not self.enabled or (not force and time.monotonic() - self.shown_at < 0.5):
            return
        self.shown_at = time.monotonic()
        share = min(1.0, done_s / max(total_s, 1e-9))
        filled = round(20 * share)
        self.bar.set_description_str(
            f"{desc} {share:4.0%}|{'█' * filled}{' ' * (20 - filled)}| {duration(time.perf_counter() - self.t0)}, "
            f"~{duration(total_s - done_s)} left | {latest}")

    def close(self) -> None:
        self.bar.close()


class Runner:
    """The experiment's stage commands, queued by the stage functions and run in order;
    each stage's time goes into the summary as soon as it ends."""

    def __init__(self, out: Path):
        self.out, self.stages = out, []
        self.log_path = out / "commands.log"

    def __call__(self, stage: str, cmd: list[str]) -> None:
        self.stages.append(Stage(stage, cmd))

    def _record(self, i: int, stage: Stage) -> None:
        with open(self.log_path, "a") as fh:
            fh.write(f"# [{i}/{len(self.stages)}] {stage.name}\n{stage.line}\n")

    def dry_run(self) -> None:
        for i, stage in enumerate(self.stages, 1):
            log.info("[%d/%d] %s: %s", i, len(self.stages), stage.name, stage.line)
            self._record(i, stage)

    def run(self, summary: Summary) -> None:
        sizes = [stage_size(s.name, s.cmd) for s in self.stages]
        estimates = Estimates(stage_records(self.out, summary.data["scale"]))
        expected = [estimates.seconds(s.name, z) for s, z in zip(self.stages, sizes)]
        (self.out / "logs").mkdir(parents=True, exist_ok=True)
        display, spent = _Display(), 0.0
        try:
            with Lock(self.out) as lock, logging_redirect_tqdm():
                for i, (stage, size) in enumerate(zip(self.stages, sizes), 1):
                    seconds = self._stage(i, stage, size, expected, spent, lock, display, summary)
                    spent += seconds
                    estimates.add(stage.name, size, seconds)  # what ran re-estimates what is left
                    expected[i:] = [estimates.seconds(s.name, z) for s, z in zip(self.stages[i:], sizes[i:])]
                    left = sum(expected[i:])
                    log.info("[%d/%d] %s: done in %s; %s", i, len(self.stages), stage.name, duration(seconds),
                             f"{len(self.stages) - i} left, about {duration(left)}" if i < len(self.stages)
                             else "every stage done")
        finally:
            display.close()

    def _stage(self, i: int, stage: Stage, size: Size, expected: list[float], spent: float, lock: Lock,
               display: _Display, summary: Summary) -> float:
        total, path = len(self.stages), self.out / "logs" / log_name(stage.name)
        log.info("[%d/%d] %s (about %s, %s left in all; log %s): %s", i, total, stage.name,
                 duration(expected[i - 1]), duration(sum(expected[i - 1:])), path, stage.line)
        self._record(i, stage)
        lock.stage(i, total, stage.name, path)
        desc = f"[{i}/{total}] {stage.name}"
        t0 = time.perf_counter()
        with open(path, "a", encoding="utf-8") as fh:
            fh.write(f"# {time.strftime('%Y-%m-%dT%H:%M:%S')} [{i}/{total}] {stage.name}\n$ {stage.line}\n")
            fh.flush()
            output = Output(fh)
            try:
                proc = subprocess.Popen(stage.cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                        stdin=subprocess.DEVNULL, env={**os.environ, "PYTHONUNBUFFERED": "1"})
            except OSError as exc:
                summary.write()
                raise ConfigError(f"stage {stage.name}: cannot start {stage.cmd[0]} ({exc.strerror or exc})") from None
            try:
                display.show(desc, spent, spent + sum(expected[i - 1:]), force=True)
                for chunk in iter(lambda: proc.stdout.read1(1 << 16), b""):
                    output.feed(chunk)
                    elapsed = time.perf_counter() - t0
                    now = min(elapsed, 0.95 * expected[i - 1])  # an overdue stage stays short of done
                    display.show(desc, spent + now, spent + max(elapsed, expected[i - 1]) + sum(expected[i:]),
                                 output.latest)
                code = proc.wait()
            except BaseException:  # Ctrl-C: the stage is stopped, the invocation's time so far kept
                proc.kill()
                proc.wait()
                summary.write()
                raise
            finally:
                output.close()
        if code != 0:
            summary.write()
            lines = [line.strip() for line in output.tail if line.strip()] or ["(no output)"]
            errors = [line for line in lines if _ERROR.search(line) and "HYDRA_FULL_ERROR" not in line]
            log.error("[%d/%d] %s failed (exit code %d); its last lines:\n%s", i, total, stage.name, code,
                      "\n".join(f"    {line}" for line in output.tail))
            why = (errors or lines)[-1].removeprefix("error: ")  # a stage's own one line starts so
            raise ConfigError(f"stage {stage.name} failed ({code}): {why}  [log: {path}]")
        seconds = time.perf_counter() - t0
        summary.stage_done(stage.name, seconds, size)
        return seconds
