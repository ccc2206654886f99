"""Lazy plugin registries, one per entry-point group of the contract.

Plugins are found through ``importlib.metadata`` entry points so that built-ins and
third-party packages take exactly the same path. Nothing is imported until a name is
asked for: listing the plugins (``arl plugins``) reads entry-point metadata only, and
one broken plugin cannot keep the others from loading.
"""

from __future__ import annotations

import importlib.metadata as md
from dataclasses import dataclass
from typing import Any

GROUPS = (
    "arl.objectives",
    "arl.encoders",
    "arl.affordances",
    "arl.sensors",
    "arl.towns",
    "arl.agents",
    "arl.conf",
)


class PluginError(RuntimeError):
    """A plugin is unknown, registered twice, or fails to import."""


@dataclass(frozen=True)
class Entry:
    name: str
    value: str
    distribution: str
    entry_point: md.EntryPoint

    def load(self) -> Any:
        try:
            return self.entry_point.load()
        except Exception as exc:  # report which plugin broke, not just where
            raise PluginError(
                f"plugin '{self.name}' ({self.value}) from distribution "
                f"'{self.distribution}' failed to import: {type(exc).__name__}: {exc}"
            ) from exc


def _distribution_name(ep: md.EntryPoint) -> str:
    dist = getattr(ep, "dist", None)
    return dist.metadata["Name"] if dist is not None else "<unknown>"


class Registry:
    """Name -> plugin object for one entry-point group, loaded on first use."""

    def __init__(self, group: str):
        self.group = group
        self._entries: dict[str, Entry] | None = None
        self._loaded: dict[str, Any] = {}
        self._local: dict[str, Any] = {}

    @property
    def kind(self) -> str:
        """'encoder' for arl.encoders: how messages name one plugin of the group."""
        return self.group.split(".", 1)[1].removesuffix("s")

    def entries(self) -> dict[str, Entry]:
        if self._entries is None:
            found: dict[str, Entry] = {}
            seen_values: dict[tuple[str, str], str] = {}
            for ep in md.entry_points(group=self.group):
                entry = Entry(ep.name, ep.value, _distribution_name(ep), ep)
                # One distribution can be visible twice on sys.path (an editable
                # install beside a build folder); that is not a conflict.
                if seen_values.get((ep.name, ep.value)) == entry.distribution:
                    continue
                seen_values[(ep.name, ep.value)] = entry.distribution
                if ep.name in found:
                    other = found[ep.name]
                    raise PluginError(
                        f"{self.kind} '{ep.name}' is registered twice: by distribution "
                        f"'{other.distribution}' ({other.value}) and by distribution "
                        f"'{entry.distribution}' ({entry.value})"
                    )
                found[ep.name] = entry
            self._entries = found
        return self._entries

    def names(self) -> list[str]:
        return sorted(set(self.entries()) | set(self._local))

    def __contains__(self, name: str) -> bool:
        return name in self._local or name in self.entries()

    def get(self, name: str) -> Any:
        if name in self._local:
            return self._local[name]
        if name not in self._loaded:
            entries = self.entries()
            if name not in entries:
                raise PluginError(
                    f"unknown {self.kind} '{name}'; installed: {', '.join(self.names()) or 'none'}"
                )
            self._loaded[name] = entries[name].load()
        return self._loaded[name]

    def register(self, name: str, obj: Any) -> None:
        """Register in-process (notebooks, tests); entry points are the normal path."""
        if name in self:
            raise PluginError(f"{self.kind} '{name}' is already registered")
        self._local[name] = obj

    def unregister(self, name: str) -> None:
        self._local.pop(name, None)

    def origin(self, name: str) -> str:
        """How an error names one plugin: ``sensor 'rear' from distribution 'my-pkg'``."""
        if name in self._local:
            return f"{self.kind} '{name}' (registered in-process)"
        entry = self.entries().get(name)
        where = f"distribution '{entry.distribution}'" if entry is not None else "no installed distribution"
        return f"{self.kind} '{name}' from {where}"


_REGISTRIES: dict[str, Registry] = {}


def registry(group: str) -> Registry:
    """The registry of ``group``; ``'objectives'`` is short for ``'arl.objectives'``."""
    full = group if group.startswith("arl.") else f"arl.{group}"
    if full not in GROUPS:
        raise PluginError(f"unknown plugin group '{group}'; groups: {', '.join(GROUPS)}")
    if full not in _REGISTRIES:
        _REGISTRIES[full] = Registry(full)
    return _REGISTRIES[full]


def get(group: str, name: str) -> Any:
    return registry(group).get(name)


def names(group: str) -> list[str]:
    return registry(group).names()
