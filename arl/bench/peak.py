"""``arl bench peak``: the pre-training step against what these cores can do.

For each encoder (default ``tiny_grid``, the cpu scale's, and ``resnet34``, the paper's),
one JSON line with:

- the FLOPs of one pre-training step (the objective's loss, its backward and the Adam
  step, on a ready batch, as ``arl bench train``'s bare loop runs it), counted with
  torch's ``FlopCounterMode`` (convolutions and matrix products, forward and backward:
  what the step's arithmetic is; batch norm, ReLU and Adam count nothing), its time and
  so its achieved GFLOP/s;
- the same convolutions and linear layers alone (each layer's input shape, weight and
  stride recorded from the step, run as bare ``conv2d``/``linear`` ops forward and
  backward, one after the other), and a large square GEMM: the peak these cores reach on
  this arithmetic, and the step's fraction of it;

and one line per variant of the step (``--variants``: memory format, optimiser, threads,
batch size, torch.compile, bf16 autocast), its images/s as a ratio to the unchanged step.

The machine is shared and its speed drifts, so every figure comes from one interleaved
run: each repeat times the step, then each measurement (the bare layers, the GEMM, each
on all threads and on one, and every variant) with the step again after it (step, A,
step, B, step, ...), and each measurement is compared with the steps just before and
after it; every ratio is the median of the per-repeat ratios. The peak is the best of
the bare layers and the GEMM, on all threads or one, in each repeat.
"""

from __future__ import annotations

import contextlib
import os
import statistics
import sys
import time
from pathlib import Path
from typing import Callable

import torch
from torch import nn
from torch.nn import functional as F
from torch.utils.flop_counter import FlopCounterMode

from arl.nn.threads import torch_threads

#: each encoder's batch: the cpu scale's 64; resnet34 8 (it trains ~30 images/s on 2 cores)
BATCH = {"resnet34": 8}
DEFAULT_BATCH = 64
#: what the variants change (``Step``'s keywords, or a batch-size factor)
VARIANTS = {
    "contiguous": dict(channels_last=False),  # NCHW instead of the encoders' channels_last
    "adam_foreach": dict(optimizer="foreach"),  # torch's multi-tensor Adam (the CPU default is a loop)
    "adam_fused": dict(optimizer="fused"),  # the whole Adam update in one pass per tensor
    "adam_loop": dict(optimizer="loop"),  # torch's per-tensor loop (the CPU default today)
    "threads_1": dict(threads=1),  # one intra-op thread instead of torch's default
    "batch_x0.5": dict(batch_factor=0.5),
    "batch_x2": dict(batch_factor=2.0),
    "compile": dict(compile="default"),  # torch.compile of the trunk (arl-train's compile=true)
    "bf16_autocast": dict(autocast=True),  # not the same loss curve: reported, never kept
}
DEFAULT_VARIANTS = {"tiny_grid": [v for v in VARIANTS if v != "adam_loop"],
                    "resnet34": ["contiguous", "adam_foreach", "adam_fused", "threads_1", "bf16_autocast"]}
GEMM_N = 2048


def _section(group: str, name: str) -> dict:
    from omegaconf import OmegaConf

    from arl.config import conf_dir

    path = Path(conf_dir()) / group / f"{name}.yaml"
    return OmegaConf.to_container(OmegaConf.load(path)) if path.is_file() else {"name": name}


def _batch(objective, batch_size: int, seed: int = 0) -> dict:
    from arl.bench.train import _batches

    torch.manual_seed(seed)
    return _batches(1, batch_size, "cpu", objective.needs_pairs)[0]


class Step:
    """One pre-training step on a ready batch: ``objective.training_step``, backward, Adam.

    The unchanged step is what arl-train runs on a CPU (the model and images channels_last,
    ``configure_optimizers``'s Adam, torch's threads); the keywords are the variants
    (``optimizer``: default, the objective's; loop, foreach or fused, torch's Adam so)."""

    def __init__(self, encoder: str = "tiny_grid", objective: str = "bc", batch_size: int = DEFAULT_BATCH,
                 seed: int = 0, channels_last: bool = True, optimizer: str = "default", threads: int | None = None,
                 compile: str | None = None, autocast: bool = False):
        from arl.config import build_plugin
        from arl.nn.compile import compile_encoder

        torch.manual_seed(seed)
        self.objective = build_plugin("objectives", _section("objective", objective),
                                      build_plugin("encoders", _section("encoder", encoder)))
        self.objective.log = lambda *a, **k: None  # no trainer to log to
        self.objective.train()
        if not channels_last:
            self.objective.to(memory_format=torch.contiguous_format)
            self.objective.encoder.prepare = _prepare_contiguous
        if optimizer == "default":
            self.opt = self.objective.configure_optimizers()["optimizer"]
        else:
            self.opt = torch.optim.Adam(self.objective.parameters(), lr=self.objective.lr,
                                        weight_decay=self.objective.weight_decay,
                                        foreach=optimizer == "foreach", fused=optimizer == "fused")
        if compile:
            compile_encoder(self.objective.encoder, compile)
        self.threads, self.autocast = threads, autocast
        self.batch = _batch(self.objective, batch_size, seed)
        self.images = batch_size * (2 if self.objective.needs_pairs else 1)
        self.steps = 0

    def __call__(self) -> torch.Tensor:
        """One step; its loss."""
        threads = torch_threads(self.threads) if self.threads else contextlib.nullcontext()
        cast = torch.autocast("cpu", dtype=torch.bfloat16) if self.autocast else contextlib.nullcontext()
        with threads:
            with cast:
                loss = self.objective.training_step(self.batch, self.steps)
            self.opt.zero_grad(set_to_none=True)
            loss.backward()
            self.opt.step()
        self.steps += 1
        return loss.detach()


