"""``arl bench WHAT [options]``: the benchmarks' command line (JSON lines on stdout, progress on stderr).

Each benchmark module (arl.bench.*) is imported when it runs: most load torch or the
simulator, and ``arl --help`` must not wait for them."""

from __future__ import annotations

import contextlib
import json
import os
import sys
from typing import Iterator, TextIO

from arl.cli.errors import count


def _loader(args):
    from arl.bench import loader

    if not args.workers:
        return loader.run(args.data, repeats=args.repeats)
    if not args.data:
        raise SystemExit("error: arl bench loader --workers needs --data DATA (a dataset folder)")
    rows = loader.with_workers(args.data, workers=[int(w) for w in args.workers], batch_size=args.batch_size,
                               cameras=args.cameras, modes=args.modes, decodes=args.decode, windows=args.repeats)
    if "device" not in args.decode:
        return rows
    return _chain(rows, loader.device_decode(args.data, batch_size=args.batch_size, repeats=args.repeats))


def _chain(*iterables):
    for rows in iterables:
        yield from rows


def _train(args):
    from arl.bench import train

    steps = args.steps or 30
    if not args.data:
        return train.in_memory(encoders=tuple(args.encoders or ["tiny", "resnet34"]), steps=steps,
                               repeats=args.repeats)
    return _chain(*(train.through_arl_train(
        args.data, encoder=encoder, objectives=args.objectives, precisions=args.precision, compiles=args.compile,
        decodes=args.decode, batch_size=args.batch_size, workers=str(workers), cameras=args.cameras,
        device=args.device, warmup=args.warmup, windows=args.repeats, steps_per_window=max(1, steps // args.repeats),
        out=args.out) for encoder in (args.encoders or ["resnet34"]) for workers in (args.workers or ["auto"])))


def _pipeline(args):
    from arl.bench import pipeline

    sizes = {k: v for k, v in vars(args).items() if v is not None and k in (
        "episodes", "frames", "test_episodes", "test_frames", "collect_workers", "linear_steps", "finetune_steps",
        "labelled_fraction", "routes", "max_route_m", "max_steps", "drive_workers", "trainer", "batch_size",
        "loader_workers")}
    if args.steps:
        sizes["steps"] = args.steps
    return pipeline.run(args.work, scale=args.scale, stages=args.stages, encoder=(args.encoders or [None])[0], **sizes)


def _peak(args):
    from arl.bench import peak

    return peak.run(encoders=tuple(args.encoders or ["tiny_grid", "resnet34"]), objective=args.objectives[0],
                    repeats=args.repeats, steps=args.steps, variants=args.variants,
                    batch_size=args.batch_size)


def _simple(module: str, **kw):
    def rows(args):
        from importlib import import_module

        return import_module(f"arl.bench.{module}").run(**{k: getattr(args, v) for k, v in kw.items()})
    return rows


COMMANDS = {
    "device": (_simple("device"), "the device, torch and CPU the other figures come from"),
    "loader": (_loader, "loader images/s: one worker against bare JPEG decoding, or --workers N... on --data"),
    "train": (_train, "training images/s and arl-train's overhead over the bare step (--data: with the loader)"),
    "peak": (_peak, "the pre-training step's GFLOP/s against the same convolutions and GEMMs alone; "
                    "variants of the step (--variants) as ratios to it"),
    "sim": (_simple("sim", repeats="repeats"), "simulator frames/s per core by town, traffic and cameras"),
    "render": (_simple("render", repeats="repeats"), "three cameras against stock highway-env intersection-v0's "
                                                     "grayscale image (interleaved); ms per sensor"),
    "collect": (_simple("collect", repeats="repeats"), "arl-collect frames/s with 1 and 2 workers, bytes per frame"),
    "probe": (_simple("probe", repeats="repeats"), "a linear probe on 36,000 cached features; feature extraction; "
                                                   "the fine-tuning jitter, hue compiled and not"),
    "drive": (lambda args: __import__("arl.bench.drive", fromlist=["run"]).run(
        encoders=tuple(args.encoders or ["tiny", "resnet34"]), repeats=args.repeats, full=not args.quick,
        against=args.against),
              "model-driven frames/s; the ground-truth benchmark's time"),
    "pipeline": (_pipeline, "every stage at a scale's settings on small data (a smoke run), each stage timed"),
}


def add_parser(sub) -> None:
    bench = sub.add_parser("bench", help="benchmarks; print one JSON object per line",
                           description="Benchmarks: one JSON object per line on stdout, progress on stderr.")
    bench.add_argument("what", choices=list(COMMANDS), help="; ".join(f"{k}: {h}" for k, (_, h) in COMMANDS.items()))
    bench.add_argument("--repeats", type=count(1), default=5, help="repeats, or timed windows, to take the median of")
    bench.add_argument("--data", help="loader, train: a dataset folder (loader default: synthetic shards)")
    bench.add_argument("--quick", action="store_true", help="drive: skip the full 300-episode benchmark")
    bench.add_argument("--against", metavar="REF", help="drive: only this code's batched and one-at-a-time frames/s "
                                                        "against the one-at-a-time frames/s at git REF, alternated")
    bench.add_argument("--encoders", nargs="+", help="train, drive: encoders (default tiny resnet34; train with --data "
                                                      "resnet34; peak: tiny_grid resnet34); pipeline: the encoder "
                                                      "instead of the scale's")
    bench.add_argument("--steps", type=count(1), help="train: timed steps (default 30); pipeline: pre-training steps "
                                                 "(300); peak: steps per timed repeat (default 2, resnet34 1)")
    bench.add_argument("--variants", nargs="*", help="peak: variants of the step to time against it (default: all "
                                                     "for tiny_grid, the cheap ones for resnet34; a bare --variants: "
                                                     "none)")
    bench.add_argument("--workers", nargs="+", help="loader: worker counts to measure; train --data: data.num_workers "
                                                     "(default auto)")
    bench.add_argument("--batch-size", type=count(1), help="loader, train --data, pipeline (default 120, the scale's); "
                                                       "peak (default 64, resnet34 8)")
    bench.add_argument("--cameras", nargs="+", default=["central", "left", "right"], help="loader, train --data")
    bench.add_argument("--modes", nargs="+", default=["frames", "pairs"], choices=["frames", "pairs"],
                       help="loader --workers: frames (BC) and/or (t, t+k) pairs (inverse, forward, ST-DIM)")
    bench.add_argument("--decode", nargs="+", default=["workers"], choices=["workers", "device"],
                       help="loader --workers, train --data: where JPEGs are decoded (data.decode)")
    bench.add_argument("--objectives", nargs="+", default=["bc"], help="train --data; peak: the first")
    bench.add_argument("--precision", nargs="+", help="train --data: trainer.precision values "
                                                       "(default bf16-mixed on a GPU, 32-true on a CPU)")
    bench.add_argument("--compile", nargs="+", default=["false"],
                       help="train --data: compile values (false, true, a mode)")
    bench.add_argument("--warmup", type=count(0), default=20, help="train --data: steps before the timed windows")
    bench.add_argument("--device", choices=["cuda", "cpu"], help="train: default cuda when there is one")
    bench.add_argument("--out", help="train --data: keep the arl-train run folders here")
    bench.add_argument("--work", help="pipeline: the folder for its data, runs and logs")
    bench.add_argument("--scale", default="paper", help="pipeline: the scale whose settings it runs")
    bench.add_argument("--stages", nargs="+", default=["collect", "train", "probe", "drive"], help="pipeline")
    n = count(1)
    for flag, kind in (("--episodes", n), ("--frames", n), ("--test-episodes", n), ("--test-frames", n),
                       ("--collect-workers", n), ("--linear-steps", n), ("--finetune-steps", n),
                       ("--labelled-fraction", float), ("--routes", n), ("--max-route-m", float),
                       ("--max-steps", n), ("--drive-workers", n), ("--trainer", str), ("--loader-workers", count(0))):
        bench.add_argument(flag, type=kind, help="pipeline")
    bench.set_defaults(func=main)


@contextlib.contextmanager
def rows_out() -> Iterator[TextIO]:
    """The stream for the JSON lines, with everything else that would reach stdout sent
    to stderr meanwhile: this process's prints and Lightning's progress bar (which draws
    on stdout), and the output of the processes it starts (file descriptor 1)."""
    sys.stdout.flush()
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # a stdout without a descriptor (a test's capture)
        fd = None
    if fd != 1:
        rows = sys.stdout
        with contextlib.redirect_stdout(sys.stderr):
            yield rows
        return
    saved = os.dup(1)
    try:
        os.dup2(2, 1)
        with os.fdopen(os.dup(saved), "w", buffering=1) as rows, contextlib.redirect_stdout(sys.stderr):
            yield rows
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def main(args) -> None:
    """Prints each row as it comes; a pipeline row with ``ok: false`` ends with exit code 1."""
    if args.what == "pipeline" and not args.work:
        raise SystemExit("error: arl bench pipeline needs --work DIR")
    if args.batch_size is None and args.what not in ("pipeline", "peak"):  # peak: each encoder's own
        args.batch_size = 120
    failed = False
    with rows_out() as out:
        for row in COMMANDS[args.what][0](args):
            print(json.dumps(row), file=out, flush=True)
            failed = failed or row.get("ok") is False
    if failed:
        print(f"error: arl bench {args.what}: a stage failed (see its row's error)", file=sys.stderr)
        raise SystemExit(1)
