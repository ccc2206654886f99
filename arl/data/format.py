"""The dataset folder of the contract: what a sample and a manifest must hold.

One place states the format so that the writer, the loader and ``arl data check`` can
never disagree about it.
"""

from __future__ import annotations

import json
from pathlib import Path

from arl.words import ACTION_KEYS, AFFORDANCES, BINARY_AFFORDANCES, COMMANDS  # noqa: F401  (COMMANDS re-exported)

FORMAT_NAME = "arl-shards"
FORMAT_VERSION = 2  # 2: psi is the angle to the route point ahead; meta.json has ``labels``
META_KEYS = ("episode", "frame", "time_s", "town", "weather", "traffic", "policy", "speed",
             "command", "action", "affordances", "collision", "labels")
STANDING_MPS = 0.5  # m/s: a car slower than this stands still (the tools' diagnoses of stops)
ANGLE_BINS = [round(-0.5 + 0.05 * i, 2) for i in range(21)]  # radians, for the histogram
# psi's regimes, as the paper splits its angle error: left psi < -0.1 rad, right psi > 0.1
REGIME_SPLIT_RAD = 0.1
REGIMES = ("left", "straight", "right")
LABEL_DECIMALS = 6  # floats under ``labels`` are rounded as relative_angle is


def standing_clear(meta: dict) -> bool:
    """A frame whose car stands with no stop label: the expert waiting before it goes.

    Without such frames, "standing" all but implies "stop" in a labelled set and a model
    that reads its own speed learns that instead of the picture (the inertia problem);
    ``arl data stats`` counts them and ``arl data subset`` keeps them in proportion."""
    return meta["speed"] < STANDING_MPS and not any(meta["affordances"][k] for k in BINARY_AFFORDANCES)


class DatasetError(ValueError):
    """The dataset folder breaks the contract; the message names the file and the key."""


def unreadable(path, exc: OSError) -> DatasetError:
    """The one line for a dataset file the system will not let us open or read."""
    if isinstance(exc, PermissionError):
        return DatasetError(f"{path}: permission denied")
    return DatasetError(f"{path}: cannot read ({exc.strerror or exc})")


def shard_error(path, exc: Exception) -> DatasetError:
    """The one line for a shard that cannot be read to its end."""
    if isinstance(exc, (PermissionError, FileNotFoundError, IsADirectoryError)):
        return unreadable(path, exc)
    return DatasetError(f"{path}: corrupt or truncated tar ({exc})")


def name_problem(name) -> str | None:
    """Why ``name`` is not a shard's plain file name; None when it is one.

    A manifest is data, and datasets are copied, downloaded and shared: a name that were
    a URL or ``pipe:`` command would be run by an opener, and a path or ``..`` would make
    a reader read, or a writer write, outside the folder it was given."""
    if not isinstance(name, str) or not name:
        return "is not a file name"
    if "\0" in name:
        return "holds a NUL byte"
    if ":" in name:
        return "holds ':' (a URL scheme or a drive; shards are opened as plain files)"
    if "/" in name or "\\" in name:
        return "holds a path separator (shards lie in the dataset folder itself)"
    if name in (".", ".."):
        return "names a folder, not a shard"
    return None


def shard_path(folder: str | Path, name, where: str = "shard name") -> Path:
    """``folder / name``, the one way a shard's path is made: refused with one line
    (naming ``where`` and the name) unless ``name`` is a plain file name."""
    problem = name_problem(name)
    if problem:
        raise DatasetError(f"{Path(folder) / 'manifest.json'}: {where} {name!r} {problem}")
    return Path(folder) / name


def shard_mismatch(entry: dict, *, sha256: str | None = None, size: int | None = None,
                   frames: int | None = None) -> str | None:
    """How a shard as read differs from its manifest ``entry`` (the problem, without the
    path); None when it agrees. A shard cut at a member boundary is a valid, shorter
    tar, and another dataset's shard a valid one: only the manifest tells them from the
    shard that was written. ``size``: the manifest's ``bytes`` where it records them."""
    if sha256 is not None and sha256 != entry.get("sha256"):
        return "sha256 differs from manifest.json (changed or damaged after writing)"
    if frames is not None and frames != entry.get("frames"):
        return f"manifest.json says {entry.get('frames')} frames, the shard has {frames}"
    if size is not None and "bytes" in entry and size != entry["bytes"]:
        return f"manifest.json says {entry['bytes']} bytes, the shard has {size} (changed or damaged after writing)"
    return None