def _prepare_contiguous(image: torch.Tensor) -> torch.Tensor:
    if image.dtype == torch.uint8:
        image = image.float().div_(255.0)
    return image.contiguous()


def count_flops(fn: Callable[[], object]) -> int:
    with FlopCounterMode(display=False) as counter:
        fn()
    return counter.get_total_flops()


class Layers:
    """The step's convolutions and linear layers as bare ops, forward and backward, in turn.

    Recorded from one forward pass of the step (input shape and memory format, whether the
    input needs a gradient, the layer's weight and settings); each op then runs on random
    tensors of those shapes with a gradient of its output's shape, as in the step."""

    def __init__(self, step: Step):
        self.ops: list[tuple[str, Callable[[], None]]] = []
        hooks = [m.register_forward_hook(self._record) for m in step.objective.modules()
                 if isinstance(m, (nn.Conv2d, nn.Linear))]
        try:
            step.objective.training_step(step.batch, 0)  # with autograd on: which inputs need a gradient
        finally:
            for h in hooks:
                h.remove()
        self.flops = count_flops(self)
        self.by_kind = {kind: count_flops(lambda k=kind: self(k)) for kind in ("conv", "linear")}

    def _record(self, module, inputs, output) -> None:
        x = inputs[0]
        fmt = torch.channels_last if x.dim() == 4 and x.is_contiguous(memory_format=torch.channels_last) \
            and not x.is_contiguous() else torch.contiguous_format
        needs_grad = x.requires_grad
        xin = torch.randn(x.shape).contiguous(memory_format=fmt).requires_grad_(needs_grad)
        w = module.weight.detach().clone().requires_grad_(True)
        b = None if module.bias is None else module.bias.detach().clone().requires_grad_(True)
        if isinstance(module, nn.Conv2d):
            def op(m=module, xin=xin, w=w, b=b):
                return F.conv2d(xin, w, b, m.stride, m.padding, m.dilation, m.groups)
            kind = "conv"
        else:
            def op(xin=xin, w=w, b=b):
                return F.linear(xin, w, b)
            kind = "linear"
        grad = torch.randn(output.shape).contiguous(
            memory_format=torch.channels_last if output.dim() == 4 else torch.contiguous_format)
        leaves = [t for t in (xin, w, b) if t is not None and t.requires_grad]

        def run(op=op, grad=grad, leaves=leaves):
            op().backward(grad)
            for t in leaves:
                t.grad = None
        self.ops.append((kind, run))

    def __call__(self, kind: str | None = None) -> None:
        for k, run in self.ops:
            if kind is None or k == kind:
                run()


def gemm(n: int = GEMM_N) -> tuple[Callable[[], None], int]:
    a, b = torch.randn(n, n), torch.randn(n, n)
    out = torch.empty(n, n)
    return (lambda: torch.mm(a, b, out=out)), 2 * n ** 3


def _with_threads(fn: Callable[[], object], threads: int) -> Callable[[], None]:
    def run() -> None:
        with torch_threads(threads):
            fn()
    return run


def _timed(fn: Callable[[], object], times: int) -> Callable[[], float]:
    def run() -> float:
        t0 = time.perf_counter()
        for _ in range(times):
            fn()
        return (time.perf_counter() - t0) / times
    return run


