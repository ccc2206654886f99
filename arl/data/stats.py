"""``arl data stats``: how much data there is and how its labels are distributed.

Hazards are rare and the heading angle is concentrated near 0; these numbers decide the
class weights and whether a labelled subset is representative, so they are computed
from the samples themselves (meta.json only, no image decoding), not from the manifest.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from arl.words import BINARY_AFFORDANCES, COMMANDS

from .format import ANGLE_BINS, REGIME_SPLIT_RAD, REGIMES, STANDING_MPS, read_manifest, regime, standing_clear
from .scan import dataset_samples
from .writer import LabelStats


@dataclass
class DataStats:
    fps: float
    frames: int = 0
    episodes: set = field(default_factory=set)
    labels: LabelStats = field(default_factory=LabelStats)
    by_command: dict = field(default_factory=lambda: {c: LabelStats() for c in COMMANDS})
    positive_episodes: dict = field(default_factory=lambda: {k: set() for k in BINARY_AFFORDANCES})
    regimes: Counter = field(default_factory=lambda: Counter(dict.fromkeys(REGIMES, 0)))
    regime_episodes: dict = field(default_factory=lambda: {r: set() for r in REGIMES})
    standing: int = 0        # frames slower than STANDING_MPS
    standing_clear: int = 0  # of those, frames with no stop label (arl.data.format.standing_clear)

    def add(self, meta: dict) -> None:
        self.frames += 1
        self.episodes.add(meta["episode"])
        self.labels.add(meta)
        self.by_command[meta["command"]].add(meta)
        aff = meta["affordances"]
        for k in BINARY_AFFORDANCES:
            if aff[k]:
                self.positive_episodes[k].add(meta["episode"])
        self.standing += meta["speed"] < STANDING_MPS
        self.standing_clear += standing_clear(meta)
        r = regime(aff["relative_angle"])
        self.regimes[r] += 1
        self.regime_episodes[r].add(meta["episode"])

    @property
    def hours(self) -> float:
        return self.frames / self.fps / 3600.0

    def positives(self) -> dict[str, tuple[int, float]]:
        """(count, % of frames) per binary affordance."""
        return {k: (self.labels.positives[k], 100.0 * self.labels.positives[k] / max(1, self.frames))
                for k in BINARY_AFFORDANCES}


def dataset_stats(folder: str | Path, progress: bool | None = False) -> DataStats:
    manifest = read_manifest(folder)
    stats = DataStats(fps=float(manifest.get("fps", 20.0)))
    for _, _, meta in dataset_samples(Path(folder), manifest, progress, f"stats {Path(folder).name}"):
        stats.add(meta)
    return stats


def shortfalls(stats: DataStats, min_positives: int = 0, min_positive_episodes: int = 0,
               min_regime_frames: int = 0) -> list[str]:
    """What a test set lacks to measure every affordance: one line per shortfall."""
    out = []
    for k in BINARY_AFFORDANCES:
        n, eps = stats.labels.positives[k], len(stats.positive_episodes[k])
        if n < min_positives:
            out.append(f"{k}: {n} positives, fewer than --min-positives {min_positives}")
        if eps < min_positive_episodes:
            out.append(f"{k}: positives in {eps} episodes, fewer than --min-positive-episodes {min_positive_episodes}")
    for r in REGIMES:
        if stats.regimes[r] < min_regime_frames:
            out.append(f"relative_angle {r}: {stats.regimes[r]} frames, fewer than --min-regime-frames "
                       f"{min_regime_frames}")
    return out


def bin_labels() -> list[str]:
    """Names of the angle histogram's bins, under- and overflow included."""
    inner = [f"[{a:+.2f},{b:+.2f})" for a, b in zip(ANGLE_BINS, ANGLE_BINS[1:])]
    return [f"< {ANGLE_BINS[0]:+.2f}", *inner, f">= {ANGLE_BINS[-1]:+.2f}"]


