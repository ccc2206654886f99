"""Plugin distributions made on the spot: a dist-info folder with entry points and the
modules it names, on a folder that goes on sys.path or PYTHONPATH (as pip --target
would leave them, without building anything)."""

from __future__ import annotations

import textwrap
from pathlib import Path


def fake_distribution(root: Path, dist: str, groups: dict[str, dict[str, str]],
                      modules: dict[str, str] | None = None, files: dict[str, str] | None = None) -> Path:
    """``groups``: entry-point group -> {name: "module:attr"}; ``modules``: module name ->
    source; ``files``: other files by path (configs). Returns ``root``."""
    info = root / f"{dist.replace('-', '_')}-1.0.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 1.0\n")
    sections = [f"[{group}]\n" + "\n".join(f"{k} = {v}" for k, v in entries.items())
                for group, entries in groups.items()]
    (info / "entry_points.txt").write_text("\n\n".join(sections) + "\n")
    for name, src in (modules or {}).items():
        path = root / f"{name.replace('.', '/')}.py"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(src))
    for rel, text in (files or {}).items():
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(textwrap.dedent(text))
    return root
