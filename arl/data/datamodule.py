"""The LightningDataModule every stage trains from: the contract's shards, streamed."""

from __future__ import annotations

import atexit
import functools
import itertools
import multiprocessing
import multiprocessing.util  # noqa: F401  (its atexit hook first, so that EXITING's runs before it)
import os
import random
import signal
import warnings
from dataclasses import replace
from pathlib import Path

import lightning as L
import numpy as np
import torch

from arl.sim.sensor import CENTRAL

from .format import DatasetError, read_manifest
from .jpeg import check_decode, decode_batch
from .pipeline import ShardStream, StreamSpec, shard_urls
from .sensors import stream_sensors

#: loader workers that ``num_workers: auto`` starts per GPU, at most (at an estimated 2,000 images/s
#: each, 12 decode more than a GPU trains on); each rank's main process keeps a core
AUTO_WORKERS_GPU = 12
AUTO_WORKERS_CPU = 2  # on a CPU the training itself needs the cores


class SharedEpoch(torch.utils.data.IterableDataset):
    """The stream as persistent workers see it.

    A worker's copy of the stream is made once, when it starts; what an epoch is reaches
    it through shared memory instead: its number, which picks the shard and buffer
    shuffles, and for a resumed epoch the batches each of the stream's workers has made
    already (``skip``) and which of them each loader worker plays (``role``): the
    DataLoader asks its first worker first, and the one whose turn it was must answer.
    """

    def __init__(self, stream: ShardStream):
        self.stream = stream
        self.epoch = multiprocessing.RawValue("q", 0)
        self.skip = multiprocessing.RawArray("q", stream.num_workers)
        self.role = multiprocessing.RawArray("q", range(stream.num_workers))

    def __iter__(self):
        info = torch.utils.data.get_worker_info()
        worker = self.role[info.id if info is not None else 0]
        self.stream.epoch = self.epoch.value
        return self.stream.worker_batches(worker, self.skip[worker])


def resume_plan(batches: list[int], done: int) -> tuple[list[int], int]:
    """The batches each worker of a rank has made once its loader has handed out ``done``
    of an epoch, and whose turn is next: the DataLoader takes one from each worker in
    turn, passing over those that have made all theirs."""
    made, turn = [0] * len(batches), 0
    for _ in range(done):
        while made[turn] == batches[turn]:
            turn = (turn + 1) % len(batches)
        made[turn] += 1
        turn = (turn + 1) % len(batches)
    return made, turn


def rng_state() -> dict:
    """The generators a training step may draw from (dropout, noise), in types that a
    ``weights_only`` load reads."""
    kind, keys, pos, has_gauss, gauss = np.random.get_state()
    state = {"torch": torch.get_rng_state(), "python": random.getstate(),
             "numpy": (kind, torch.from_numpy(keys.astype(np.int64)), pos, has_gauss, gauss)}
    if torch.cuda.is_initialized():
        state["cuda"] = torch.cuda.get_rng_state_all()
    return state


def set_rng_state(state: dict) -> None:
    torch.set_rng_state(state["torch"])
    random.setstate(state["python"])
    kind, keys, pos, has_gauss, gauss = state["numpy"]
    np.random.set_state((kind, keys.numpy().astype(np.uint32), pos, has_gauss, gauss))
    if "cuda" in state and torch.cuda.is_available():
        torch.cuda.set_rng_state_all(state["cuda"])


#: set as this process exits, before multiprocessing ends its daemonic children (atexit
#: runs the later registration first): its loader workers then take the first SIGTERM
EXITING = multiprocessing.RawValue("b", 0)
atexit.register(setattr, EXITING, "value", 1)


def outlive_first_sigterm(exiting, worker_id: int) -> None:
    """A loader worker's first SIGTERM is left to the trainer. A pre-empted job gets one
    in every process (SLURM, a terminal's process group); workers dying of it would end
    training with a traceback in mid-step, before the trainer could save where it got
    to. The trainer saves, stops and ends its workers itself; a second SIGTERM (the
    parent ending a worker that does not stop) ends the worker at once, and so does the
    one multiprocessing sends once the parent is exiting (``exiting``): a run that an
    error ended still holds its loader, and would otherwise wait on its workers forever."""
    def handler(signum, frame):
        if exiting.value:
            os._exit(128 + signal.SIGTERM)
        signal.signal(signal.SIGTERM, lambda *_: os._exit(128 + signal.SIGTERM))

    signal.signal(signal.SIGTERM, handler)


