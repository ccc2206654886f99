"""How often a labelled set's standing frames carry a stop affordance, against its moving ones.

The expert stands only for a hazard or a red light, so in its data a speed near zero all
but implies a stop label: a model that reads the speed can learn that shortcut instead of
the picture, and then never starts from a standstill (docs/results/drive_diagnosis_*).
This measures how strong the shortcut is in a set (meta.json only, no image decoded):

    python tools/standing_stops.py data/cpu_t1_50h_labelled_0.04h data/cpu_t1_50h_labelled_0.2h
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from arl.api import BINARY_AFFORDANCES, STANDING_MPS, OneLineParser, dataset_samples, friendly_errors


def count(metas: Iterable[dict]) -> dict[str, dict[str, int]]:
    """Per "standing" / "moving": frames, frames with any stop affordance, and per affordance."""
    out = {s: {"frames": 0, "stop": 0, **dict.fromkeys(BINARY_AFFORDANCES, 0)} for s in ("standing", "moving")}
    for meta in metas:
        row = out["standing" if meta["speed"] < STANDING_MPS else "moving"]
        row["frames"] += 1
        positive = [k for k in BINARY_AFFORDANCES if meta["affordances"][k]]
        row["stop"] += bool(positive)
        for k in positive:
            row[k] += 1
    return out


def line(name: str, counts: dict[str, dict[str, int]]) -> str:
    def share(s: str) -> str:
        c = counts[s]
        return f"{c['stop']} of {c['frames']} {s} frames ({100 * c['stop'] / max(1, c['frames']):.0f} %)"

    kinds = ", ".join(f"{k} {counts['standing'][k]}" for k in BINARY_AFFORDANCES)
    return f"| {name} | {share('standing')} | {share('moving')} | {kinds} |"


def main() -> None:
    p = OneLineParser(description=__doc__.splitlines()[0])
    p.add_argument("datasets", nargs="+", help="dataset folders")
    args = p.parse_args()
    print(f"| dataset | with a stop label, standing (< {STANDING_MPS} m/s) | moving | standing, per affordance |")
    print("|---|---|---|---|")
    for folder in args.datasets:
        print(line(Path(folder).name, count(meta for _, _, meta in dataset_samples(Path(folder)))))


if __name__ == "__main__":
    with friendly_errors():
        main()
