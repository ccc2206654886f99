"""``arl data import-carla``: episodes recorded in the ARL/coiltraine layout, as shards.

Data collected with the original CARLA tooling (one folder per episode, a measurements
JSON and three PNGs per frame) becomes a contract dataset folder, so that the paper's
own recordings can be compared with ours by the same training and probing code.
800x600 camera images get the original's crop (rows 65..460) and are resized to 88x200.
The relative angle and the steering keep their sign: arl's signs are the original's
(docs/conventions.md).
The measurements' other keys go to ``labels`` as they are, so a plugin can learn them.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Iterator

import numpy as np
from PIL import Image

from arl.progress import bar
from arl.sim.sensor import SensorSpec
from arl.words import ACTION_KEYS

from .format import DatasetError
from .pipeline import ErrorCounter
from .scan import new_output_folder
from .writer import write_manifest, write_shard

DIRECTIONS = {2: "follow", 3: "left", 4: "right", 5: "straight"}
MEASUREMENT_KEYS = ("steer", "throttle", "brake", "directions", "forward_speed", "relative_angle",
                    "is_pedestrian_hazard", "is_vehicle_hazard", "is_red_tl_hazard")
CARLA_SIZE = (800, 600)  # width, height of the original camera
CROP_ROWS = (65, 460)
IMAGE_SIZE = (88, 200)  # rows, columns of the dataset's images after crop and resize
#: the recording's cameras and their yaws (deg, > 0 right), as the paper's data has them
CARLA_CAMERAS = {"central": 0.0, "left": -30.0, "right": 30.0}
_EPISODE = re.compile(r"episode_(\d+)$")
_FRAME_FILE = re.compile(r"(?:measurements_|rgb_central)(\d+)\.(?:json|png)$")


def camera_image(path: Path) -> np.ndarray:
    """The 88x200 RGB image of one PNG: cropped and resized if 800x600, kept if 88x200."""
    try:
        with Image.open(path) as img:
            img = img.convert("RGB")
    except FileNotFoundError:
        raise DatasetError(f"{path}: image file is missing") from None
    except OSError as exc:
        raise DatasetError(f"{path}: not a readable image ({exc})") from None
    height, width = IMAGE_SIZE
    if img.size == CARLA_SIZE:
        img = img.crop((0, CROP_ROWS[0], CARLA_SIZE[0], CROP_ROWS[1])).resize((width, height), Image.BILINEAR)
    elif img.size != (width, height):
        raise DatasetError(f"{path}: image is {img.size[0]}x{img.size[1]}, expected 800x600 or {width}x{height}")
    return np.asarray(img)


def frame_meta(path: Path, episode: int, frame: int, fps: float, scene: dict) -> dict:
    """The contract's meta.json from one measurements file; errors name file and key."""
    try:
        m = json.loads(path.read_text())
    except FileNotFoundError:
        raise DatasetError(f"{path}: measurement file is missing") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise DatasetError(f"{path}: not valid JSON ({exc})") from None
    if not isinstance(m, dict):
        raise DatasetError(f"{path}: not a JSON object")
    for key in MEASUREMENT_KEYS:
        if key not in m:
            raise DatasetError(f"{path}: missing key '{key}'")
    try:
        command = DIRECTIONS[int(round(float(m["directions"])))]
    except (KeyError, TypeError, ValueError):
        raise DatasetError(f"{path}: key 'directions' is {m['directions']!r}, not one of "
                           f"{', '.join(map(str, DIRECTIONS))}") from None
    values = {}
    for key in ("steer", "throttle", "brake", "forward_speed", "relative_angle"):
        if isinstance(m[key], bool) or not isinstance(m[key], (int, float)):
            raise DatasetError(f"{path}: key '{key}' is {m[key]!r}, not a number")
        values[key] = float(m[key])
    return {"episode": episode, "frame": frame, "time_s": round(frame / fps, 4), **scene,
            "policy": "expert", "speed": values["forward_speed"], "command": command,
            "action": {k: values[k] for k in ACTION_KEYS},
            "affordances": {"pedestrian_hazard": int(bool(m["is_pedestrian_hazard"])),
                            "vehicle_hazard": int(bool(m["is_vehicle_hazard"])),
                            "red_light": int(bool(m["is_red_tl_hazard"])),
                            "relative_angle": values["relative_angle"]},
            "collision": False, "labels": {k: v for k, v in m.items() if k not in MEASUREMENT_KEYS}}