class EpochLoader:
    """A DataLoader with a known length, stopped after exactly that many batches.

    Ranks may hold slightly different sample counts; stopping all of them at the same
    batch count keeps DDP in step and never repeats a sample within an epoch. The epoch
    number is handed to the stream before each epoch starts, so shard and buffer
    shuffles differ between epochs yet are reproducible. The workers persist from one
    epoch to the next (``SharedEpoch``) instead of being started again for each.

    The batches are one sequence, epochs whole and in order, however Lightning's
    ``iter()`` calls fall: one that comes while an epoch is unfinished goes on with it
    (``resume_plan``). Lightning keeps ``state_dict()`` in a checkpoint's loop state and
    hands it back before a resumed run's first ``iter()``, so a resumed run goes on
    where the saved one stood, with the random state its training step had then (set
    as the first batch is handed over; the DataLoader's own draws, a seed each time it
    starts over, come from a generator of its own). Lightning itself does not always
    agree: resumed at the end of an epoch after a run that ``max_steps`` ended, it takes
    one batch and calls ``iter()`` again. A stream of another shape (world size or
    workers changed) starts the next epoch.
    """

    def __init__(self, stream: ShardStream, num_workers: int, pin_memory: bool):
        self.stream = stream
        self.num_workers = num_workers
        self.pin_memory = pin_memory
        self.length = stream.epoch_batches()
        self.epoch = 0  # epochs begun
        self.handed = 0  # batches handed out of the last one
        self._rng: dict | None = None
        self._shared = SharedEpoch(stream)
        self._loader = None

    def __len__(self) -> int:
        return self.length

    def _shape(self) -> list[int]:
        return [self.stream.world_size, self.stream.num_workers]

    def state_dict(self) -> dict:
        return {"epoch": self.epoch, "batches": self.handed, "shape": self._shape(), "rng": rng_state()}

    def load_state_dict(self, state: dict) -> None:
        # a checkpoint from before positions were kept: its epoch counts as finished
        self.epoch, self._rng = int(state["epoch"]), state.get("rng")
        self.handed = int(state.get("batches", self.length))
        if self.handed < self.length and state.get("shape") != self._shape():
            warnings.warn(f"resumed with {self._shape()} (world size, loader workers) instead of "
                          f"{state.get('shape')}: the last {self.length - self.handed} batches of epoch "
                          f"{self.epoch - 1} are left out", stacklevel=2)
            self.handed = self.length

    def __iter__(self):
        if not self.epoch or self.handed >= self.length:
            self.epoch, self.handed = self.epoch + 1, 0
        made, turn = resume_plan(self.stream.batches_of(self.stream.rank), self.handed)
        self._shared.skip[:] = made
        self._shared.role[:] = [(turn + j) % len(made) for j in range(len(made))]
        self._shared.epoch.value = self.epoch - 1
        if self._loader is None:
            self._loader = torch.utils.data.DataLoader(
                self._shared, batch_size=None, num_workers=self.num_workers,
                pin_memory=self.pin_memory, prefetch_factor=4 if self.num_workers else None,
                generator=torch.Generator().manual_seed(self.stream.seed),
                persistent_workers=self.num_workers > 0,
                worker_init_fn=functools.partial(outlive_first_sigterm, EXITING) if self.num_workers else None)
        for batch in itertools.islice(self._loader, self.length - self.handed):
            if self._rng is not None:
                set_rng_state(self._rng)
                self._rng = None
            self.handed += 1
            yield batch

    def close(self) -> None:
        """Lets the persistent workers go (once no iteration over this loader is open)."""
        self._loader = None


def _on_gpu(trainer) -> bool:
    if trainer is not None:
        return trainer.strategy.root_device.type == "cuda"
    return torch.cuda.is_available()


