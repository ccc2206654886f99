"""``arl data check``: every way a dataset folder can break the contract, one line each.

Training reads shards lazily and would meet a bad sample hours into a run; checking a
folder right after collection (or a copy) names all problems at once, per file. With
thresholds, :func:`check_folder` also names what a test set lacks to measure every
affordance (:func:`arl.data.stats.shortfalls`).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import simplejpeg

from arl.progress import bar

from .format import DatasetError, read_manifest, shard_mismatch, shard_path
from .scan import sample_meta, shard_samples, shard_sha256
from .sensors import dataset_sensors
from .stats import dataset_stats, shortfalls
from .values import is_index, value_problems


@dataclass(frozen=True)
class Problem:
    file: str
    problem: str

    def __str__(self) -> str:
        return f"{self.file}: {self.problem}"

    @classmethod
    def from_error(cls, exc: DatasetError) -> "Problem":
        # DatasetError messages start with the path they are about
        file, _, problem = str(exc).partition(": ")
        return cls(file, problem)


def sensor_problems(raw: dict, sensors: dict) -> list[str]:
    """Members the manifest's sensors promise, of the shape each was collected with
    (``sensors``: name -> SensorSpec, or None for one that nothing describes)."""
    out = []
    for sensor, spec in sensors.items():
        if spec is None:
            if not any(ext.split(".")[0] == sensor for ext in raw if not ext.startswith("__")):
                out.append(f"no member for sensor '{sensor}'")
            continue
        member = f"{sensor}.jpg"
        if member not in raw:
            out.append(f"no {member}")
            continue
        try:
            shape = simplejpeg.decode_jpeg(raw[member]).shape
        except ValueError as exc:
            out.append(f"{member} is not a readable JPEG ({exc})")
            continue
        if shape != spec.shape:
            out.append(f"{member} has shape {shape}, not the {spec.shape} of sensor '{sensor}'")
    return out


class _Episodes:
    """Where each episode's frames were seen: one shard, one run, increasing frames."""

    def __init__(self):
        self.shard_of: dict = {}
        self.start_shard()

    def start_shard(self) -> None:
        self.last: tuple | None = None  # (episode, frame) of the previous sample in this shard
        self.closed: set = set()  # episodes of this shard whose run of frames has ended
        self.reported: set = set()  # one line per episode and shard is enough

    def see(self, episode, frame, shard: str) -> str | None:
        first = self.shard_of.setdefault(episode, shard)
        prev, self.last = self.last, (episode, frame)
        if prev is not None and prev[0] != episode:
            self.closed.add(prev[0])
        if first != shard:
            problem = f"episode {episode} is split across shards (also in {first})"
        elif episode in self.closed:
            problem = f"episode {episode} is not contiguous (its frames are interleaved with others)"
        elif prev is not None and prev[0] == episode and not frame > prev[1]:
            problem = f"episode {episode}: frame {frame} follows frame {prev[1]} (not in time order)"
        else:
            return None
        if episode in self.reported:
            return None
        self.reported.add(episode)
        return problem


def _check_shard(path: Path, entry: dict, sensors: dict, keys: dict, episodes: _Episodes,
                 problems: list[Problem]) -> tuple[int, set] | None:
    """Problems of one shard; its frame count and episode numbers, None if unreadable."""
    name = str(path)
    try:
        changed = shard_mismatch(entry, sha256=shard_sha256(path))
        if changed:
            problems.append(Problem(name, changed))
    except DatasetError as exc:  # unreadable: nothing more to learn from it
        problems.append(Problem.from_error(exc))
        return None
    frames, seen = 0, set()
    episodes.start_shard()
    try:
        for raw in shard_samples(path):
            frames += 1
            key = raw["__key__"]
            if key in keys:
                problems.append(Problem(name, f"sample '{key}': key is not unique (also in {keys[key]})"))
            keys.setdefault(key, name)
            try:
                meta = sample_meta(raw, path, values=False)
            except DatasetError as exc:
                problems.append(Problem.from_error(exc))
                continue
            where = f"sample '{key}': "
            problems += [Problem(name, where + p) for p in value_problems(meta) + sensor_problems(raw, sensors)]
            if is_index(meta["episode"]) and is_index(meta["frame"]):
                seen.add(meta["episode"])
                order = episodes.see(meta["episode"], meta["frame"], name)
                if order:
                    problems.append(Problem(name, where + order))
    except DatasetError as exc:  # counts of a damaged tar would only repeat the news
        problems.append(Problem.from_error(exc))
        return None
    short = shard_mismatch(entry, frames=frames)
    if short:
        problems.append(Problem(name, short))
    if len(seen) != entry.get("episodes"):
        problems.append(Problem(name, f"manifest.json says {entry.get('episodes')} episodes, "
                                      f"the shard has {len(seen)}"))
    return frames, seen


