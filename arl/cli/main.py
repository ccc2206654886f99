"""The ``arl`` command: plugins, data tools and benchmarks (stages are ``arl-*`` apps)."""

from __future__ import annotations

import argparse
import json
import sys

from arl.cli.errors import friendly_errors


def _plugins(args) -> None:
    from arl.registry import GROUPS, registry

    groups = [registry(args.group).group] if args.group else list(GROUPS)
    for group in groups:
        print(f"{group}:")
        rows = registry(group).describe()
        if not rows:
            print("  (none installed)")
        width = max((len(r["name"]) for r in rows), default=0)
        for r in rows:
            print(f"  {r['name']:<{width}}  [{r['distribution']}]  {r['description']}")


def _bench(args) -> None:
    if args.what == "loader":
        from arl.bench.loader import run
        rows = run(args.data, repeats=args.repeats)
    elif args.what == "train":
        from arl.bench.train import run
        rows = run(encoders=tuple(args.encoders), steps=args.steps, repeats=args.repeats)
    else:
        from arl.sim.bench import run_all
        rows = run_all(repeats=args.repeats)
    for row in rows:
        print(json.dumps(row), flush=True)


def _data_synth(args) -> None:
    from arl.data.synthetic import make_dataset

    m = make_dataset(args.out, episodes=args.episodes, frames_per_episode=args.frames,
                     episodes_per_shard=args.episodes_per_shard, cameras=tuple(args.cameras), seed=args.seed)
    print(f"wrote {m['frames']} frames in {len(m['shards'])} shards to {args.out}")


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="arl", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)

    pl = sub.add_parser("plugins", help="list installed plugins by group")
    pl.add_argument("group", nargs="?", help="one group, e.g. objectives or arl.encoders")
    pl.set_defaults(func=_plugins)

    bench = sub.add_parser("bench", help="benchmarks; print one JSON object per line")
    bench.add_argument("what", choices=["loader", "train", "sim"])
    bench.add_argument("--data", help="loader: a dataset folder (default: synthetic shards)")
    bench.add_argument("--encoders", nargs="+", default=["tiny", "resnet34"])
    bench.add_argument("--steps", type=int, default=30)
    bench.add_argument("--repeats", type=int, default=5)
    bench.set_defaults(func=_bench)

    data = sub.add_parser("data", help="dataset tools")
    dsub = data.add_subparsers(dest="data_command", required=True)
    synth = dsub.add_parser("synth", help="write synthetic shards in the dataset format (for trying the pipeline)")
    synth.add_argument("out")
    synth.add_argument("--episodes", type=int, default=8)
    synth.add_argument("--frames", type=int, default=200, help="frames per episode")
    synth.add_argument("--episodes-per-shard", type=int, default=1)
    synth.add_argument("--cameras", nargs="+", default=["central"])
    synth.add_argument("--seed", type=int, default=0)
    synth.set_defaults(func=_data_synth)
    return p


def main(argv: list[str] | None = None) -> None:
    args = parser().parse_args(argv)
    with friendly_errors():
        args.func(args)


if __name__ == "__main__":
    main(sys.argv[1:])
