"""tools/gpu_check.sh and its summary: the verdicts from hand-written rows, the step windows,
and (slow) the whole check in its CPU mode."""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
from pathlib import Path

import pytest
import torch

from arl.bench.windows import Windows

TOOLS = Path(__file__).parents[2] / "tools"


@pytest.fixture(scope="module")
def summary():
    spec = importlib.util.spec_from_file_location("gpu_summary", TOOLS / "gpu_summary.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _rows(bc_rate: float, bare_rate: float, loader_rate: float, drive_ok: bool = True) -> list[dict]:
    train = {"name": "train_arl", "encoder": "resnet34", "objective": "bc", "precision": "bf16-mixed",
             "compile": "false", "decode": "workers", "device": "cuda", "batch_size": 120, "images_per_step": 120,
             "workers": "auto", "cameras": 3, "images_per_s": bc_rate, "bare_images_per_s": bare_rate,
             "framework_overhead": bare_rate / bc_rate - 1, "wait_ms": 0.1, "checkpoint_s": 0.6, "windows": 3,
             "steps_per_window": 50, "warmup": 30}
    stage = {"name": "pipeline", "scale": "paper", "ok": True, "seconds": 10.0}
    return [
        {"name": "device", "device": "cuda", "gpu": "NVIDIA H100 80GB HBM3", "gpu_memory_gb": 79.1,
         "capability": "9.0", "cpus": 16, "cpu": "x", "torch": "2.9.1", "cuda": "12.8", "torchvision": "0.24.1",
         "lightning": "2.6"},
        train, {**train, "precision": "32-true", "images_per_s": bc_rate / 3, "bare_images_per_s": bare_rate / 3},
        {"name": "loader_workers", "mode": "frames", "decode": "workers", "workers": 16, "images_per_s": loader_rate,
         "repeats": 3, "batch_size": 120, "cameras": 3, "pin_memory": True, "cpus": 16},
        {**stage, "stage": "collect", "step": "paper_t1_50h", "frames": 16000, "episodes": 64, "shards": 64,
         "frames_per_s": 700.0},
        {**stage, "stage": "train", "step": "bc", "steps": 300, "batch_size": 120, "encoder": "resnet34",
         "trainer": "gpu", "images_per_s_with_start": 2000.0},
        {**stage, "stage": "probe", "step": "linear", "metrics": {"red_light": 0.5, "relative_angle": 3.0}},
        {**stage, "stage": "drive", "step": "finetuned", "episodes": 2, "success_rate": 0.0, "route_completion": 12.0}
        if drive_ok else {**stage, "stage": "drive", "step": "finetuned", "ok": False,
                          "error": "arl-drive failed (1): boom"},
        {"name": "part", "part": "train_bf16", "status": "ok", "rc": 0, "seconds": 140, "limit_s": 150},
    ]


def test_verdict_when_the_goals_are_met(summary):
    text = summary.summarize(_rows(bc_rate=21_000, bare_rate=21_500, loader_rate=25_000))
    assert text.startswith("# arl on NVIDIA H100 80GB HBM3:")
    assert "21,000 images/s through arl-train" in text and "goal 20,000: met" in text
    assert "within 5 %: yes" in text and "it feeds the GPU" in text and "ran end to end" in text
    assert "| bc | 32-true | false | workers | 7,000 | 7,167 |" in text
    assert "would take 10 min" in text  # 100k x 120 / 21,000 images/s


def test_verdict_when_they_are_not(summary):
    rows = _rows(bc_rate=12_000, bare_rate=18_000, loader_rate=12_000, drive_ok=False)
    rows.append({"name": "train_arl", "objective": "bc", "precision": "bf16-mixed", "compile": "true",
                 "decode": "workers", "ok": False, "error": "CommandFailed: arl-train failed (1): no C compiler"})
    text = summary.summarize(rows)
    assert ("- FAILED: bc bf16-mixed compile=true decode=workers: CommandFailed: arl-train failed (1): "
            "no C compiler") in text
    assert "goal 20,000: NOT met" in text and "+50.0%; within 5 %: NO" in text
    assert "it does NOT feed the GPU" in text and "| no (67%) |" in text
    assert "did NOT finish (drive finetuned: arl-drive failed (1): boom)" in text


def test_windows_time_only_after_the_warmup():
    w = Windows(warmup=2, windows=3, steps_per_window=2)
    for step in range(1, w.total_steps + 3):
        w.step(step, torch.device("cpu"))
    assert w.total_steps == 8 and len(w.seconds) == 3 and w.done
    assert len(w.rates(images_per_step=10)) == 3


@pytest.mark.slow
@pytest.mark.cli
def test_gpu_check_cpu_mode_runs_every_part(tmp_path):
    """The check end to end at toy sizes on the CPU: every part finishes, every figure is there."""
    out = tmp_path / "check"
    env = {**os.environ, "ARL_GPU_CHECK_CPU": "1"}
    proc = subprocess.run(["bash", str(TOOLS / "gpu_check.sh"), "--out", str(out)], env=env, capture_output=True,
                          text=True, timeout=1500)
    assert proc.returncode == 0, proc.stderr[-3000:]
    rows = [json.loads(line) for line in (out / "gpu_check.jsonl").read_text().splitlines()]
    parts = {r["part"]: r["status"] for r in rows if r["name"] == "part"}
    assert parts == dict.fromkeys(["device", "collect", "loader", "train_bf16", "train_fp32", "train_decode", "smoke"],
                                  "ok")
    loader = {(r["mode"], r["decode"], r["workers"]) for r in rows if r["name"] == "loader_workers"}
    assert loader == {("frames", "workers", 1), ("frames", "workers", 2), ("frames", "device", 1),
                      ("frames", "device", 2), ("pairs", "workers", 1), ("pairs", "workers", 2)}
    decode = next(r for r in rows if r["name"] == "loader_device_decode")
    assert decode["identical_fraction"] == 1.0  # libjpeg-turbo in both places on a CPU
    train = {(r["objective"], r["precision"], r["decode"]) for r in rows if r["name"] == "train_arl"}
    assert train == {("bc", "bf16-mixed", "workers"), ("inverse", "bf16-mixed", "workers"),
                     ("bc", "32-true", "workers"), ("bc", "bf16-mixed", "device")}
    assert all(r["images_per_s"] > 0 and r["bare_images_per_s"] > 0 for r in rows if r["name"] == "train_arl")
    stages = [(r["stage"], r["step"]) for r in rows if r["name"] == "pipeline" and r["ok"]]
    assert stages == [("collect", "paper_t1_50h"), ("collect", "paper_t2_test_1h"), ("train", "bc"),
                      ("probe", "subset"), ("probe", "linear"), ("probe", "finetune"), ("drive", "finetuned")]
    md = (out / "gpu.md").read_text()
    assert "CPU mode at toy sizes" in md and "## Verdict" in md and "ran end to end" in md
