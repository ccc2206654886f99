"""Where the configs live, and building plugins from config sections strictly.

A config key that no parameter takes is an error here, never silently ignored: a
mistyped ``objective.speed_wieght`` must not train with the default. A value of another
type than the parameter's annotation is one too (``encoder.width: must be a whole
number, not 'wide'``), as are those of the sections Hydra instantiates (``_target_``).

The type hints of a signature are read as config values here too (``fits``, ``describe``,
at the end): the stage schemas (arl.schema) use them as well, and import them from here.
"""

from __future__ import annotations

import collections.abc
import dataclasses
import difflib
import inspect
import types
import typing
from importlib.resources import files
from pathlib import Path
from typing import Any, Literal, Union, get_args, get_origin

from omegaconf import DictConfig, OmegaConf

from arl.registry import registry


class ConfigError(ValueError):
    """A config value or key that cannot be used; the message names it."""


def conf_dir() -> str:
    """The config folder: ``arl/conf`` inside a wheel, the repo's ``conf/`` in a checkout."""
    here = Path(__file__).resolve().parent
    for candidate in (here / "conf", here.parent / "conf"):
        if (candidate / "train.yaml").exists():
            return str(candidate)
    raise ConfigError(f"arl's config folder is missing (looked in {here / 'conf'} and {here.parent / 'conf'})")


def _absolute(path: str) -> str:
    return str(Path(path).absolute())


# ``${arl.abspath:PATH}``: a path made absolute against the working folder. Hydra joins a
# multirun job's folder as sweep.dir/subdir, so a subdir that is an absolute out_dir makes
# each job's folder its own out_dir whichever folder the sweep's record goes to
# (conf/reproduce.yaml: an experiment is its folder, also in a sweep over recipes).
if not OmegaConf.has_resolver("arl.abspath"):
    OmegaConf.register_new_resolver("arl.abspath", _absolute)


def accepted_parameters(cls) -> set[str] | None:
    """Keyword parameters of ``cls`` along its MRO while constructors pass ``**kwargs`` up."""
    names: set[str] = set()
    for klass in inspect.getmro(cls):
        init = klass.__dict__.get("__init__")
        if init is None:
            continue
        params = inspect.signature(init).parameters.values()
        names |= {p.name for p in params if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)}
        if not any(p.kind is p.VAR_KEYWORD for p in params):
            return names - {"self"}
    return None  # takes anything


def parameter_hints(cls) -> dict[str, Any]:
    """The type hints of the keyword parameters ``accepted_parameters`` finds; a class
    whose hints cannot be evaluated (a name only imported for type checkers) gives none.
    An unannotated parameter (``hidden=64``) is taken to be of its default's type where
    that is a config scalar: else ``objective.hidden=abc`` would reach the constructor,
    and fail there as a traceback after the run folder is made."""
    hints: dict[str, Any] = {}
    for klass in inspect.getmro(cls):
        init = klass.__dict__.get("__init__")
        if init is None:
            continue
        try:
            found = typing.get_type_hints(init)
        except Exception:  # noqa: BLE001  (NameError, TypeError: unevaluable annotations)
            found = {}
        params = inspect.signature(init).parameters.values()
        by_default = {p.name: type(p.default) for p in params
                      if p.annotation is p.empty and type(p.default) in (bool, int, float, str)}
        hints = {**by_default, **found, **hints}
        if not any(p.kind is p.VAR_KEYWORD for p in params):
            break
    hints.pop("return", None)
    return hints


def check_types(cls, params: dict, prefix: str) -> None:
    """Each value of ``params`` of the type ``cls``'s signature annotates, or one line
    naming ``prefix + key``, the value and the type: ``trainer.max_steps: must be a whole
    number, not 'abc'``. Parameters with neither an annotation nor a scalar default, and
    classes no config value can be (``fits``), are left to ``cls``."""
    hints = parameter_hints(cls)
    for key, value in params.items():
        if key in hints and not fits(value, hints[key]):
            raise ConfigError(f"{prefix}{key}: must be {describe(hints[key])}, not {value!r}")


def to_kwargs(section: DictConfig | dict) -> dict[str, Any]:
    if isinstance(section, DictConfig):
        return OmegaConf.to_container(section, resolve=True)
    return dict(section)


def build_plugin(group: str, section: DictConfig | dict, *args, where: str | None = None, **extra) -> Any:
    """``registry(group).get(section.name)(*args, **params, **extra)``, checking every key.

    ``where`` is the config key that holds ``section`` (default: the group's kind, as
    ``objective``), for the messages."""
    cls, params = plugin_parameters(group, section, where, set(extra))
    return cls(*args, **params, **extra)


