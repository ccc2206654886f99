"""``arl data subset``: a small labelled set of contiguous clips, stratified by heading
angle and hazards.

The paper's 1% and 10% labelled sets were drawn so that the relative heading angle is
roughly Gaussian around 0: a uniform draw would be dominated by straight driving (and
skewed by the town's turns), and the probe would learn little about larger angles.
Hazards are rarer still and come in runs: a 1% draw of clips can easily hold none of
them, so the positives of every binary affordance are a target of their own, their
share of the source (``oversample=1``) or a multiple of it. Standing frames with no stop
label (``arl.data.format.standing_clear``: the expert waiting before it goes) are kept in
their share of the source the same way: the windows that hold them are few and the
hazard targets would otherwise crowd them out, leaving a set in which standing means
stop (0 of 119 standing frames clear after a 30 % subset of a set with 15 %). Clips (windows of
consecutive frames) rather than single frames keep the subset usable for objectives
that need (t, t+k) pairs. Windows are visited in a seeded, weighted random order
(favouring angles the data has fewer of than the target); see ``choose``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from arl.progress import bar

from arl.words import BINARY_AFFORDANCES

from .format import DatasetError, read_manifest, shard_path, standing_clear
from .scan import dataset_samples, key_prefix, new_output_folder, sample_meta, shard_samples
from .writer import write_manifest, write_shard


@dataclass
class Window:
    shard: str
    keys: list[str]
    angles: np.ndarray
    positives: np.ndarray  # frames per stratum (STRATA's order): each binary affordance's positives, standing clear


#: what a subset keeps in proportion besides psi: the positives of each binary affordance,
#: then the standing frames with no stop label
STRATA = (*BINARY_AFFORDANCES, "standing_clear")


def windows_of(folder: Path, manifest: dict, length: int, progress: bool | None = False) -> list[Window]:
    """Runs of consecutive frames of one episode, cut into windows of ``length`` frames
    (a run's last window is shorter); a window never spans a gap in frame numbers."""
    runs: list[tuple[str, list]] = []
    last = None
    for shard, raw, meta in dataset_samples(folder, manifest, progress, f"read {folder.name}"):
        here = (shard["name"], meta["episode"], meta["frame"])
        if last is None or here[:2] != last[:2] or here[2] != last[2] + 1:
            runs.append((shard["name"], []))
        aff = meta["affordances"]
        runs[-1][1].append((raw["__key__"], float(aff["relative_angle"]),
                            [*(int(aff[k]) for k in BINARY_AFFORDANCES), int(standing_clear(meta))]))
        last = here
    return [Window(name, [k for k, _, _ in part], np.array([a for _, a, _ in part]),
                   np.array([p for _, _, p in part]).sum(axis=0))
            for name, run in runs for part in (run[i:i + length] for i in range(0, len(run), length))]


def gaussian_mass(edges: np.ndarray, sigma: float) -> np.ndarray:
    """The target's share of each bin, renormalised to the bins (the data's range)."""
    cdf = np.array([0.5 * (1.0 + math.erf(e / (sigma * math.sqrt(2.0)))) for e in edges])
    mass = np.diff(cdf)
    return mass / mass.sum()


def choose(windows: list[Window], target_frames: int, sigma: float, seed: int, positives: np.ndarray | None = None,
           bins: int = 30) -> list[Window]:
    """Windows for ``target_frames`` frames whose angle histogram follows N(0, sigma) and,
    with ``positives``, that hold about that many positive frames per binary affordance.

    Candidates come in a weighted random order (Efraimidis-Spirakis keys, weight = the
    window's mean ratio of target to data density). A window is taken only when it
    brings every affordance's positives closer to their target (or leaves them), so that
    each ends within half a window of it, unless the frames run out first; the windows
    that close a shortfall of positives are taken first, and an affordance whose target
    is at least one frame takes its first window of positives even when that overshoots
    (a subset without any positive could not measure it). Within that, a candidate is
    taken while at least half of its frames fall in angle bins still short of the target
    histogram; should that leave the subset short (the data lacks some angles, or
    windows free of positives), the order fills it up.
    """
    angles = np.concatenate([w.angles for w in windows])
    edges = np.histogram_bin_edges(angles, bins)
    lengths = np.array([len(w.keys) for w in windows])
    counts = np.zeros((len(windows), bins))
    np.add.at(counts, (np.repeat(np.arange(len(windows)), lengths),
                       np.clip(np.searchsorted(edges, angles, side="right") - 1, 0, bins - 1)), 1)
    data = counts.sum(axis=0) / len(angles)
    target = gaussian_mass(edges, sigma)
    ratio = np.divide(target, data, out=np.zeros(bins), where=data > 0)
    weights = np.maximum(counts @ ratio / lengths, 1e-300)
    keys = np.log(np.random.default_rng(seed).random(len(windows))) / weights
    order = np.argsort(-keys, kind="stable")
    pos = np.stack([w.positives for w in windows]).astype(float)
    need_pos = None if positives is None else np.asarray(positives, float)
    need = target * target_frames
    have, have_pos = np.zeros(bins), np.zeros(pos.shape[1])
    picked: dict[int, None] = {}  # ordered set
    # passes: which windows, and whether they keep to the angle histogram
    modes = ["shortfall", "first"] if need_pos is not None else []
    for mode, strict in [(m, st) for m in [*modes, "fill", "any"] for st in (True, False)]:
        for i in order:
            if have.sum() >= target_frames:
                break
            if i in picked:
                continue
            if need_pos is not None and mode != "any":
                away = np.abs(have_pos + pos[i] - need_pos) > np.abs(have_pos - need_pos)
                if mode == "first":  # an affordance without positives yet takes its first window
                    away &= ~((have_pos == 0) & (need_pos >= 1))
                if away.any():
                    continue
                if mode != "fill" and not (pos[i] > 0)[have_pos < need_pos].any():
                    continue  # closes no shortfall of positives
            over = np.maximum(0, have + counts[i] - need).sum() - np.maximum(0, have - need).sum()
            if not strict or over <= lengths[i] / 2:
                picked[i] = None
                have += counts[i]
                have_pos += pos[i]
    return [windows[i] for i in picked]


def _write(src: Path, out: Path, manifest: dict, picked: list[Window],
           progress: bool | None = False) -> tuple[list[dict], int]:
    """Copy the picked frames' central images and meta, shard by source shard."""
    wanted: dict[str, set] = {}
    for win in picked:
        wanted.setdefault(win.shard, set()).update(win.keys)
    shards, episodes = [], 0
    for entry in bar(manifest["shards"], desc=f"write {out.name}", unit="shard", enabled=progress):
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
        shards.append(write_shard(shard_path(out, entry["name"]), by_episode.values(), key_prefix=prefix))
        episodes += len(by_episode)
    return shards, episodes


def positive_targets(windows: list[Window], target_frames: int, oversample: float) -> dict[str, int]:
    """Positive frames per binary affordance for a subset of ``target_frames``: their share
    of the source times ``oversample``, at most what the source holds."""
    frames = sum(len(w.keys) for w in windows)
    held = np.sum([w.positives for w in windows], axis=0)
    return {k: int(min(n, target_frames, round(oversample * n / frames * target_frames)))
            for k, n in zip(BINARY_AFFORDANCES, held.tolist())}


def make_subset(src: str | Path, out: str | Path, *, fraction: float | None = None,
                hours: float | None = None, seed: int = 0, window: int = 30,
                sigma: float | None = None, oversample: float = 1.0, progress: bool | None = False) -> dict:
    """Write the subset as a dataset folder (central camera only); returns its manifest.
    ``oversample``: the positives of every binary affordance at that many times their
    share of the source (1: in proportion)."""
    src = Path(src)
    manifest = read_manifest(src)
    if (fraction is None) == (hours is None):
        raise DatasetError(f"{src}: give exactly one of fraction or hours")
    if window < 1:
        raise DatasetError(f"{src}: window must be at least 1 frame, not {window}")
    if not oversample > 0:
        raise DatasetError(f"{src}: oversample must be a factor above 0 (1: positives in proportion), not {oversample}")
    if fraction is not None and not 0 < fraction <= 1:
        raise DatasetError(f"{src}: fraction must be in (0, 1], not {fraction}")
    if hours is not None and not hours > 0:
        raise DatasetError(f"{src}: hours must be above 0, not {hours}")
    fps = float(manifest.get("fps", 20.0))
    target = round(fraction * manifest["frames"]) if fraction is not None else round(hours * 3600 * fps)
    if not 1 <= target <= manifest["frames"]:
        raise DatasetError(f"{src}: a subset of {target} frames is impossible from {manifest['frames']} frames")
    windows = windows_of(src, manifest, window, progress)
    angles = np.concatenate([w.angles for w in windows])
    sigma = float(sigma if sigma is not None else max(angles.std(), 1e-3))
    positives = positive_targets(windows, target, oversample)
    held = np.sum([w.positives for w in windows], axis=0).tolist()
    clear = round(held[-1] / manifest["frames"] * target)  # in proportion, whatever ``oversample``
    picked = choose(windows, target, sigma, seed, np.array([*positives.values(), clear]))
    out = new_output_folder(out, src)
    shards, episodes = _write(src, out, manifest, picked, progress)
    config = {"source": str(src.resolve()), "fraction": fraction, "hours": hours, "seed": seed,
              "window": window, "sigma": sigma, "windows": len(picked),
              "positives": {"stratified": "in proportion" if oversample == 1 else "oversampled",
                            "oversample": oversample, "target": positives,
                            "source_share": {k: n / manifest["frames"] for k, n in zip(BINARY_AFFORDANCES, held)}},
              "standing_clear": {"stratified": "in proportion", "target": clear,
                                 "source_share": held[-1] / manifest["frames"]},
              "source_config": manifest.get("config", {})}
    specs = {k: v for k, v in (manifest.get("sensor_specs") or {}).items() if k == "central"}
    return write_manifest(out, shards, fps=fps, sensors=["central"], sensor_specs=specs, config=config,
                          episodes=episodes)
