"""``typed(cfg, Schema)``: a composed stage config checked against its schema.

Keys first (an unknown one is named with the keys its section has, as
``arl.config.check_keys`` says it), then types (OmegaConf merges the config into the
structured schema and converts what it can: ``"5"`` to 5), then unset values, bounds
and choices, then the schema's ``extra_checks(cfg)`` if it has one: what one field's
bounds cannot say (a value against another, the bounds arl gives the keys of an open
section), so that the stage's command refuses it before torch loads too. The config
comes back with exactly its own keys, its values converted: the schema never adds a
key, so the config a run saves is the one that was composed.
"""

from __future__ import annotations

import dataclasses
import re
import typing
from typing import Any, get_args, get_origin

from omegaconf import DictConfig, ListConfig, OmegaConf
from omegaconf.errors import ConfigKeyError, OmegaConfBaseException

from arl.config import MAPPINGS, SEQUENCES, ConfigError, check_keys, options
from arl.schema.fields import check, wanted


def typed(cfg: DictConfig, schema: type) -> DictConfig:
    """``cfg`` as ``schema`` types it, or a one-line ConfigError naming the key."""
    _check_keys(cfg, schema, "")
    try:
        merged = OmegaConf.merge(OmegaConf.structured(schema), cfg)
    except OmegaConfBaseException as exc:
        raise ConfigError(_message(schema, exc)) from None
    _check_values(merged, cfg, schema, "", schema)
    unset = sorted(k for k in OmegaConf.missing_keys(merged) if "later" not in _field_at(schema, k)[1])
    if unset:  # in an open section (callbacks.probe.data)
        raise ConfigError(f"{unset[0]}: is not set; give it ({unset[0]}=...)")
    out = OmegaConf.create(_same_keys(OmegaConf.to_container(merged, resolve=False),
                                      OmegaConf.to_container(cfg, resolve=False)))
    OmegaConf.set_struct(out, True)
    OmegaConf.copy_cache(cfg, out)  # ${now:...} as Hydra resolved it for the run folder
    if hasattr(schema, "extra_checks"):
        schema.extra_checks(out)
    return out


def require(cfg: DictConfig, schema: type, key: str) -> None:
    """A one-line ConfigError when ``key``, a value the schema lets stay unset until the
    stage needs it (``given_later``), is unset now that it does."""
    parent, _, name = key.rpartition(".")
    if OmegaConf.is_missing(OmegaConf.select(cfg, parent) if parent else cfg, name):
        raise ConfigError(f"{key}: is not set; give {_field_at(schema, key)[1]['later']}")


def check_ranges(params: dict, schema: type, prefix: str) -> None:
    """The bounds ``schema``'s fields give the keys of an open section (``params``, already
    of its signature's types) that it has, as one line naming ``prefix + key``: a range a
    signature's types cannot say is checked before the stage builds or writes anything."""
    hints = _hints(schema)
    for f in dataclasses.fields(schema):
        if f.name in params:
            check(f"{prefix}{f.name}", params[f.name], hints[f.name], f.metadata)


def _hints(schema: type) -> dict[str, Any]:
    return typing.get_type_hints(schema)


def _section(hint) -> tuple[type | None, str]:
    """The schema of a nested section and how it nests: ('one' | 'list' | 'map')."""
    for h in options(hint):
        if dataclasses.is_dataclass(h):
            return h, "one"
        origin, args = get_origin(h), get_args(h)
        if origin in SEQUENCES and args and dataclasses.is_dataclass(args[0]):
            return args[0], "list"
        if origin in MAPPINGS and len(args) == 2 and dataclasses.is_dataclass(args[1]):
            return args[1], "map"
    return None, ""


def _children(node, name: str, how: str, where: str):
    """(node, where) of the sections under ``node[name]``, interpolations and unset values left out."""
    if name not in node or OmegaConf.is_missing(node, name) or OmegaConf.is_interpolation(node, name):
        return []
    child = node[name]
    if how == "one" and isinstance(child, DictConfig):
        return [(child, f"{where}{name}.")]
    if how == "list" and isinstance(child, ListConfig):
        return [(item, f"{where}{name}[{i}].") for i, item in enumerate(child) if isinstance(item, DictConfig)]
    if how == "map" and isinstance(child, DictConfig):
        return [(child[k], f"{where}{name}.{k}.") for k in child if isinstance(child[k], DictConfig)]
    return []


