"""The values a sample's meta.json may hold: one set of rules for every reader and writer.

The writer refuses a frame that breaks them, the loader and the data tools stop on (or,
with ``on_error=skip``, leave out) a sample that breaks them, the probe checks the labels
it learns, and ``arl data check`` lists every break. Each problem is one phrase naming the
key and the value (``action.steer = 7 is outside [-1, 1]``); the callers put the file and
the sample in front of it. The loader calls ``value_problem`` once per frame, so its first
test is a cheap conjunction that holds for every clean sample; only a sample that fails it
is looked at closely.
"""

from __future__ import annotations

import json
import math

import orjson

from arl.words import BINARY_AFFORDANCES, COMMANDS

from .format import DatasetError, missing_meta_keys

# numbers of the contract and their closed ranges; every number must also be finite
RANGES = {"action.steer": (-1.0, 1.0), "action.throttle": (0.0, 1.0), "action.brake": (0.0, 1.0),
          "affordances.relative_angle": (-math.pi, math.pi), "speed": (0.0, math.inf),
          "time_s": (0.0, math.inf)}
_NUMBER = (int, float)
_COMMANDS = frozenset(COMMANDS)
_PI, _INF = math.pi, math.inf


def _get(meta: dict, dotted: str):
    for part in dotted.split("."):
        meta = meta[part]
    return meta


def is_index(v) -> bool:
    return type(v) is int and v >= 0


def _is_number(v) -> bool:
    return type(v) in _NUMBER and math.isfinite(v)


def non_finite(value, prefix: str = "") -> list[tuple[str, float]]:
    """(dotted key, value) of the NaN and infinite floats anywhere in ``value``."""
    if isinstance(value, float):
        return [] if math.isfinite(value) else [(prefix, value)]
    if isinstance(value, dict):
        return [kv for key, v in value.items() for kv in non_finite(v, f"{prefix}.{key}" if prefix else str(key))]
    if isinstance(value, (list, tuple)):
        return [kv for i, v in enumerate(value) for kv in non_finite(v, f"{prefix}[{i}]")]
    return []


def _json_name(v: float) -> str:
    return "NaN" if math.isnan(v) else "Infinity" if v > 0 else "-Infinity"


def parse_meta(data) -> dict:
    """meta.json as a dict; a ValueError says why not, naming a NaN or infinite value
    (which orjson refuses as JSON does; the standard library's lenient parser finds it)."""
    try:
        meta = orjson.loads(data)
    except orjson.JSONDecodeError as exc:
        try:
            bad = non_finite(json.loads(bytes(data)))
        except (ValueError, UnicodeDecodeError):
            bad = []
        if bad:
            key, v = bad[0]
            raise ValueError(f"meta.json: {key or 'the value'} is {_json_name(v)}, which JSON does not allow "
                             "(numbers must be finite)") from None
        raise ValueError(f"meta.json is not valid JSON ({exc})") from None
    if not isinstance(meta, dict):
        raise ValueError("meta.json is not a JSON object")
    return meta


def read_meta(data, where: str, values: bool = True) -> dict:
    """A sample's meta.json, parsed and held to the contract: its keys and (with
    ``values``) their values. A DatasetError ``WHERE: problem`` names the first break."""
    try:
        meta = parse_meta(data)
    except ValueError as exc:
        raise DatasetError(f"{where}: {exc}") from None
    problem = key_problem(meta) or (value_problem(meta) if values else None)
    if problem:
        raise DatasetError(f"{where}: {problem}")
    return meta


def key_problem(meta: dict) -> str | None:
    """The first contract key absent from meta.json, or an object that is not one."""
    try:
        missing = missing_meta_keys(meta)
    except TypeError:  # "action" or "affordances" is a number: not a container at all
        missing = None
    if missing == []:
        return None
    for key in ("action", "affordances"):
        if key in meta and not isinstance(meta[key], dict):
            return f"{key} is {meta[key]!r}, not an object"
    return f"meta.json lacks key '{missing[0]}'"


def value_problem(meta: dict) -> str | None:
    """The first value that breaks the rules, None when all hold (keys known present)."""
    a, f = meta["action"], meta["affordances"]
    steer, throttle, brake, psi, speed, time_s = (a["steer"], a["throttle"], a["brake"], f["relative_angle"],
                                                  meta["speed"], meta["time_s"])
    clean = (type(steer) in _NUMBER and type(throttle) in _NUMBER and type(brake) in _NUMBER
             and type(psi) in _NUMBER and type(speed) in _NUMBER and type(time_s) in _NUMBER
             and -1.0 <= steer <= 1.0 and 0.0 <= throttle <= 1.0 and 0.0 <= brake <= 1.0
             and -_PI <= psi <= _PI and 0.0 <= speed < _INF and 0.0 <= time_s < _INF
             and is_index(meta["episode"]) and is_index(meta["frame"]) and type(meta["collision"]) is bool
             and type(meta["labels"]) is dict and type(meta["command"]) is str and meta["command"] in _COMMANDS)
    if clean:
        for key in BINARY_AFFORDANCES:
            if f[key] not in (0, 1):
                break
        else:
            return None
    problems = value_problems(meta)
    return problems[0] if problems else None


def value_problems(meta: dict) -> list[str]:
    """Every value that breaks the rules (keys known present): ``arl data check``'s list."""
    out = []
    for key, (lo, hi) in RANGES.items():
        v = _get(meta, key)
        if isinstance(v, bool) or not isinstance(v, _NUMBER):
            out.append(f"{key} is {v!r}, not a number")
        elif not math.isfinite(v):
            out.append(f"{key} is {_json_name(v)}, not a finite number")
        elif not lo <= v <= hi:
            out.append(f"{key} = {v} is outside [{lo:g}, {hi:g}]")
    for key in ("episode", "frame"):
        if not is_index(meta[key]):
            out.append(f"{key} is {meta[key]!r}, not an integer >= 0")
    if not isinstance(meta["collision"], bool):
        out.append(f"collision is {meta['collision']!r}, not true or false")
    for key in BINARY_AFFORDANCES:
        problem = label_problem("binary", f"affordances.{key}", meta["affordances"][key])
        if problem:
            out.append(problem)
    if not isinstance(meta["labels"], dict):
        out.append(f"labels is {meta['labels']!r}, not an object")
    if not isinstance(meta["command"], str) or meta["command"] not in _COMMANDS:
        out.append(f"command {meta['command']!r} is not one of {', '.join(COMMANDS)}")
    return out


def label_problem(kind: str, key: str, value) -> str | None:
    """A label an affordance of ``kind`` cannot learn: binary ones are 0 or 1 (or a
    boolean), the others finite numbers."""
    if kind == "binary":
        return None if value in (0, 1) else f"{key} = {value!r} is not 0 or 1"
    return None if _is_number(value) else f"{key} = {value!r} is not a finite number"


def write_problem(meta: dict) -> str | None:
    """What keeps a frame out of a shard: a break of the rules, or a NaN or infinite
    value anywhere (JSON has no such numbers, and the readers would refuse them)."""
    problem = key_problem(meta) or value_problem(meta)
    if problem:
        return problem
    bad = non_finite(meta)
    return f"{bad[0][0]} is {_json_name(bad[0][1])}, not a finite number" if bad else None
