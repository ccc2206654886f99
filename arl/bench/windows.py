"""Timing training steps in windows: for arl-train (a callback) and for a bare loop alike.

A GPU runs behind Python: a step is launched long before it finishes, so one step cannot
be timed without a synchronisation that would itself slow training down. The device is
therefore synchronised only at the edges of windows of many steps, after a warm-up
(cuDNN's kernel search, torch.compile, the loader's first batches), and throughput is
images per window time, as the median over the windows.
"""

from __future__ import annotations

import json
import statistics
import time
from pathlib import Path

import lightning as L
import torch


def synchronize(device: torch.device) -> None:
    if device.type == "cuda":
        torch.cuda.synchronize(device)


def images_in(batch: dict) -> int:
    """Images a batch puts through the encoder: its frames, or both views of its pairs."""
    if "image" in batch:
        return len(batch["image"])
    return sum(len(v["image"]) for v in batch.values() if isinstance(v, dict) and "image" in v)


class Windows:
    """Window edges at steps warmup, warmup + n, warmup + 2n, ...; call ``step`` after each step."""

    def __init__(self, warmup: int, windows: int, steps_per_window: int):
        self.warmup, self.windows, self.steps_per_window = warmup, windows, steps_per_window
        self.seconds: list[float] = []
        self._t0 = None

    @property
    def total_steps(self) -> int:
        return self.warmup + self.windows * self.steps_per_window

    @property
    def done(self) -> bool:
        return len(self.seconds) >= self.windows

    def step(self, steps_done: int, device: torch.device) -> None:
        if self.done or steps_done < self.warmup or (steps_done - self.warmup) % self.steps_per_window:
            return
        synchronize(device)
        now = time.perf_counter()
        if self._t0 is not None:
            self.seconds.append(now - self._t0)
        self._t0 = now

    def rates(self, images_per_step: int) -> list[float]:
        return [images_per_step * self.steps_per_window / s for s in self.seconds]


class StepWindows(L.Callback):
    """arl-train's steps in windows, written as JSON to ``path`` when training ends.

    Also the time from the end of one step to the start of the next (the loop fetching,
    decoding and moving the next batch: near zero when the loader keeps up), and the
    time of one full checkpoint save, which the default callbacks do every 1000 steps.
    """

    def __init__(self, path: str, warmup: int = 20, windows: int = 3, steps_per_window: int = 50):
        self.path = Path(path)
        self.windows = Windows(warmup, windows, steps_per_window)
        self.waits: list[float] = []
        self.images_per_step = 0
        self._end = None

    def on_train_batch_start(self, trainer, pl_module, batch, batch_idx):
        if self._end is not None and trainer.global_step > self.windows.warmup and not self.windows.done:
            self.waits.append(time.perf_counter() - self._end)
        self.images_per_step = images_in(batch)

    def on_train_batch_end(self, trainer, pl_module, outputs, batch, batch_idx):
        self.windows.step(trainer.global_step, pl_module.device)
        self._end = time.perf_counter()

    def on_train_end(self, trainer, pl_module):
        t0 = time.perf_counter()
        trainer.save_checkpoint(self.path.with_suffix(".ckpt"))
        checkpoint_s = time.perf_counter() - t0
        if not trainer.is_global_zero:
            return
        self.path.with_suffix(".ckpt").unlink()
        rates = self.windows.rates(self.images_per_step)
        self.path.write_text(json.dumps({
            "window_s": self.windows.seconds, "images_per_s": rates, "images_per_step": self.images_per_step,
            "steps_per_window": self.windows.steps_per_window, "warmup": self.windows.warmup,
            "wait_ms": statistics.median(self.waits) * 1e3 if self.waits else None,
            "checkpoint_s": checkpoint_s, "device": str(pl_module.device)}))
