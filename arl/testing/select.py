"""Which plugins the kit tests: all installed ones, or those of some distributions or names."""

from __future__ import annotations

from arl.registry import GROUPS, PluginError, registry


def selection(select: str | None) -> dict[str, list[str]]:
    """Group -> the plugin names to test. ``select``: a comma-separated list of
    distribution names or plugin names; None or empty: every installed plugin."""
    wanted = {s.strip() for s in (select or "").split(",") if s.strip()}
    out: dict[str, list[str]] = {}
    seen: set[str] = set()
    for group in GROUPS:
        reg = registry(group)
        names = []
        for name in reg.names():
            entry = reg.entries().get(name)
            dist = entry.distribution if entry is not None else None
            if not wanted or name in wanted or dist in wanted:
                names.append(name)
                seen |= {name, dist} & wanted
        out[group] = names
    unknown = sorted(wanted - seen)
    if unknown:
        dists = sorted({e.distribution for g in GROUPS for e in registry(g).entries().values()})
        raise PluginError(f"--arl-select: '{unknown[0]}' is neither an installed plugin nor a distribution "
                          f"with plugins; distributions: {', '.join(dists)}")
    return out
