"""The LightningDataModule every stage trains from: the contract's shards, streamed."""

from __future__ import annotations

from pathlib import Path

import lightning as L
import torch

from .format import CAMERAS, DatasetError, read_manifest
from .pipeline import ShardStream, StreamSpec, shard_urls


def outlive_first_sigterm(worker_id: int) -> None:
    """A loader worker's first SIGTERM is left to the trainer. A pre-empted job gets one
    in every process (SLURM, a terminal's process group); workers dying of it would end
    training with a traceback in mid-step, before the trainer could save where it got
    to. The trainer saves, stops and ends its workers itself; a second SIGTERM (the
    parent ending a worker that does not stop) ends the worker at once."""
    import os
    import signal

    def handler(signum, frame):
        signal.signal(signal.SIGTERM, lambda *_: os._exit(128 + signal.SIGTERM))

    signal.signal(signal.SIGTERM, handler)


class EpochLoader:
    """A DataLoader with a known length, stopped after exactly that many batches.

    Ranks may hold slightly different sample counts; stopping all of them at the same
    batch count keeps DDP in step and never repeats a sample within an epoch. The epoch
    number is handed to the stream before the workers start, so shard and buffer
    shuffles differ between epochs yet are reproducible.
    """

    def __init__(self, stream: ShardStream, num_workers: int, pin_memory: bool):
        self.stream = stream
        self.num_workers = num_workers
        self.pin_memory = pin_memory
        self.length = stream.epoch_batches()
        self.epoch = 0

    def __len__(self) -> int:
        return self.length

    # Lightning stores these in checkpoints: a resumed run starts a fresh epoch with the
    # next epoch's shuffle instead of replaying the first one.
    def state_dict(self) -> dict:
        return {"epoch": self.epoch}

    def load_state_dict(self, state: dict) -> None:
        self.epoch = int(state["epoch"])

    def __iter__(self):
        self.stream.epoch = self.epoch
        self.epoch += 1
        loader = torch.utils.data.DataLoader(
            self.stream, batch_size=None, num_workers=self.num_workers,
            pin_memory=self.pin_memory, prefetch_factor=4 if self.num_workers else None,
            persistent_workers=False, worker_init_fn=outlive_first_sigterm if self.num_workers else None)
        for i, batch in enumerate(loader):
            if i >= self.length:
                break
            yield batch


class ShardDataModule(L.LightningDataModule):
    """Frames (``pairs=False``) or within-episode (t, t+k) pairs from a dataset folder."""

    def __init__(self, train: str, batch_size: int = 120,
                 num_workers: int = 0, pairs: bool = False, offset: int = 5,
                 cameras: tuple[str, ...] | list[str] = ("central",), shuffle_buffer: int = 1000,
                 on_error: str = "raise", seed: int = 0, pin_memory: bool = False):
        super().__init__()
        if not train:
            raise DatasetError("data.train is not set: give the dataset folder, e.g. data.train=DATA")
        for cam in cameras:
            if cam not in CAMERAS:
                raise DatasetError(f"data.cameras: unknown camera '{cam}'; cameras: {', '.join(CAMERAS)}")
        if offset < 1:
            raise DatasetError(f"data.offset must be >= 1, not {offset}")
        self.train_dir = train
        self.batch_size, self.num_workers, self.seed, self.pin_memory = batch_size, num_workers, seed, pin_memory
        self.spec = StreamSpec(pairs=pairs, offset=offset, cameras=tuple(cameras),
                               shuffle_buffer=shuffle_buffer, on_error=on_error)
        self.manifest: dict | None = None

    def _rank(self) -> tuple[int, int]:
        trainer = getattr(self, "trainer", None)
        if trainer is not None:
            return trainer.global_rank, trainer.world_size
        if torch.distributed.is_available() and torch.distributed.is_initialized():
            return torch.distributed.get_rank(), torch.distributed.get_world_size()
        return 0, 1

    def stream(self, folder: str, shuffle: bool, drop_last: bool = True) -> ShardStream:
        manifest = read_manifest(folder)
        urls, shards = shard_urls(Path(folder), manifest)
        counts = [self.spec.samples_in(s) for s in shards]
        rank, world = self._rank()
        slots = world * max(1, self.num_workers)
        stream = ShardStream(urls, counts, self.spec, batch_size=self.batch_size, rank=rank,
                             world_size=world, num_workers=self.num_workers, seed=self.seed,
                             shuffle=shuffle, drop_last=drop_last)
        if stream.epoch_batches() == 0:
            raise DatasetError(
                f"{folder}: {sum(counts)} samples in {len(urls)} shards give no full batch of "
                f"{self.batch_size} on each of {slots} (rank x worker) slots; lower data.batch_size "
                f"or data.num_workers, or collect more shards")
        return stream

    def setup(self, stage: str | None = None) -> None:
        self.manifest = read_manifest(self.train_dir)

    def train_dataloader(self):
        return EpochLoader(self.stream(self.train_dir, shuffle=True), self.num_workers, self.pin_memory)

