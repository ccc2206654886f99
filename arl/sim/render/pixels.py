"""RGB pixels packed into one uint32 each: gathers and scatters of whole pixels then
move one machine word instead of three strided bytes (about 5x faster in numpy)."""

from __future__ import annotations

import numpy as np


def pack(rgb: np.ndarray) -> np.ndarray:
    """uint8 [n, 3] -> uint32 [n] (alpha byte zero)."""
    out = np.zeros((len(rgb), 4), np.uint8)
    out[:, :3] = rgb
    return out.view(np.uint32).reshape(-1)


_KEEP: dict[int, np.ndarray] = {}


def unpack(px: np.ndarray) -> np.ndarray:
    """uint32 [n] -> a fresh contiguous uint8 [n, 3].

    A 1-D byte gather with a cached index is twice as fast as a strided copy.
    """
    n = len(px)
    if n not in _KEEP:
        _KEEP[n] = np.arange(4 * n).reshape(n, 4)[:, :3].ravel()
    return np.take(px.view(np.uint8), _KEEP[n]).reshape(n, 3)


def clamp(x: np.ndarray, lo, hi) -> np.ndarray:
    """np.clip without its Python wrapper, which costs more than the work on small arrays."""
    return np.minimum(np.maximum(x, lo), hi)
