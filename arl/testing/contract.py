"""What each plugin group's contract asks of a loaded plugin, checked without running it
(``arl plugins --check`` and the kit's first test of every plugin). docs/plugins.md
says the same in words. Each check imports its group's base class when it runs, so
that checking a sensor or a town loads no torch."""

from __future__ import annotations

import inspect


def problems(group: str, name: str, obj) -> list[str]:
    """What is wrong with plugin ``name`` of ``group``; empty when nothing is."""
    group = group.removeprefix("arl.")
    check = _CHECKS[group]
    try:
        return check(name, obj)
    except NotImplementedError as exc:  # a base class's method the plugin was to define
        return [f"does not define {_raised_in(exc)}(), which its group's contract asks for "
                f"(docs/plugins.md, the section on arl.{group})"]
    except Exception as exc:  # noqa: BLE001  whatever a plugin raises is its problem to report
        return [f"{type(exc).__name__}: {exc}"]


def _raised_in(exc: BaseException) -> str:
    """The name of the function that raised ``exc``: the innermost frame of its traceback."""
    tb = exc.__traceback__
    while tb.tb_next is not None:
        tb = tb.tb_next
    return tb.tb_frame.f_code.co_name


def _subclass(obj, base, what: str) -> list[str]:
    if not (inspect.isclass(obj) and issubclass(obj, base)):
        return [f"is {obj!r}, not a subclass of {base.__module__}.{base.__name__} ({what})"]
    return []


def _objective(name, obj):
    from arl.objectives.module import Objective

    return _subclass(obj, Objective, "an objective is a LightningModule built as cls(encoder, **params)")


def _encoder(name, obj):
    from arl.nn.encoder import Encoder

    return _subclass(obj, Encoder, "an encoder gives z from (image, speed, command)")


def _affordance(name, obj):
    import torch

    from arl.probe.affordance import KINDS
    from arl.report.table import Column

    needed = ("name", "key", "kind", "outputs", "dtype", "loss_weight", "label", "head", "fit_statistics",
              "loss", "predict", "metrics", "columns")
    missing = [a for a in needed if not hasattr(obj, a)]
    if missing:
        return [f"has no '{missing[0]}' (an affordance is an object such as arl.api.Affordance's instances)"]
    out = []
    if obj.name != name:
        out.append(f"is named '{obj.name}'; an affordance's name must be its registered name")
    if obj.kind not in KINDS:
        out.append(f"kind '{obj.kind}' is not one of {', '.join(KINDS)}")
    if not isinstance(obj.dtype, torch.dtype):
        out.append(f"dtype {obj.dtype!r} is not a torch dtype")
    if not isinstance(obj.outputs, int) or obj.outputs < 1:
        out.append(f"outputs {obj.outputs!r} is not a positive number of head outputs")
    columns = obj.columns()
    if not columns or not all(isinstance(c, Column) for c in columns):
        out.append("columns() gives no list of arl.api.Column (one per number its metrics return)")
    elif len({c.key for c in columns}) != len(columns):
        out.append("columns() names one metric twice")
    return out


def _sensor(name, obj):
    from arl.sim.sensor import build_sensor

    if not inspect.isclass(obj) and not callable(obj):
        return [f"is {obj!r}, not a class built as cls(**params)"]
    build_sensor(name)  # declarations checked there, one line naming the plugin
    return []


def _town(name, obj):
    from arl.sim.road import TownSpec

    if not callable(obj):
        return [f"is {obj!r}, not a function returning a TownSpec"]
    spec = obj()
    if not isinstance(spec, TownSpec):
        return [f"returned {type(spec).__name__}, not a TownSpec"]
    out = []
    if spec.name != name:
        out.append(f"its TownSpec is named '{spec.name}'; a town's spec name must be its registered name")
    if not spec.presets():
        out.append("its TownSpec has no traffic presets")
    hash(spec)  # towns are cached by their spec: a list in it fails here
    return out


def _agent(name, obj):
    if not callable(obj):
        return [f"is {obj!r}, not a class built as cls(**params)"]
    missing = [a for a in ("act", "reset") if not hasattr(obj, a)]
    return [f"has no '{missing[0]}' (an agent has sensors, reset() and act(obs, info))"] if missing else []


def _conf(name, obj):
    return [f"{path}: {problem}" for path, problem in config_problems(name)]


#: the config groups that configure plugins, and their registry groups
PLUGIN_CONFIG_GROUPS = {"objective": "objectives", "encoder": "encoders", "agent": "agents"}


def config_problems(conf_name: str) -> list[tuple[str, str]]:
    """(file, problem) for each plugin config of ``arl.conf`` package ``conf_name``
    that does not name an installed plugin of its group in its ``name`` key."""
    from importlib.resources import files

    import yaml

    from arl.registry import registry

    package = registry("conf").entries()[conf_name].value
    root = files(package)
    out = []
    for folder, group in PLUGIN_CONFIG_GROUPS.items():
        if not (root / folder).is_dir():
            continue
        for item in sorted((root / folder).iterdir(), key=lambda p: p.name):
            if not item.name.endswith(".yaml"):
                continue
            where = f"{package}/{folder}/{item.name}"
            data = yaml.safe_load(item.read_text()) or {}
            plugin = data.get("name") if isinstance(data, dict) else None
            if plugin is None:
                out.append((where, f"has no 'name' saying which {registry(group).group} plugin it configures"))
            elif plugin not in registry(group):
                out.append((where, f"names {group[:-1]} '{plugin}', which is not installed; installed: "
                                   f"{', '.join(registry(group).names())}"))
    return out


_CHECKS = {"objectives": _objective, "encoders": _encoder, "affordances": _affordance, "sensors": _sensor,
           "towns": _town, "agents": _agent, "conf": _conf}
