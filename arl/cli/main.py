"""The ``arl`` command: plugins, data tools and benchmarks (stages are ``arl-*`` apps).

Each subcommand imports its module when it runs (lazily: ``arl plugins`` and ``arl data
check`` must not wait for lightning, matplotlib or scipy)."""

from __future__ import annotations

import argparse
import sys
import warnings

from arl.cli.bench import add_parser as add_bench_parser
from arl.cli.errors import OneLineParser, count, friendly_errors
from arl.cli.quiet import quiet


def _plugins(args) -> None:
    from arl.cli.plugins import run

    run(args)


def _data_synth(args) -> None:
    from arl.data.synthetic import make_dataset

    m = make_dataset(args.out, episodes=args.episodes, frames_per_episode=args.frames,
                     episodes_per_shard=args.episodes_per_shard, cameras=tuple(args.cameras), seed=args.seed)
    print(f"wrote {m['frames']} frames in {len(m['shards'])} shards to {args.out}")


def _data_check(args) -> None:
    from arl.data.check import check_folder

    verdict = check_folder(args.data, args.max_per_file, args.min_positives, args.min_positive_episodes,
                           args.min_regime_frames, progress=args.progress)
    for line in verdict.lines:
        print(line)
    if verdict.failure:
        print(verdict.failure, file=sys.stderr)
        raise SystemExit(1)
    print(verdict.ok)


def _data_stats(args) -> None:
    from arl.data.stats import dataset_stats, plot, table

    stats = dataset_stats(args.data, progress=args.progress)
    print(table(stats))
    if args.png:
        plot(stats, args.png, title=args.data)
        print(f"wrote {args.png}")


def _data_subset(args) -> None:
    from arl.data.subset import make_subset

    m = make_subset(args.data, args.out, fraction=args.fraction, hours=args.hours, seed=args.seed,
                    window=args.window, sigma=args.sigma, oversample=args.oversample, progress=args.progress)
    print(f"wrote {m['frames']} frames ({m['hours']:.3f} h) in {m['config']['windows']} windows of "
          f"{m['episodes']} episodes to {args.out}")


def _data_merge(args) -> None:
    from arl.data.merge import merge_datasets

    m = merge_datasets(args.parts, args.out, copy=args.copy, progress=args.progress)
    print(f"merged {len(m['config']['merged_from'])} parts: {m['frames']} frames in {len(m['shards'])} "
          f"shards to {args.out}")


def _data_import_carla(args) -> None:
    from arl.data.carla_import import import_carla

    with warnings.catch_warnings():  # a skipped frame is one line, not a source location
        warnings.showwarning = lambda message, *_: print(f"warning: {message}", file=sys.stderr)
        m, skipped = import_carla(args.src, args.out, town=args.town, weather=args.weather, traffic=args.traffic,
                                  fps=args.fps, episodes_per_shard=args.episodes_per_shard, skip_bad=args.skip_bad,
                                  progress=args.progress)
    print(f"wrote {m['frames']} frames of {m['episodes']} episodes in {len(m['shards'])} shards to {args.out}"
          + (f" ({skipped} bad frames skipped)" if skipped else ""))


def _attention(args) -> None:
    from arl.probe.attention import sheet

    out = sheet(args.encoders, args.data, args.out, frames=args.frames, stage=args.stage, labels=args.labels,
                progress=args.progress)
    print(f"wrote {out}")


def _progress_flag(p: argparse.ArgumentParser) -> None:
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="a progress bar on stderr (default: when stderr is a terminal)")


def _findings(args) -> None:
    from arl.experiment.borrow import borrowed_runs
    from arl.report.findings import borrowed_row, write

    given = [borrowed_row(spec) for spec in args.row]
    # the rows the recipes borrow (drive.borrows), read from their lenders' folders, then --row's
    borrowed = [*borrowed_runs(args.experiments, args.scale), *given]
    print(write(args.experiments, args.scale, args.out, args.ground_truth, borrowed), end="")


def _summary(args) -> None:
    from arl.report.summary import write

    print(f"wrote {write(args.experiment, open_it=args.open)}")