def _check_keys(node: DictConfig, schema: type, where: str) -> None:
    """Unknown keys, section by section; each item of a list of sections is also merged
    into its schema on its own, since OmegaConf names a bad value in one by its last key only."""
    hints = _hints(schema)
    check_keys(node, hints, where)
    for name, hint in hints.items():
        sub, how = _section(hint)
        if sub is not None and name in node:
            for child, at in _children(node, name, how, where):
                _check_keys(child, sub, at)
                if how != "one":
                    try:
                        OmegaConf.merge(OmegaConf.structured(sub), child)
                    except OmegaConfBaseException as exc:
                        raise ConfigError(at + _message(sub, exc)) from None


def _check_values(node: DictConfig, given: DictConfig, schema: type, where: str, root: type) -> None:
    """Unset values, bounds and choices of ``node`` (typed); ``given`` is the same section
    as composed, whose values the messages show."""
    meta = {f.name: f.metadata for f in dataclasses.fields(schema)}
    for name, hint in _hints(schema).items():
        key = f"{where}{name}"
        if OmegaConf.is_missing(node, name):
            if "later" not in meta[name]:
                what = meta[name].get("needed")
                raise ConfigError(f"{key}: is not set; give {what or f'it ({key}=...)'}")
            continue
        sub, how = _section(hint)
        if sub is not None:
            composed = dict((at, c) for c, at in _children(given, name, how, where))
            for child, at in _children(node, name, how, where):
                _check_values(child, composed.get(at, OmegaConf.create()), sub, at, root)
            continue
        if meta[name] or float in options(hint):
            try:
                value = node[name]  # resolves an interpolation, typed as the field
            except OmegaConfBaseException as exc:
                raise ConfigError(_message(root, exc)) from None
            check(key, value, hint, meta[name], _as_given(given, name))


def _as_given(given: DictConfig, name: str):
    try:
        return given[name]
    except OmegaConfBaseException:
        return None


def _message(schema: type, exc: OmegaConfBaseException) -> str:
    key = exc.full_key or str(exc.key)
    if isinstance(exc, ConfigKeyError):
        return f"{key}: unknown key"
    hint, meta = _field_at(schema, key)
    if hint is None:
        return f"{key}: {str(exc.msg).splitlines()[0]}"
    return f"{key}: must be {wanted(hint, meta)}, not {_value(exc.value)!r}"


def _value(value):
    return OmegaConf.to_container(value) if isinstance(value, (DictConfig, ListConfig)) else value


def _field_at(schema: type, key: str) -> tuple[Any, dict]:
    """The hint and metadata of the field at ``key`` ('pretrain[1].objective', 'data.batch_size')."""
    hint, meta = schema, {}
    for token in re.findall(r"\[\d+\]|[^.\[\]]+", key):
        hint = next((h for h in options(hint) if h is not type(None)), hint)
        origin, args = get_origin(hint), get_args(hint)
        if dataclasses.is_dataclass(hint) and not token.startswith("["):
            fields = {f.name: f for f in dataclasses.fields(hint)}
            if token not in fields:
                return None, {}
            hint, meta = _hints(hint)[token], fields[token].metadata
        elif origin in SEQUENCES and args and token.startswith("["):
            hint, meta = args[0], {}
        elif origin in MAPPINGS and len(args) == 2:
            hint, meta = args[1], {}
        else:
            return None, {}
    return hint, meta


def _same_keys(typed_value, original):
    """``typed_value`` cut down to the keys of ``original`` (in its order); a whole number
    given for a number stays as given (``max_route_m: 300``, not ``300.0``)."""
    if isinstance(typed_value, dict) and isinstance(original, dict):
        return {k: _same_keys(typed_value[k], v) for k, v in original.items()}
    if isinstance(typed_value, list) and isinstance(original, list) and len(typed_value) == len(original):
        return [_same_keys(t, o) for t, o in zip(typed_value, original)]
    if type(typed_value) is float and type(original) is int and typed_value == original:
        return original
    return typed_value
