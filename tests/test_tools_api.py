"""The study scripts in tools/ import arl through arl.api only (issue 36): what they use
is public, named in one place, and stays working when arl's modules move."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import arl.api

TOOLS = sorted((Path(__file__).resolve().parent.parent / "tools").glob("*.py"))


def arl_imports(path: Path):
    """(line, module, names) of every import of arl in ``path``, inside functions too."""
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name == "arl" or alias.name.startswith("arl."):
                    yield node.lineno, alias.name, []
        elif isinstance(node, ast.ImportFrom) and node.module and (
                node.module == "arl" or node.module.startswith("arl.")):
            yield node.lineno, node.module, [a.name for a in node.names]


def test_there_are_tools():
    assert len(TOOLS) >= 5


@pytest.mark.parametrize("path", TOOLS, ids=lambda p: p.name)
def test_a_tool_imports_arl_api_only(path):
    wrong = [f"tools/{path.name}:{line}: imports {module}" for line, module, _ in arl_imports(path)
             if module != "arl.api"]
    assert not wrong, "import these from arl.api (add them to its studies group):\n" + "\n".join(wrong)


@pytest.mark.parametrize("path", TOOLS, ids=lambda p: p.name)
def test_what_a_tool_imports_arl_api_has(path):
    missing = [f"tools/{path.name}:{line}: {name}" for line, module, names in arl_imports(path)
               if module == "arl.api" for name in names if name not in arl.api.__all__]
    assert not missing, "not in arl.api:\n" + "\n".join(missing)