def auto_workers(on_gpu: bool, ranks: int = 1) -> int:
    """``num_workers: auto``: on a GPU the cores of each rank less one for its main
    process, at most AUTO_WORKERS_GPU; on a CPU AUTO_WORKERS_CPU."""
    if not on_gpu:
        return AUTO_WORKERS_CPU
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    return max(1, min(AUTO_WORKERS_GPU, cores // max(1, ranks) - 1))


class ShardDataModule(L.LightningDataModule):
    """Frames (``pairs=False``) or within-episode (t, t+k) pairs from a dataset folder.

    ``cameras``: any sensors the dataset holds, of one image shape; each view takes its
    sensor's yaw from what the dataset was collected with (arl.data.sensors).
    ``num_workers`` and ``pin_memory`` take ``auto``, decided when training starts by
    whether the batches go to a GPU (``auto_workers``; memory pinned on a GPU).
    """

    def __init__(self, train: str, batch_size: int = 120,
                 num_workers: int | str = 0, pairs: bool = False, offset: int = 5,
                 cameras: tuple[str, ...] | list[str] = (CENTRAL,), shuffle_buffer: int = 1000,
                 on_error: str = "raise", seed: int = 0, pin_memory: bool | str = "auto",
                 decode: str = "workers"):
        super().__init__()
        if not train:
            raise DatasetError("data.train is not set: give the dataset folder, e.g. data.train=DATA")
        if not cameras:
            raise DatasetError("data.cameras is empty: name the sensors to train on, e.g. [central]")
        if offset < 1:
            raise DatasetError(f"data.offset must be >= 1, not {offset}")
        if num_workers != "auto" and (isinstance(num_workers, bool) or not isinstance(num_workers, int)
                                      or num_workers < 0):
            raise DatasetError(f"data.num_workers must be auto or a number >= 0, not '{num_workers}'")
        if pin_memory not in ("auto", True, False):
            raise DatasetError(f"data.pin_memory must be auto, true or false, not '{pin_memory}'")
        self.train_dir = train
        self.batch_size, self.seed = batch_size, seed
        self._num_workers, self._pin_memory = num_workers, pin_memory
        self.spec = StreamSpec(pairs=pairs, offset=offset, cameras=tuple(cameras),
                               shuffle_buffer=shuffle_buffer, on_error=on_error, decode=check_decode(decode))
        self.manifest: dict | None = None
        self._loader: EpochLoader | None = None

    @property
    def num_workers(self) -> int:
        if self._num_workers != "auto":
            return self._num_workers
        trainer = getattr(self, "trainer", None)
        return auto_workers(_on_gpu(trainer), trainer.world_size if trainer is not None else 1)

    @property
    def pin_memory(self) -> bool:
        if self._pin_memory != "auto":
            return self._pin_memory
        return _on_gpu(getattr(self, "trainer", None))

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
        spec = replace(self.spec, sensors=stream_sensors(folder, manifest, self.spec.cameras))
        rank, world = self._rank()
        slots = world * max(1, self.num_workers)
        stream = ShardStream(urls, shards, spec, batch_size=self.batch_size, rank=rank,
                             world_size=world, num_workers=self.num_workers, seed=self.seed,
                             shuffle=shuffle, drop_last=drop_last)
        if stream.epoch_batches() == 0:
            raise DatasetError(
                f"{folder}: {sum(stream.loads)} samples in {len(urls)} shards give no full batch of "
                f"{self.batch_size} on each of {slots} (rank x worker) slots; lower data.batch_size "
                f"or data.num_workers, or collect more shards")
        return stream

    def setup(self, stage: str | None = None) -> None:
        self.manifest = read_manifest(self.train_dir)

    def train_dataloader(self):
        self._loader = EpochLoader(self.stream(self.train_dir, shuffle=True), self.num_workers, self.pin_memory)
        return self._loader

    def teardown(self, stage: str) -> None:
        """After fitting, the persistent workers go (arl-probe goes on to predict in-process)."""
        if self._loader is not None:
            self._loader.close()

    def on_before_batch_transfer(self, batch, dataloader_idx: int):
        """``decode=device``: the JPEG bytes become pixels on the training device (while
        they are still on the CPU, as torchvision's decoder wants them)."""
        if self.spec.decode != "device":
            return batch
        return decode_batch(batch, self.trainer.strategy.root_device, self.spec.on_error)

