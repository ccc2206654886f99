"""Loading a script of tools/ in a test: tools/ is not a package, its scripts run as files."""

from __future__ import annotations

import importlib.util
from pathlib import Path


def load_tool(name: str):
    spec = importlib.util.spec_from_file_location(name, Path(__file__).parents[1] / "tools" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
