"""Torch's intra-op thread count, set for a block of work and restored after it.

The count is process-wide: a library call (an agent's step, a linear probe's fit) that
wants fewer threads sets it only while it runs, so that whatever else the process does
keeps its own."""

from __future__ import annotations

import contextlib
from typing import Iterator

import torch


@contextlib.contextmanager
def torch_threads(n: int) -> Iterator[None]:
    before = torch.get_num_threads()
    torch.set_num_threads(n)
    try:
        yield
    finally:
        torch.set_num_threads(before)
