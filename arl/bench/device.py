"""``arl bench device``: what the measurements ran on (one JSON line)."""

from __future__ import annotations

import os
import platform
from pathlib import Path


def describe() -> dict:
    import lightning
    import torch
    import torchvision

    row = {"name": "device", "device": "cuda" if torch.cuda.is_available() else "cpu",
           "torch": torch.__version__, "torchvision": torchvision.__version__, "lightning": lightning.__version__,
           "cuda": torch.version.cuda, "python": platform.python_version(),
           "cpus": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count(),
           "cpu": _cpu_model()}
    if torch.cuda.is_available():
        props = torch.cuda.get_device_properties(0)
        row.update(gpu=props.name, gpu_count=torch.cuda.device_count(),
                   gpu_memory_gb=round(props.total_memory / 2**30, 1), capability=f"{props.major}.{props.minor}",
                   bf16=torch.cuda.is_bf16_supported(),
                   cudnn=torch.backends.cudnn.version())
    return row


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def run():
    yield describe()
