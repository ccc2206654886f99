"""`arl bench peak`: the step's counted FLOPs against the same layers alone, and its variants."""

import json

import pytest
import torch

from arl.bench import peak
from cli_helpers import run_cli

PEAK_KEYS = {"name", "encoder", "batch_size", "gflop_per_step", "gflop_per_image", "step_ms", "images_per_s",
             "step_gflops", "layers_alone_gflops", "gemm_gflops", "peak_gflops", "fraction_of_peak",
             "fraction_of_layers_alone", "repeats", "threads"}
VARIANT_KEYS = {"name", "encoder", "variant", "batch_size", "images_per_s", "vs_step", "repeats"}


def test_peak_rows_on_a_tiny_batch():
    rows = peak.measure("tiny_grid", batch_size=4, repeats=1, steps=1, variants=["adam_fused", "batch_x2"],
                        gemm_n=64)
    head, *variants = rows
    assert PEAK_KEYS <= set(head) and head["name"] == "peak_tiny_grid_bc"
    # the bare layers are the step's arithmetic, FLOP for FLOP
    assert head["layers_gflop"] == pytest.approx(head["gflop_per_step"])
    assert head["conv_gflop"] + head["linear_gflop"] == pytest.approx(head["gflop_per_step"])
    # each fraction divides by a step timed beside its own reference, so on a busy host
    # neither bounds the other: positive is all a test can ask
    assert head["step_gflops"] > 0 and head["fraction_of_peak"] > 0 and head["fraction_of_layers_alone"] > 0
    assert [v["variant"] for v in variants] == ["adam_fused", "batch_x2"]
    assert all(VARIANT_KEYS <= set(v) and v["vs_step"] > 0 for v in variants)
    assert variants[1]["batch_size"] == 8


def test_step_flops_scale_with_the_batch():
    small, big = (peak.count_flops(peak.Step("tiny_grid", batch_size=n)) for n in (2, 4))
    assert big == 2 * small


def test_unknown_variant_is_one_line():
    with pytest.raises(SystemExit, match="unknown nope"):
        peak.measure("tiny_grid", batch_size=2, repeats=1, variants=["nope"])


def test_contiguous_variant_computes_the_same_losses():
    """The memory format changes the kernels, not the arithmetic's result beyond rounding."""
    a, b = peak.Step("tiny_grid", batch_size=4), peak.Step("tiny_grid", batch_size=4, channels_last=False)
    assert _losses(b, 3) == pytest.approx(_losses(a, 3), rel=1e-4)


def _losses(step, n=5):
    torch.manual_seed(1)  # the heads' dropout draws the same masks for both steps
    return [step().item() for _ in range(n)]


def test_fused_adam_gives_the_same_loss_curve():
    """CPU Adam fused (the one change of the step that paid, 1.03-1.06x in arl bench peak)
    against torch's per-tensor loop (the objectives' Adam on a CPU before): the same
    losses and weights after a few steps, up to float rounding."""
    today, fused = peak.Step("tiny_grid", batch_size=4, optimizer="loop"), \
        peak.Step("tiny_grid", batch_size=4, optimizer="fused")
    assert not today.opt.defaults["fused"] and not today.opt.defaults["foreach"] and fused.opt.defaults["fused"]
    assert _losses(fused) == pytest.approx(_losses(today), rel=1e-5)
    for (name, a), b in zip(today.objective.state_dict().items(), fused.objective.state_dict().values()):
        assert torch.allclose(a.float(), b.float(), rtol=1e-4, atol=1e-6), name


@pytest.mark.cli
def test_bench_peak_prints_json_lines():
    proc = run_cli("arl", "bench", "peak", "--encoders", "tiny_grid", "--batch-size", "4", "--repeats", "1",
                   "--steps", "1", "--variants", "adam_fused")
    rows = [json.loads(line) for line in proc.stdout.splitlines()]
    assert [r["name"] for r in rows] == ["peak_tiny_grid_bc", "peak_tiny_grid_bc_variant"]
    assert PEAK_KEYS <= set(rows[0]) and VARIANT_KEYS <= set(rows[1])