def episode_folders(src: Path) -> list[tuple[int, Path]]:
    found = sorted((int(m.group(1)), p) for p in src.iterdir() if p.is_dir() and (m := _EPISODE.match(p.name)))
    if not found:
        raise DatasetError(f"{src}: no episode_NNNNN folders")
    return found


def frame_numbers(folder: Path) -> list[int]:
    """Frames with a measurements file or a central image (so that either one missing is named)."""
    return sorted({int(m.group(1)) for p in folder.iterdir() if (m := _FRAME_FILE.match(p.name))})


def cameras_of(src_episodes: list[tuple[int, Path]]) -> list[str]:
    """The cameras recorded: those with an image for the first frame of the first episode."""
    for _, folder in src_episodes:
        frames = frame_numbers(folder)
        if frames:
            frame = frames[0]
            return [c for c in CARLA_CAMERAS if (folder / f"rgb_{c}{frame:06d}.png").exists()] or ["central"]
    raise DatasetError(f"{src_episodes[0][1].parent}: no measurements_NNNNNN.json in any episode folder")


def read_episode(index: int, folder: Path, cameras: list[str], fps: float, scene: dict,
                 errors: ErrorCounter) -> list[dict]:
    """The episode's frames in time order; a bad frame raises or is skipped by ``errors``."""
    frames = []
    for frame in frame_numbers(folder):
        try:
            meta = frame_meta(folder / f"measurements_{frame:06d}.json", index, frame, fps, scene)
            images = {c: camera_image(folder / f"rgb_{c}{frame:06d}.png") for c in cameras}
        except DatasetError as exc:
            errors(str(exc))
            continue
        frames.append({"images": images, "meta": meta})
    return frames


def import_carla(src: str | Path, out: str | Path, *, town: str = "unknown", weather: str = "unknown",
                 traffic: str = "unknown", fps: float = 20.0, episodes_per_shard: int = 1,
                 skip_bad: bool = False, progress: bool | None = False) -> tuple[dict, int]:
    """Write the dataset folder; returns its manifest and the number of frames skipped."""
    src = Path(src)
    if not src.is_dir():
        raise DatasetError(f"{src}: not a folder")
    if episodes_per_shard < 1:
        raise DatasetError(f"{src}: episodes per shard must be at least 1, not {episodes_per_shard}")
    found = episode_folders(src)
    cameras = cameras_of(found)
    scene = {"town": town, "weather": weather, "traffic": traffic}
    errors = ErrorCounter("skip" if skip_bad else "raise")
    out = new_output_folder(out, src)

    def groups(episodes) -> Iterator[list[list[dict]]]:
        for i in range(0, len(found), episodes_per_shard):
            eps = [read_episode(n, folder, cameras, fps, scene, errors)
                   for n, folder in found[i:i + episodes_per_shard]]
            episodes.update(len(eps))
            eps = [e for e in eps if e]
            if eps:
                yield eps

    specs = {c: SensorSpec(c, (*IMAGE_SIZE, 3), "uint8", CARLA_CAMERAS[c]) for c in cameras}
    shapes = {c: spec.shape for c, spec in specs.items()}
    with bar(total=len(found), desc=f"import {src.name}", unit="episode", enabled=progress) as episodes:
        shards = [write_shard(out / f"shard-{s:06d}.tar", eps, shapes=shapes)
                  for s, eps in enumerate(groups(episodes))]
    if not shards:
        raise DatasetError(f"{src}: no usable frames")
    config = {"source": "carla-import", "src": str(src.resolve()), **scene, "fps": fps,
              "episodes_per_shard": episodes_per_shard, "skipped_frames": errors.skipped}
    episodes = sum(s["episodes"] for s in shards)
    return (write_manifest(out, shards, fps=fps, sensors=cameras, sensor_specs=specs, config=config,
                           episodes=episodes), errors.skipped)
