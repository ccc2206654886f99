"""Rain streaks: a few precomputed overlays, chosen by frame time.

Drawing fresh random streaks each frame would cost a random generator call and make a
frame depend on how many frames came before; instead ``N_OVERLAYS`` seeded overlays
are built once and the frame time picks one, so a frame's pixels depend only on
(seed, time, weather).
"""

from __future__ import annotations

import numpy as np

N_OVERLAYS = 8
FPS = 20.0
_STREAK = np.array([206, 210, 216], np.float32)


def overlays(height: int, width: int, density: float, seed: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per overlay: flat pixel indices and blend weights of its streaks."""
    out = []
    n = int(round(density * height * width * 0.014))
    for i in range(N_OVERLAYS):
        rng = np.random.default_rng([seed, i])
        x0 = rng.uniform(0, width, n)
        y0 = rng.uniform(-6, height, n)
        length = rng.integers(3, 10, n)
        alpha = rng.uniform(0.18, 0.45, n).astype(np.float32)
        owner = np.repeat(np.arange(n), length)
        step = np.arange(owner.size) - np.repeat(np.cumsum(length) - length, length)
        y = (y0[owner] + step).astype(np.int64)
        x = (x0[owner] - 0.3 * step).astype(np.int64)
        ok = (y >= 0) & (y < height) & (x >= 0) & (x < width)
        out.append(((y * width + x)[ok], alpha[owner][ok]))
    return out


def apply_rgb(rgb: np.ndarray, overlay: tuple[np.ndarray, np.ndarray]) -> None:
    """Blend one overlay into a flat uint8 [n * 3] RGB image, in place."""
    idx, a = overlay
    if idx.size:
        px = rgb.reshape(-1, 3)
        blend = px[idx].astype(np.float32)
        px[idx] = (blend + (_STREAK - blend) * a[:, None]).astype(np.uint8)


def pick(time_s: float, seed: int) -> int:
    return (int(np.floor(time_s * FPS)) * 5 + seed) % N_OVERLAYS
