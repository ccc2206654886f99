"""Running arl's own commands from a benchmark, as a user would, each with its log."""

from __future__ import annotations

import shlex
import shutil
import subprocess
import sys
import time
from pathlib import Path


def console_script(name: str) -> str:
    """``name`` as installed beside this interpreter (a venv need not be on PATH), else from PATH."""
    beside = Path(sys.executable).with_name(name)
    return str(beside) if beside.exists() else (shutil.which(name) or name)


class CommandFailed(RuntimeError):
    pass


def run_logged(args: list[str], log: Path, timeout: float | None = None) -> float:
    """Runs ``console_script(args[0]) args[1:]`` with stdout and stderr into ``log``;
    the wall seconds, or CommandFailed with the log's last line."""
    cmd = [console_script(args[0]), *args[1:]]
    log.parent.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    with open(log, "w") as fh:
        fh.write(f"$ {shlex.join(args)}\n")
        fh.flush()
        proc = subprocess.run(cmd, stdout=fh, stderr=subprocess.STDOUT, timeout=timeout)
    if proc.returncode != 0:
        tail = [line for line in log.read_text().strip().splitlines() if line.strip()][-1:] or ["(no output)"]
        raise CommandFailed(f"{args[0]} failed ({proc.returncode}): {tail[0].strip()}  [log: {log}]")
    return time.perf_counter() - t0


def failure(exc: BaseException) -> str:
    """One line for a benchmark row that failed: the exception's kind and last line."""
    lines = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {lines[-1] if lines else ''}".strip()
