"""Python type hints read as config values: whether a value fits one, and what one asks
for in the words the error messages use ("a whole number", "true or false").

A config holds only null, booleans, numbers, strings, lists and mappings, so a hint
naming another class (a Path, an Accelerator, a timedelta) cannot be judged from a
config value: the value fits it, and the class that takes it judges it.
"""

from __future__ import annotations

import collections.abc
import dataclasses
import types
import typing
from typing import Any, Literal, Union, get_args, get_origin

SEQUENCES = (list, tuple, collections.abc.Sequence, collections.abc.Iterable, collections.abc.Collection)
MAPPINGS = (dict, collections.abc.Mapping, collections.abc.MutableMapping)
WORDS = {bool: "true or false", int: "a whole number", float: "a number", str: "a string"}
PLURALS = {bool: "booleans", int: "whole numbers", float: "numbers", str: "strings"}


def options(hint) -> tuple:
    """The members of a Union (``X | Y``, ``Optional[X]``), or the hint alone."""
    if get_origin(hint) in (Union, types.UnionType):
        return get_args(hint)
    return (hint,)


def is_optional(hint) -> bool:
    return type(None) in options(hint)


def fits(value, hint) -> bool:
    """Whether a config value can be given where ``hint`` is annotated."""
    if hint is Any or hint is object or isinstance(hint, (str, typing.ForwardRef)):
        return True
    if hint is None or hint is type(None):
        return value is None
    origin, args = get_origin(hint), get_args(hint)
    if origin in (Union, types.UnionType):
        return any(fits(value, a) for a in args)
    if origin is Literal:
        return any(value == a and type(value) is type(a) for a in args)
    if hint is bool:
        return isinstance(value, bool)
    if hint is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if hint is float:
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if hint is str:
        return isinstance(value, str)
    container = origin or hint
    if container in SEQUENCES:
        if not isinstance(value, (list, tuple)):
            return False
        if container is tuple and args and Ellipsis not in args:
            return len(value) == len(args) and all(fits(v, a) for v, a in zip(value, args))
        items = [a for a in args if a is not Ellipsis]
        return all(fits(v, items[0]) for v in value) if items else True
    if container in MAPPINGS or dataclasses.is_dataclass(hint):
        if not isinstance(value, dict):
            return False
        return all(fits(v, args[1]) for v in value.values()) if len(args) == 2 else True
    return True  # a class no config value is: its own constructor judges


def describe(hint) -> str:
    """What ``hint`` asks for: 'a whole number or null', 'one of auto, never', 'a list of strings'."""
    words, literals = [], []
    for h in options(hint):
        if get_origin(h) is Literal:
            literals += [str(a) for a in get_args(h)]
        elif h is not type(None):
            words.append(_one(h))
    if literals:  # 16 and '16' read the same in a message
        words.insert(0, f"one of {', '.join(dict.fromkeys(literals))}")
    if "a number" in words and "a whole number" in words:
        words.remove("a whole number")
    if is_optional(hint):
        words.append("null")
    words = list(dict.fromkeys(words))
    return " or ".join(words) if words else "any value"


def _one(hint) -> str:
    if hint is Any or hint is object or isinstance(hint, (str, typing.ForwardRef)):
        return "any value"
    if hint in WORDS:
        return WORDS[hint]
    origin, args = get_origin(hint), get_args(hint)
    container = origin or hint
    if container in SEQUENCES:
        items = [a for a in args if a is not Ellipsis]
        return f"a list of {PLURALS[items[0]]}" if items and items[0] in PLURALS else "a list"
    if container in MAPPINGS or dataclasses.is_dataclass(hint):
        return "a mapping"
    return f"a {getattr(hint, '__name__', str(hint))}"
