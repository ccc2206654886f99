"""What ending blocked cars early (arl-drive ``blocked_s``) would change, measured on drives.

A learned car that stands with the way clear usually stands until the route's time limit,
and those frames are most of a driving table's time. ``blocked_s`` ends such an episode
once the car's clear wait (``stood_clear_s`` in episodes.csv, arl.drive.episode) reaches
it. Two measurements tell whether a threshold is safe and what it saves:

- ``--waits``: condition folders driven without the rule. The rule ends an episode exactly
  when its longest clear wait reaches the threshold (the episode is the same up to then),
  so these give, for each threshold, the episodes it would end and the successes among
  them (a success it ends is a result the rule changes).
- ``--pairs REF=BLOCKED``: the same condition driven without and with the rule (the
  reference may be a committed run). Episodes are matched by (route, repetition,
  weather); frames (``steps``) are the cost, independent of the host's speed.

    python tools/blocked_effect.py --waits RUN/town01_train/regular \\
        --pairs docs/results/runs/table4_data_ablation_cpu/drive/ROW/town02_new/regular=RUN_B30 \\
        --thresholds 10 20 30 60 > docs/results/blocked_episodes.md
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path


def episodes(folder: str) -> list[dict]:
    path = Path(folder) / "episodes.csv"
    if not path.is_file():
        sys.exit(f"error: {path}: no such file (a condition folder of an arl-drive run holds one)")
    with open(path) as fh:
        return list(csv.DictReader(fh))


def _key(row: dict) -> tuple:
    return row["route"], row["repetition"], row["weather"]


def waits_table(folders: list[str], thresholds: list[float]) -> list[str]:
    head = " | ".join(f"ends at {t:g} s (successes)" for t in thresholds)
    out = ["| condition | episodes | successes | longest clear wait, successes | longest, all | " + head + " |",
           "|---" * (5 + len(thresholds)) + "|"]
    for folder in folders:
        rows = episodes(folder)
        if "stood_clear_s" not in rows[0]:
            sys.exit(f"error: {folder}/episodes.csv: no stood_clear_s column (driven before arl-drive recorded it)")
        wait = [float(r["stood_clear_s"]) for r in rows]
        won = [w for w, r in zip(wait, rows) if r["outcome"] == "success"]
        ends = " | ".join(f"{sum(w >= t for w in wait)} ({sum(w >= t for w in won)})" for t in thresholds)
        out.append(f"| {folder} | {len(rows)} | {len(won)} | {max(won, default=0):.2f} s | {max(wait):.2f} s | "
                   f"{ends} |")
    return out


def pairs_table(pairs: list[str]) -> list[str]:
    out = ["| reference | with the rule | episodes | frames, reference | frames, with the rule | ratio | "
           "success % | completion % | outcomes changed |", "|---" * 9 + "|"]
    for pair in pairs:
        if "=" not in pair:
            sys.exit(f"error: --pairs: {pair!r} is not REF=BLOCKED (two condition folders)")
        ref_dir, new_dir = pair.split("=", 1)
        ref = {_key(r): r for r in episodes(ref_dir)}
        new = {_key(r): r for r in episodes(new_dir)}
        if set(ref) != set(new):
            sys.exit(f"error: {new_dir}: its episodes are not those of {ref_dir}")
        keys = sorted(ref)
        steps = [sum(int(d[k]["steps"]) for k in keys) for d in (ref, new)]
        success = [100 * sum(d[k]["outcome"] == "success" for k in keys) / len(keys) for d in (ref, new)]
        completion = [sum(float(d[k]["completion"]) for k in keys) / len(keys) for d in (ref, new)]
        changes: dict[str, int] = {}
        for k in keys:
            if ref[k]["outcome"] != new[k]["outcome"]:
                change = f"{ref[k]['outcome']} -> {new[k]['outcome']}"
                changes[change] = changes.get(change, 0) + 1
        said = ", ".join(f"{n} {c}" for c, n in sorted(changes.items())) or "none"
        out.append(f"| {ref_dir} | {new_dir} | {len(keys)} | {steps[0]:,} | {steps[1]:,} | "
                   f"{steps[1] / max(1, steps[0]):.3f} | {success[0]:.0f} / {success[1]:.0f} | "
                   f"{completion[0]:.1f} / {completion[1]:.1f} | {said} |")
    return out


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--waits", nargs="*", default=[], help="condition folders driven without the rule")
    p.add_argument("--pairs", nargs="*", default=[], help="REF=BLOCKED condition folders")
    p.add_argument("--thresholds", nargs="+", type=float, default=[10.0, 20.0, 30.0, 60.0])
    args = p.parse_args(argv)
    if not args.waits and not args.pairs:
        p.error("give --waits, --pairs or both")
    lines = []
    if args.waits:
        lines += ["Clear waits of drives without the rule (`stood_clear_s`): the episodes each threshold ends",
                  "and, in brackets, the successes among them.", "", *waits_table(args.waits, args.thresholds), ""]
    if args.pairs:
        lines += ["The same episodes without and with the rule: frames driven (the cost) and what changed.", "",
                  *pairs_table(args.pairs), ""]
    print("\n".join(lines))


if __name__ == "__main__":
    main()
