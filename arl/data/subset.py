"""``arl data subset``: a small labelled set of contiguous clips with a balanced heading angle.

The paper's 1% and 10% labelled sets were drawn so that the relative heading angle is
roughly Gaussian around 0: a uniform draw would be dominated by straight driving (and
skewed by the town's turns), and the probe would learn little about larger angles.
Clips (windows of consecutive frames) rather than single frames keep the subset usable
for objectives that need (t, t+k) pairs. Each window is weighted by the mean, over its
frames, of target density / data density of the angle, and windows are drawn without
replacement with those weights (Efraimidis-Spirakis keys), from a seeded RNG.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .format import DatasetError, read_manifest
from .scan import dataset_samples, key_prefix, new_output_folder, sample_meta, shard_samples
from .writer import write_manifest, write_shard


@dataclass
class Window:
    shard: str
    keys: list[str]
    angles: np.ndarray


def windows_of(folder: Path, manifest: dict, length: int) -> list[Window]:
    """Consecutive frames of one episode cut into windows of ``length`` (the last shorter)."""
    out: list[Window] = []
    run: list[tuple[str, float]] = []
    current = None

    def close():
        for i in range(0, len(run), length):
            part = run[i:i + length]
            out.append(Window(current[0], [k for k, _ in part], np.array([a for _, a in part])))
        run.clear()

    for shard, raw, meta in dataset_samples(folder, manifest):
        episode = (shard["name"], meta["episode"])
        if episode != current:
            close()
            current = episode
        run.append((raw["__key__"], float(meta["affordances"]["relative_angle"])))
    close()
    return out


def window_weights(windows: list[Window], sigma: float, bins: int = 30) -> np.ndarray:
    """Mean importance ratio N(psi; 0, sigma) / p_data(psi) over each window's frames."""
    angles = np.concatenate([w.angles for w in windows])
    density, edges = np.histogram(angles, bins=bins, density=True)
    idx = np.clip(np.searchsorted(edges, angles, side="right") - 1, 0, bins - 1)
    ratios = np.exp(-0.5 * (angles / sigma) ** 2) / density[idx]  # a frame's own bin is never empty
    ends = np.cumsum([len(w.keys) for w in windows])[:-1]
    return np.array([r.mean() for r in np.split(ratios, ends)])


def choose(windows: list[Window], target_frames: int, sigma: float, seed: int) -> list[Window]:
    """Weighted draw without replacement until ``target_frames`` frames are taken."""
    w = window_weights(windows, sigma)
    keys = np.log(np.random.default_rng(seed).random(len(windows))) / w
    picked, frames = [], 0
    for i in np.argsort(-keys, kind="stable"):
        if frames >= target_frames:
            break
        picked.append(windows[i])
        frames += len(windows[i].keys)
    return picked


def _write(src: Path, out: Path, manifest: dict, picked: list[Window]) -> tuple[list[dict], int]:
    """Copy the picked frames' central images and meta, shard by source shard."""
    wanted: dict[str, set] = {}
    for win in picked:
        wanted.setdefault(win.shard, set()).update(win.keys)
    shards, episodes = [], 0
    for entry in manifest["shards"]:
        keys = wanted.get(entry["name"])
        if not keys:
            continue
        path = src / entry["name"]
        by_episode: dict = {}
        prefix = ""
        for raw in shard_samples(path):
            if raw["__key__"] not in keys:
                continue
            if "central.jpg" not in raw:
                raise DatasetError(f"{path}: sample '{raw['__key__']}' has no central.jpg")
            meta = sample_meta(raw, path)
            prefix = key_prefix(raw["__key__"], meta)
            by_episode.setdefault(meta["episode"], []).append(
                {"jpegs": {"central": bytes(raw["central.jpg"])}, "meta": meta})
        shards.append(write_shard(out / entry["name"], by_episode.values(), key_prefix=prefix))
        episodes += len(by_episode)
    return shards, episodes


def make_subset(src: str | Path, out: str | Path, *, fraction: float | None = None,
                hours: float | None = None, seed: int = 0, window: int = 30,
                sigma: float | None = None) -> dict:
    """Write the subset as a dataset folder (central camera only); returns its manifest."""
    src = Path(src)
    manifest = read_manifest(src)
    if (fraction is None) == (hours is None):
        raise DatasetError(f"{src}: give exactly one of fraction or hours")
    if window < 1:
        raise DatasetError(f"{src}: window must be at least 1 frame, not {window}")
    fps = float(manifest.get("fps", 20.0))
    target = round(fraction * manifest["frames"]) if fraction is not None else round(hours * 3600 * fps)
    if not 1 <= target <= manifest["frames"]:
        raise DatasetError(f"{src}: a subset of {target} frames is impossible from {manifest['frames']} frames")
    windows = windows_of(src, manifest, window)
    angles = np.concatenate([w.angles for w in windows])
    sigma = float(sigma if sigma is not None else max(angles.std(), 1e-3))
    picked = choose(windows, target, sigma, seed)
    out = new_output_folder(out, src)
    shards, episodes = _write(src, out, manifest, picked)
    config = {"source": str(src.resolve()), "fraction": fraction, "hours": hours, "seed": seed,
              "window": window, "sigma": sigma, "windows": len(picked),
              "source_config": manifest.get("config", {})}
    return write_manifest(out, shards, fps=fps, sensors=["central"], config=config, episodes=episodes)