def check_dataset(folder: str | Path, progress: bool | None = False) -> list[Problem]:
    """All contract problems of a dataset folder; empty when it is clean."""
    folder = Path(folder)
    try:
        manifest = read_manifest(folder)
    except DatasetError as exc:
        return [Problem.from_error(exc)]
    listed = Counter(s["name"] for s in manifest["shards"])
    problems = [Problem(str(folder / n), "listed more than once in manifest.json")
                for n, c in listed.items() if c > 1]
    problems += [Problem(str(p), "shard is not listed in manifest.json")
                 for p in sorted(folder.glob("*.tar")) if p.name not in listed]
    keys: dict[str, str] = {}
    episodes = _Episodes()
    sensors = dataset_sensors(manifest)
    read = []
    with bar(total=manifest.get("frames"), desc=f"check {folder.name}", unit="frame", enabled=progress) as frames:
        for entry in manifest["shards"]:
            read.append(_check_shard(shard_path(folder, entry["name"]), entry, sensors, keys, episodes, problems))
            frames.update(entry.get("frames", 0))
    if None in read:
        return problems
    frames = sum(n for n, _ in read)
    all_episodes = set().union(*(seen for _, seen in read))
    mpath = str(folder / "manifest.json")
    if manifest["frames"] != frames:
        problems.append(Problem(mpath, f"frames is {manifest['frames']}, the shards hold {frames}"))
    if manifest.get("episodes") != len(all_episodes):
        problems.append(Problem(mpath, f"episodes is {manifest.get('episodes')}, "
                                       f"the shards hold {len(all_episodes)}"))
    return problems


def problem_lines(problems: list[Problem], per_file: int) -> list[str]:
    """One line per problem, at most ``per_file`` per file and a count of the rest."""
    shown: Counter = Counter()
    lines = []
    for p in problems:
        shown[p.file] += 1
        if shown[p.file] <= per_file:
            lines.append(str(p))
    lines += [f"{f}: ... and {n - per_file} more problems" for f, n in shown.items() if n > per_file]
    return lines


@dataclass(frozen=True)
class Verdict:
    """What ``arl data check`` says of a folder: its ``lines`` (stdout), then ``failure``
    (stderr, and the check fails) or, when there is none, ``ok``."""

    lines: list[str]
    failure: str | None = None
    ok: str = ""


def check_folder(folder: str | Path, max_per_file: int = 20, min_positives: int = 0, min_positive_episodes: int = 0,
                 min_regime_frames: int = 0, progress: bool | None = False) -> Verdict:
    """The contract's problems of a dataset folder (at most ``max_per_file`` lines per
    file); on a clean folder with a ``min_*`` threshold, what it lacks to measure every
    affordance, each line naming the folder as given."""
    problems = check_dataset(folder, progress=progress)
    if problems:
        return Verdict(problem_lines(problems, max_per_file), failure=f"problems: {len(problems)}")
    m = read_manifest(folder)
    thresholds = {"min_positives": min_positives, "min_positive_episodes": min_positive_episodes,
                  "min_regime_frames": min_regime_frames}
    if any(thresholds.values()):
        short = shortfalls(dataset_stats(folder, progress=progress), **thresholds)
        if short:
            return Verdict([f"{folder}: {line}" for line in short], failure=f"shortfalls: {len(short)}")
    return Verdict([], ok=f"{len(m['shards'])} shards, {m['frames']} frames: ok")
