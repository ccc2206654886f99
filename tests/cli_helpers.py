"""Running console scripts as a user would (a module of its own: tests/sim has a conftest too)."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path


def run_cli(*args: str, cwd: Path | None = None, env: dict | None = None, check: bool = True):
    """Run a console script as a user would, in a fresh process."""
    full_env = {**os.environ, **(env or {})}
    proc = subprocess.run(list(args), cwd=cwd, env=full_env, capture_output=True, text=True, timeout=600)
    if check and proc.returncode != 0:
        raise AssertionError(f"{' '.join(args)} failed ({proc.returncode}):\n{proc.stdout[-3000:]}\n"
                             f"{proc.stderr[-5000:]}")
    return proc



def install_for_cli(source: Path, target: Path) -> dict:
    """``pip install --target`` of a plugin package (no deps, no build isolation); the
    environment in which console scripts see it, entry points and all."""
    import shutil
    import sys

    build = target.parent / f"{Path(source).name}_build"
    shutil.copytree(source, build)  # builds leave files beside the source
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation",
                    "--target", str(target), str(build)], check=True)
    return {"PYTHONPATH": os.pathsep.join([str(target), os.environ.get("PYTHONPATH", "")])}