def plugin_parameters(group: str, section: DictConfig | dict, where: str | None = None,
                      given: set[str] = frozenset()) -> tuple[type, dict[str, Any]]:
    """The plugin class ``section`` names and the parameters it gives it, every key one
    the class takes and of the type it annotates (``given``: those the caller passes
    itself): what ``build_plugin`` builds, checked without building it."""
    reg = registry(group)
    where = where or reg.kind
    params = to_kwargs(section)
    if "name" not in params:
        raise ConfigError(f"{where}: {_config_named(reg.kind)}has no 'name' saying which {reg.group} plugin it "
                          f"configures; installed: {', '.join(reg.names())}")
    name = params.pop("name")
    cls = reg.get(name)
    check_parameters(cls, params, f"{where}.", reg.origin(name), hidden=set(given) | {"encoder"})
    return cls, params


def check_parameters(cls, params: dict, prefix: str, origin: str, hidden: set[str] = frozenset()) -> None:
    """Each key of ``params`` a parameter of ``cls`` (``origin`` names it in the message,
    which lists the parameters but the ``hidden`` ones the caller passes itself), each
    value of the type the parameter annotates."""
    allowed = accepted_parameters(cls)
    if allowed is not None:
        unknown = sorted(set(params) - allowed)
        if unknown:
            raise ConfigError(f"{prefix}{unknown[0]}: not a parameter of {origin}; "
                              f"{_choices(prefix, unknown[0], allowed - set(hidden), 'parameters')}")
    check_types(cls, params, prefix)


def _config_named(kind: str) -> str:
    """'the config objective/foo.yaml of package my_pkg.conf (distribution 'my-pkg') ',
    when a Hydra app chose it; '' otherwise."""
    from hydra.core.hydra_config import HydraConfig  # lazy: hydra takes 0.5 s; import arl loads this module

    if not HydraConfig.initialized():
        return ""
    option = HydraConfig.get().runtime.choices.get(kind)
    if not option:
        return ""
    return f"the config {kind}/{option}.yaml {config_origin(kind, option)} "


def config_origin(group_dir: str, option: str) -> str:
    """Which config folder holds ``<group_dir>/<option>.yaml``: arl's own, or the
    package (and distribution) of an ``arl.conf`` entry point."""
    if (Path(conf_dir()) / group_dir / f"{option}.yaml").exists():
        return "of arl"
    conf = registry("conf")
    for name in conf.names():
        entry = conf.entries()[name]
        try:
            found = (files(entry.value) / group_dir / f"{option}.yaml").is_file()
        except (ImportError, TypeError):
            continue
        if found:
            return f"of package {entry.value} (distribution '{entry.distribution}')"
    return "(not found in arl's configs nor any arl.conf package)"


INSTANTIATE_KEYS = ("_target_", "_partial_", "_recursive_", "_convert_", "_args_")


def check_target(section: DictConfig | dict, prefix: str) -> None:
    """A section Hydra instantiates (``_target_: lightning.pytorch.loggers.CSVLogger``):
    its class imports, and each key is a parameter of it of the annotated type."""
    from hydra.utils import get_class  # lazy, as HydraConfig above

    params = to_kwargs(section)
    target = params.get("_target_")
    if not isinstance(target, str):
        raise ConfigError(f"{prefix}_target_: is not set; give the class this section builds")
    for key in INSTANTIATE_KEYS:
        params.pop(key, None)
    try:
        cls = get_class(target)
    except Exception:  # noqa: BLE001  (ImportError, AttributeError, ValueError: hydra's wording)
        raise ConfigError(f"{prefix}_target_: cannot import '{target}'") from None
    check_parameters(cls, params, prefix, target)


def check_keys(section: DictConfig | dict, allowed, where: str) -> None:
    unknown = sorted(set(section) - set(allowed))
    if unknown:
        raise ConfigError(f"{where}{unknown[0]}: unknown key; {_choices(where, unknown[0], allowed, 'keys')}")


def _choices(prefix: str, name: str, allowed, what: str) -> str:
    """'did you mean trainer.max_steps?' where ``allowed`` has names close to ``name``
    (a misspelling is the likeliest unknown key), else every one of them."""
    close = difflib.get_close_matches(name, sorted(allowed), n=1)
    if close:
        return f"did you mean {prefix}{close[0]}?"
    return f"{what}: {', '.join(sorted(allowed))}"


# Python type hints read as config values: whether a value fits one, and what one asks
# for in the words the error messages use ("a whole number", "true or false").
#
# A config holds only null, booleans, numbers, strings, lists and mappings, so a hint
# naming another class (a Path, an Accelerator, a timedelta) cannot be judged from a
# config value: the value fits it, and the class that takes it judges it.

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
