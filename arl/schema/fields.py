"""What a schema field's type cannot say: its bounds, its choices, the words it takes
besides a number, and whether it may stay unset (``???``) until the stage needs it.

Each helper returns a ``dataclasses.field`` whose metadata ``check`` reads; without a
``default`` the field is required (a stage config gives every key its schema has).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from omegaconf import MISSING, DictConfig, ListConfig, OmegaConf

from arl.config import ConfigError, describe, fits, is_optional


def rule(default=MISSING, **meta):
    """A field with the bounds or choices of ``meta`` (the helpers below say which)."""
    return dataclasses.field(default=default, metadata=meta)


def at_least(low):
    """A number >= ``low``."""
    return rule(low=low)


def word_or_count(*words, low: int = 0):
    """One of ``words`` or a whole number >= ``low`` (num_workers: auto or a count; Lightning's
    max_steps: -1, no limit, or a count); the field's type is ``Any``, as OmegaConf has no unions."""
    return rule(low=low, words=words, kind=int)


def above(low):
    return rule(above=low)


def within(low, high):
    return rule(low=low, high=high)


def one_of(*choices, default=MISSING):
    """One of ``choices`` (``default``: for a key a config may leave out, arl.schema.experiment)."""
    return rule(default, choices=choices)


def needed(what: str):
    """A value the config leaves unset (``???``) for the command line to give."""
    return rule(needed=what)


def given_later(what: str):
    """A value that may stay unset unless the stage needs it (arl-train's data.train
    with an objective that trains nothing); the stage says so when it does."""
    return rule(later=what)


def wanted(hint, meta) -> str:
    """What the field takes, in words: 'a whole number >= 1', 'auto or a whole number >= 0'."""
    if "choices" in meta:
        return f"one of {', '.join(map(_word, meta['choices']))}" + (" or null" if is_optional(hint) else "")
    said = describe(meta.get("kind", hint))
    if said.endswith(" or null"):
        said, null = said[:-len(" or null")], " or null"
    else:
        null = ""
    if meta.get("low") is not None and meta.get("high") is not None:
        said += f" in {meta['low']}..{meta['high']}"
    elif meta.get("low") is not None:
        said += f" >= {meta['low']}"
    elif meta.get("above") is not None:
        said += f" > {meta['above']}"
    if meta.get("words"):
        said = f"{' or '.join(map(_word, meta['words']))} or {said}"
    return said + null


def check(key: str, value, hint, meta, shown=None) -> None:
    """A one-line ConfigError unless ``value`` (of the field's type already) is within the
    field's bounds and choices, a float also finite; the message shows ``shown`` (the
    value as the config gave it, before its conversion) where given."""
    if value is None:  # a null the type allowed
        return
    if "choices" in meta:  # the project's wording for a name that is none of a few
        items = list(value) if isinstance(value, (list, tuple, ListConfig)) else [value]
        for item in items:
            if not any(item == c and type(item) is type(c) for c in meta["choices"]):
                raise ConfigError(f"{key}: {item!r} is not one of {', '.join(map(_word, meta['choices']))}")
    elif not _within(value, meta):
        shown = value if shown is None else shown
        if isinstance(shown, (DictConfig, ListConfig)):
            shown = OmegaConf.to_container(shown)
        raise ConfigError(f"{key}: must be {wanted(hint, meta)}, not {shown!r}")


def _within(value, meta) -> bool:
    if any(value == w for w in meta.get("words", ())):
        return True
    if not fits(value, meta.get("kind", Any)):
        return False
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return (math.isfinite(value)
                and (meta.get("low") is None or value >= meta["low"])
                and (meta.get("high") is None or value <= meta["high"])
                and (meta.get("above") is None or value > meta["above"]))
    return True


def _word(choice) -> str:
    return str(choice).lower() if isinstance(choice, bool) else str(choice)
