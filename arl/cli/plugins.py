"""``arl plugins``: what is installed (from entry-point metadata, importing nothing),
``--check`` (import every plugin and hold it to its group's contract) and ``--test``
(the plugin test kit, arl.testing, on one distribution's plugins)."""

from __future__ import annotations

import ast
import importlib.util
import sys
from pathlib import Path

from arl.registry import GROUPS, Entry, PluginError, registry


def describe(entry: Entry) -> str:
    """The first line of the plugin's docstring (or its ``description=``), read from
    its source file without importing it; empty where the source cannot be found."""
    module, _, attr = entry.value.partition(":")
    path = _source_file(module)
    if path is None:
        return ""
    try:
        tree = ast.parse(path.read_text())
    except (OSError, SyntaxError, UnicodeDecodeError):
        return ""
    for node in tree.body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)) and node.name == attr:
            return _first_line(ast.get_docstring(node))
        if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == attr for t in node.targets):
            call = node.value
            for kw in getattr(call, "keywords", []):
                if kw.arg == "description" and isinstance(kw.value, ast.Constant):
                    return _first_line(str(kw.value.value))
    return _first_line(ast.get_docstring(tree))


def _first_line(doc: str | None) -> str:
    return doc.strip().splitlines()[0] if doc and doc.strip() else ""


def _source_file(module: str) -> Path | None:
    """The module's file, found without executing any package: only the top-level
    package is looked up by the import system, the rest by path."""
    top, *rest = module.split(".")
    try:
        spec = importlib.util.find_spec(top)
    except (ImportError, ValueError):
        return None
    if spec is None:
        return None
    if not rest:
        return Path(spec.origin) if spec.origin and spec.origin.endswith(".py") else None
    for base in spec.submodule_search_locations or []:
        p = Path(base, *rest)
        for candidate in (p.with_suffix(".py"), p / "__init__.py"):
            if candidate.is_file():
                return candidate
    return None


def listing(groups) -> list[str]:
    lines = []
    for group in groups:
        reg = registry(group)
        lines.append(f"{group}:")
        names = reg.names()
        if not names:
            lines.append("  (none installed)")
        width = max(map(len, names), default=0)
        for name in names:
            entry = reg.entries().get(name)
            where, about = ("in-process", "") if entry is None else (entry.distribution, describe(entry))
            lines.append(f"  {name:<{width}}  [{where}]  {about}".rstrip())
    return lines


def check(groups) -> list[str]:
    """One line per plugin that fails to import or breaks its group's contract."""
    from arl.testing.contract import problems  # lazy: listing the plugins imports nothing

    out = []
    for group in groups:
        reg = registry(group)
        for name in reg.names():
            try:
                obj = reg.get(name)
            except PluginError as exc:
                out.append(f"{group} {name}: {exc}")
                continue
            out += [f"{group} {name}: {reg.origin(name)}: {p}" for p in problems(group, name, obj)]
    return out


def run(args) -> None:
    groups = [registry(args.group).group] if args.group else list(GROUPS)
    if args.test:
        raise SystemExit(test(args.test, args.pytest_args))
    for line in listing(groups):
        print(line)
    if args.check:
        broken = check(groups)
        for line in broken:
            print(f"BROKEN {line}", file=sys.stderr)
        if broken:
            print(f"broken plugins: {len(broken)}", file=sys.stderr)
            raise SystemExit(1)
        print(f"every plugin of {', '.join(groups)} imports and keeps to its group's contract")


def test(select: str, pytest_args: list[str]) -> int:
    """The test kit on the plugins of distribution (or plugin name) ``select``; the slow
    tests only when ``pytest_args`` pick marks themselves (``-m slow``)."""
    try:
        import pytest  # lazy: an optional dependency, for --test only
    except ImportError:
        raise PluginError("arl plugins --test needs pytest (pip install pytest)") from None
    from arl.cli.quiet import pytest_args as quiet_args  # lazy, as pytest
    from arl.testing.select import selection  # lazy, as pytest

    selection(select)  # an unknown name is one line here, not a pytest collection error
    marks = [] if "-m" in pytest_args else ["-m", "not slow"]
    return int(pytest.main(["--pyargs", "arl.testing", f"--arl-select={select}", "-p", "no:cacheprovider",
                            *quiet_args(), *marks, *pytest_args]))