def sample_key(episode: int, frame: int, prefix: str = "") -> str:
    return f"{prefix}e{episode:06d}_f{frame:06d}"


_META_SET, _ACTION_SET, _AFFORDANCE_SET = set(META_KEYS), set(ACTION_KEYS), set(AFFORDANCES)


def regime(psi: float, split_rad: float = REGIME_SPLIT_RAD) -> str:
    """The regime of a ground-truth psi (docs/conventions.md)."""
    return "left" if psi < -split_rad else "right" if psi > split_rad else "straight"


def meta_labels(labels: dict) -> dict:
    """A sample's ``labels``: every label of the simulator's ``info["labels"]`` that
    meta.json does not hold at its top level or among the affordances, floats rounded,
    so that an affordance plugin can learn any of them (``key: labels.lane_angle``)."""
    return {k: _rounded(v) for k, v in labels.items() if k not in _META_SET and k not in _AFFORDANCE_SET}


def _rounded(value):
    if isinstance(value, dict):
        return {k: _rounded(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_rounded(v) for v in value]
    if isinstance(value, float):
        return round(value, LABEL_DECIMALS)
    return value


def missing_meta_keys(meta: dict) -> list[str]:
    """Contract keys absent from a sample's meta.json (dotted for nested ones)."""
    try:  # the loader's hot path: three set comparisons when nothing is missing
        if (_META_SET <= meta.keys() and _ACTION_SET <= meta["action"].keys()
                and _AFFORDANCE_SET <= meta["affordances"].keys()):
            return []
    except (AttributeError, KeyError):
        pass
    missing = [k for k in META_KEYS if k not in meta]
    if "action" in meta:
        missing += [f"action.{k}" for k in ACTION_KEYS if k not in meta["action"]]
    if "affordances" in meta:
        missing += [f"affordances.{k}" for k in AFFORDANCES if k not in meta["affordances"]]
    return missing


def read_manifest(folder: str | Path) -> dict:
    """The manifest of ``folder``, with a one-line error for every way it can be unusable."""
    folder = Path(folder)
    path = folder / "manifest.json"
    try:
        if not folder.exists():
            raise DatasetError(f"{folder}: data folder does not exist")
        if not folder.is_dir():
            raise DatasetError(f"{folder}: not a folder")
        if not path.exists():
            tars = sorted(folder.glob("*.tar"))
            what = "no shards and no manifest.json" if not tars else f"{len(tars)} shards but no manifest.json"
            raise DatasetError(f"{folder}: {what} (is this an arl-collect output folder?)")
        text = path.read_bytes()
    except OSError as exc:
        raise unreadable(exc.filename or path, exc) from None
    try:
        manifest = json.loads(text)
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise DatasetError(f"{path}: not valid JSON ({exc})") from None
    for key in ("format", "version", "shards", "frames"):
        if key not in manifest:
            raise DatasetError(f"{path}: missing key '{key}'")
    if manifest["format"] != FORMAT_NAME:
        raise DatasetError(f"{path}: format '{manifest['format']}' is not '{FORMAT_NAME}'")
    if manifest["version"] > FORMAT_VERSION:
        raise DatasetError(f"{path}: format version {manifest['version']} is newer than this arl reads "
                           f"({FORMAT_VERSION})")
    if manifest["version"] < FORMAT_VERSION:
        raise DatasetError(f"{folder}: dataset format version {manifest['version']} is older than this arl reads "
                           f"({FORMAT_VERSION}: psi to the route point ahead, labels in meta.json); collect it again")
    if not isinstance(manifest["shards"], list) or not manifest["shards"]:
        raise DatasetError(f"{path}: the dataset has no shards")
    for i, shard in enumerate(manifest["shards"]):
        if not isinstance(shard, dict):
            raise DatasetError(f"{path}: shards[{i}] is not an object")
        shard_file = shard_path(folder, shard.get("name"), f"shards[{i}].name")
        frames = shard.get("frames")
        if isinstance(frames, bool) or not isinstance(frames, int) or frames < 0:
            raise DatasetError(f"{path}: shards[{i}].frames must be a whole number >= 0, not {frames!r}")
        try:
            listed = shard_file.is_file()
        except OSError as exc:
            raise unreadable(shard_file, exc) from None
        if not listed:
            what = "is not a file" if shard_file.exists() else "is missing"
            raise DatasetError(f"{shard_file}: shard listed in manifest.json {what}")
    return manifest