def measure(encoder: str = "tiny_grid", objective: str = "bc", batch_size: int | None = None, repeats: int = 5,
            steps: int | None = None, variants=None, gemm_n: int = GEMM_N) -> list[dict]:
    """The peak row and one row per variant, from one interleaved run."""
    batch_size = batch_size or BATCH.get(encoder, DEFAULT_BATCH)
    variants = DEFAULT_VARIANTS.get(encoder, list(VARIANTS)) if variants is None else list(variants)
    unknown = sorted(set(variants) - set(VARIANTS))
    if unknown:
        raise SystemExit(f"error: arl bench peak --variants: unknown {', '.join(unknown)}; "
                         f"known: {', '.join(VARIANTS)}")
    base = Step(encoder, objective, batch_size)
    base()  # allocations and oneDNN's first-call set-up out of the count
    flops = count_flops(base)
    layers = Layers(base)
    mm, mm_flops = gemm(gemm_n)
    steps = steps or (1 if encoder == "resnet34" else 2)
    step_fn = _timed(base, steps)
    others: dict[str, Callable[[], float]] = {
        "layers": _timed(layers, steps), "gemm": _timed(mm, max(1, steps)),
        "layers_1thread": _timed(_with_threads(layers, 1), steps), "gemm_1thread": _timed(_with_threads(mm, 1), 1)}
    images = {"step": base.images}
    warmups = {}
    for name in variants:
        kw = dict(VARIANTS[name])
        bs = max(1, round(batch_size * kw.pop("batch_factor", 1.0)))
        variant = Step(encoder, objective, bs, **kw)
        print(f"peak: {encoder}: warming up {name} ...", file=sys.stderr, flush=True)
        t0 = time.perf_counter()
        for _ in range(2):  # torch.compile compiles forward and backward here
            variant()
        warmups[name] = time.perf_counter() - t0
        others[name], images[name] = _timed(variant, steps), variant.images
    seconds: dict[str, list[float]] = {"step": [], **{name: [] for name in others}}
    #: per repeat and measurement, the step's seconds just before and just after it
    beside: dict[str, list[float]] = {name: [] for name in others}
    for fn in (step_fn, *others.values()):  # a warm-up round
        fn()
    for r in range(repeats):
        before = step_fn()
        seconds["step"].append(before)
        for name, fn in others.items():  # step, A, step, B, step, ...: each against the steps beside it
            seconds[name].append(fn())
            after = step_fn()
            seconds["step"].append(after)
            beside[name].append((before * after) ** 0.5)
            before = after
        print(f"peak: {encoder}: repeat {r + 1}/{repeats}: step {statistics.median(seconds['step']) * 1e3:.0f} ms",
              file=sys.stderr, flush=True)
    med = {name: statistics.median(s) for name, s in seconds.items()}

    def gflops(name, work):  # (this measurement's, the steps' beside it) GFLOP/s per repeat
        return [work / s / 1e9 for s in seconds[name]], [flops / s / 1e9 for s in beside[name]]

    layers_gf, step_by_layers = gflops("layers", layers.flops)
    gemm_gf, step_by_gemm = gflops("gemm", mm_flops)
    layers1_gf, _ = gflops("layers_1thread", layers.flops)
    gemm1_gf, _ = gflops("gemm_1thread", mm_flops)
    # the peak: the best these cores do on the same arithmetic alone (layers or GEMM, 1 thread or all)
    peak_gf = [max(v) for v in zip(layers_gf, gemm_gf, layers1_gf, gemm1_gf)]
    step_gf = [(a * b) ** 0.5 for a, b in zip(step_by_layers, step_by_gemm)]
    row = {"name": f"peak_{encoder}_{objective}", "encoder": encoder, "objective": objective,
           "batch_size": batch_size, "gflop_per_step": flops / 1e9,
           "gflop_per_image": flops / base.images / 1e9,
           "layers_gflop": layers.flops / 1e9, "conv_gflop": layers.by_kind["conv"] / 1e9,
           "linear_gflop": layers.by_kind["linear"] / 1e9, "layers": len(layers.ops),
           "step_ms": med["step"] * 1e3, "images_per_s": base.images / med["step"],
           "step_gflops": flops / med["step"] / 1e9,
           "layers_alone_ms": med["layers"] * 1e3, "layers_alone_gflops": statistics.median(layers_gf),
           "layers_alone_1thread_gflops": statistics.median(layers1_gf),
           "gemm_n": gemm_n, "gemm_gflops": statistics.median(gemm_gf),
           "gemm_1thread_gflops": statistics.median(gemm1_gf),
           "peak_gflops": statistics.median(peak_gf),
           "fraction_of_peak": statistics.median(s / p for s, p in zip(step_gf, peak_gf)),
           "fraction_of_layers_alone": statistics.median(s / lg for s, lg in zip(step_by_layers, layers_gf)),
           "fraction_of_gemm": statistics.median(s / g for s, g in zip(step_by_gemm, gemm_gf)),
           "repeats": repeats, "steps_per_repeat": steps, "threads": torch.get_num_threads(),
           "interop_threads": torch.get_num_interop_threads(), "loadavg_1min": os.getloadavg()[0]}
    rows = [row]
    for name in variants:
        rates = [images[name] / s for s in seconds[name]]
        ratios = [(images[name] / s) / (base.images / b) for s, b in zip(seconds[name], beside[name])]
        rows.append({"name": f"peak_{encoder}_{objective}_variant", "encoder": encoder, "variant": name,
                     "batch_size": images[name] // (2 if base.objective.needs_pairs else 1),
                     "images_per_s": statistics.median(rates), "vs_step": statistics.median(ratios),
                     "vs_step_min": min(ratios), "vs_step_max": max(ratios),
                     "warmup_s": warmups[name], "repeats": repeats})
    return rows


def run(encoders=("tiny_grid", "resnet34"), objective: str = "bc", repeats: int = 5, steps: int | None = None,
        variants=None, batch_size: int | None = None, gemm_n: int = GEMM_N):
    for encoder in encoders:
        yield from measure(encoder, objective, batch_size=batch_size, repeats=repeats, steps=steps,
                           variants=variants, gemm_n=gemm_n)