def table(stats: DataStats) -> str:
    lines = [f"frames    {stats.frames}", f"episodes  {len(stats.episodes)}",
             f"hours     {stats.hours:.4g}  (at {stats.fps:g} fps)", "",
             f"{'affordance':<20}{'positives':>10}{'%':>8}{'episodes':>10}   (episodes: those holding positives)"]
    lines += [f"{k:<20}{n:>10}{pct:>8.2f}{len(stats.positive_episodes[k]):>10}"
              for k, (n, pct) in stats.positives().items()]
    lines += ["", f"standing  {stats.standing} frames ({100.0 * stats.standing / max(1, stats.frames):.2f} %, "
                  f"< {STANDING_MPS:g} m/s), {stats.standing_clear} of them with no stop label "
                  f"({100.0 * stats.standing_clear / max(1, stats.standing):.2f} %: with few, a model learns "
                  f"that standing means stop)"]
    lines += ["", f"{'psi regime':<20}{'frames':>10}{'%':>8}{'episodes':>10}"
                  f"   (left psi < -{REGIME_SPLIT_RAD:g} rad, right psi > {REGIME_SPLIT_RAD:g})"]
    lines += [f"{r:<20}{stats.regimes[r]:>10}{100.0 * stats.regimes[r] / max(1, stats.frames):>8.2f}"
              f"{len(stats.regime_episodes[r]):>10}" for r in REGIMES]
    lines += ["", f"{'command':<20}{'frames':>10}{'%':>8}"]
    for c in COMMANDS:
        n = stats.labels.commands[c]
        lines.append(f"{c:<20}{n:>10}{100.0 * n / max(1, stats.frames):>8.2f}")
    lines += ["", "relative angle (rad), frames per command:",
              f"{'bin':<18}" + "".join(f"{c:>10}" for c in COMMANDS)]
    counts = np.stack([stats.by_command[c].angle_counts for c in COMMANDS], axis=1)
    lines += [f"{name:<18}" + "".join(f"{n:>10}" for n in row) for name, row in zip(bin_labels(), counts)]
    return "\n".join(lines)


def plot(stats: DataStats, png: str | Path, title: str = "") -> None:
    """The data-distribution figure: positives, commands, angle histogram per command."""
    import matplotlib  # lazy: matplotlib, only for --png
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    fig = plt.figure(figsize=(13, 7.5), layout="constrained")
    grid = fig.add_gridspec(2, 4)
    fig.suptitle(f"{title}  {stats.frames} frames, {len(stats.episodes)} episodes, {stats.hours:.3g} h".strip(),
                 fontsize=13)
    ax = fig.add_subplot(grid[0, :2])
    pos = stats.positives()
    bars = ax.bar(list(pos), [p for _, p in pos.values()], color="tab:red")
    ax.bar_label(bars, [f"{n} ({p:.1f}%)" for n, p in pos.values()])
    ax.set_ylabel("% of frames")
    ax.set_title("positives per binary affordance")
    ax.margins(y=0.2)
    ax = fig.add_subplot(grid[0, 2:])
    counts = [stats.labels.commands[c] for c in COMMANDS]
    bars = ax.bar(COMMANDS, counts, color="tab:blue")
    ax.bar_label(bars, [f"{n} ({100.0 * n / max(1, stats.frames):.1f}%)" for n in counts])
    ax.set_ylabel("frames")
    ax.set_title("high-level command")
    ax.margins(y=0.2)
    width = ANGLE_BINS[1] - ANGLE_BINS[0]
    centres = np.array([ANGLE_BINS[0] - width / 2, *(np.array(ANGLE_BINS[:-1]) + width / 2),
                        ANGLE_BINS[-1] + width / 2])
    colours = ["0.6", *["tab:green"] * (len(ANGLE_BINS) - 1), "0.6"]
    for i, c in enumerate(COMMANDS):
        ax = fig.add_subplot(grid[1, i])
        hist = stats.by_command[c].angle_counts
        ax.bar(centres, hist, width=width * 0.9, color=colours)
        ax.axvline(0.0, color="0.3", lw=0.8, ls="--")
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
        if not hist.sum():
            ax.set_yticks([])
            ax.text(0.5, 0.5, "no frames", transform=ax.transAxes, ha="center", color="0.4")
        ax.set_title(f"relative angle, {c} ({hist.sum()} frames)", fontsize=10)
        ax.set_xlabel("psi (rad); grey: beyond +-0.5")
        ax.set_xlim(centres[0] - width, centres[-1] + width)
        if i == 0:
            ax.set_ylabel("frames")
    fig.savefig(png, dpi=110)
    plt.close(fig)