def parser() -> argparse.ArgumentParser:
    p = OneLineParser(prog="arl", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)

    pl = sub.add_parser("plugins", help="list installed plugins by group (importing none of them)",
                        epilog="arl plugins --test NAME -- -x -k sensor: arguments after -- go to pytest")
    pl.add_argument("group", nargs="?", help="one group, e.g. objectives or arl.encoders")
    pl.add_argument("--check", action="store_true",
                    help="import every plugin and check it against its group's contract; exit 1 naming each broken one")
    pl.add_argument("--test", metavar="NAME",
                    help="run the plugin test kit (arl.testing) on the plugins of distribution NAME (or plugin NAME)")
    pl.set_defaults(func=_plugins)

    add_bench_parser(sub)

    att = sub.add_parser("attention", help="attention maps of encoders on dataset frames (the paper's Fig. 4)")
    att.add_argument("--encoders", nargs="+", required=True, help="RUN/encoder.pt files of arl-train")
    att.add_argument("--data", required=True, help="a dataset folder to take frames from")
    att.add_argument("--out", default="attention.png")
    att.add_argument("--frames", type=count(1), default=6)
    att.add_argument("--stage", default="layer3", help="encoder stage (the paper: ResNet's third)")
    att.add_argument("--labels", nargs="+", help="row names (default: the encoders' pre-training)")
    _progress_flag(att)
    att.set_defaults(func=_attention)

    fnd = sub.add_parser("findings", help="the paper's claims tested on experiment folders (docs/results/findings.md)")
    fnd.add_argument("--experiments", default="runs/experiments", help="the folder of the arl-experiment folders")
    fnd.add_argument("--scale", default="cpu")
    fnd.add_argument("--ground-truth", help="an arl-drive folder of the ground-truth benchmark (claim f)")
    fnd.add_argument("--row", action="append", default=[], metavar="EXPERIMENT:LABEL=FOLDER",
                     help="a row of EXPERIMENT read from another experiment's row folder that ran it, beside "
                          "those the recipes borrow (drive.borrows), which are read without it")
    fnd.add_argument("--out", default="findings.md")
    fnd.set_defaults(func=_findings)

    summ = sub.add_parser("summary", help="one HTML page of an experiment folder: its tables, loss curves, "
                                          "attention maps and driving clips (EXPERIMENT/summary.html)")
    summ.add_argument("experiment", help="an arl-experiment folder, e.g. runs/experiments/quickstart_mini")
    summ.add_argument("--open", action="store_true", help="open the page in the default browser")
    summ.set_defaults(func=_summary)

    data = sub.add_parser("data", help="dataset tools")
    dsub = data.add_subparsers(dest="data_command", required=True)
    synth = dsub.add_parser("synth", help="write synthetic shards in the dataset format (for trying the pipeline)")
    synth.add_argument("out")
    synth.add_argument("--episodes", type=count(1), default=8)
    synth.add_argument("--frames", type=count(1), default=200, help="frames per episode")
    synth.add_argument("--episodes-per-shard", type=count(1), default=1)
    synth.add_argument("--cameras", nargs="+", default=["central"])
    synth.add_argument("--seed", type=int, default=0)
    synth.set_defaults(func=_data_synth)

    check = dsub.add_parser("check", help="validate a dataset folder against the contract and its manifest "
                                          "(and, with --min-*, that a test set can measure every affordance)")
    check.add_argument("data")
    check.add_argument("--max-per-file", type=count(1), default=20, help="problem lines shown per file")
    check.add_argument("--min-positives", type=count(0), default=0, metavar="N",
                       help="fail unless every binary affordance has N positive frames")
    check.add_argument("--min-positive-episodes", type=count(0), default=0, metavar="K",
                       help="fail unless every binary affordance has positives in K episodes")
    check.add_argument("--min-regime-frames", type=count(0), default=0, metavar="M",
                       help="fail unless each psi regime (left, straight, right) has M frames")
    _progress_flag(check)
    check.set_defaults(func=_data_check)

    stats = dsub.add_parser("stats", help="hours, frames, label distribution (table, optional PNG)")
    stats.add_argument("data")
    stats.add_argument("--png", help="also plot the distributions to this PNG")
    _progress_flag(stats)
    stats.set_defaults(func=_data_stats)

    subset = dsub.add_parser("subset", help="a labelled subset of contiguous clips, heading angle ~ Gaussian, "
                                            "positives of every hazard kept")
    subset.add_argument("data")
    size = subset.add_mutually_exclusive_group(required=True)
    size.add_argument("--fraction", type=float, help="of the source frames, e.g. 0.01")
    size.add_argument("--hours", type=float)
    subset.add_argument("--out", required=True)
    subset.add_argument("--seed", type=int, default=0)
    subset.add_argument("--window", type=count(1), default=30, help="frames per clip")
    subset.add_argument("--sigma", type=float, help="target std of the angle in rad (default: the data's)")
    subset.add_argument("--oversample", type=float, default=1.0, metavar="F",
                        help="positives of every binary affordance at F times their share of the source "
                             "(default 1: in proportion)")
    _progress_flag(subset)
    subset.set_defaults(func=_data_subset)

    merge = dsub.add_parser("merge", help="one dataset folder over several collected parts (shards hard-linked)")
    merge.add_argument("parts", nargs="+", help="part folders, or one folder whose subfolders are the parts")
    merge.add_argument("--out", required=True)
    merge.add_argument("--copy", action="store_true", help="copy shards instead of hard-linking them")
    _progress_flag(merge)
    merge.set_defaults(func=_data_merge)

    carla = dsub.add_parser("import-carla", help="convert ARL/coiltraine episode folders into shards")
    carla.add_argument("src")
    carla.add_argument("--out", required=True)
    carla.add_argument("--town", default="unknown")
    carla.add_argument("--weather", default="unknown")
    carla.add_argument("--traffic", default="unknown")
    carla.add_argument("--fps", type=float, default=20.0)
    carla.add_argument("--episodes-per-shard", type=count(1), default=1)
    carla.add_argument("--skip-bad", action="store_true", help="warn about and skip bad frames instead of failing")
    _progress_flag(carla)
    carla.set_defaults(func=_data_import_carla)
    return p


def main(argv: list[str] | None = None) -> None:
    argv = sys.argv[1:] if argv is None else list(argv)
    cut = argv.index("--") if "--" in argv else len(argv)  # what follows goes to pytest (plugins --test)
    p = parser()
    args = p.parse_args(argv[:cut])
    args.pytest_args = argv[cut + 1:]
    if cut < len(argv) and not getattr(args, "test", None):
        p.error("arguments after -- are pytest's, for arl plugins --test NAME only")
    quiet()
    with friendly_errors():
        args.func(args)


if __name__ == "__main__":
    main(sys.argv[1:])
