"""Can an encoder see the hazards at all? Its image features, trained fully supervised.

A linear probe on a pre-trained encoder can only find what the encoder's features keep.
Before the cpu scale's tables compare pre-trainings, this asks the question under them:
trained end to end on every frame's hazard labels (the image alone, no speed), how well
does each encoder architecture tell the three hazards in the test set? An architecture
that cannot learn a hazard with all the labels will not learn it from 1 % of them.

    python tools/encoder_sight.py --train data/cpu_t1_50h --test data/cpu_t2_test_1h \
        --encoders tiny tiny_grid --steps 1500 --out docs/results/encoder_sight

writes OUT.json and OUT.md (F1 of the positives per hazard, as arl-probe computes it).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import torch
from torch import nn
from torch.nn import functional as F

from arl.api import (BINARY_AFFORDANCES as HAZARDS, OneLineParser, ShardDataModule, bar, build_plugin, f1_positive,
                     friendly_errors, plugin_config)


def hazard_labels(batch: dict) -> torch.Tensor:
    return torch.tensor([[m["affordances"][k] for k in HAZARDS] for m in batch["meta"]])


def train(encoder: nn.Module, data: str, steps: int, batch_size: int) -> tuple[nn.Module, list[float]]:
    """The encoder's image features and a linear head per hazard, trained with each
    hazard's cross-entropy weighted by its negatives to positives so far (the hazards
    are rare); returns the head and the loss every 100 steps."""
    head = nn.Linear(encoder.image_dim, 2 * len(HAZARDS))
    opt = torch.optim.Adam([*encoder.parameters(), *head.parameters()], 3e-4)
    dm = ShardDataModule(data, batch_size=batch_size, num_workers=1, shuffle_buffer=2000)
    dm.setup()
    positives, seen, losses, step = torch.zeros(len(HAZARDS)), 0, [], 0
    with bar(total=steps, desc=f"train {type(encoder).__name__}") as progress:
        while step < steps:
            for batch in dm.train_dataloader():
                y = hazard_labels(batch)
                positives += y.sum(0)
                seen += len(y)
                out = head(encoder.image_features(batch["image"])).view(-1, len(HAZARDS), 2)
                loss = sum(F.cross_entropy(out[:, i], y[:, i], weight=torch.tensor(
                    [1.0, max(1.0, (seen - positives[i].item()) / max(1.0, positives[i].item()))]))
                    for i in range(len(HAZARDS)))
                opt.zero_grad()
                loss.backward()
                opt.step()
                step += 1
                progress.update()
                if step % 100 == 0:
                    losses.append(round(loss.item(), 4))
                if step >= steps:
                    break
    return head, losses


@torch.no_grad()
def test(encoder: nn.Module, head: nn.Module, data: str) -> dict:
    encoder.eval()
    dm = ShardDataModule(data, batch_size=128, num_workers=1, shuffle_buffer=0)
    ys, ps = [], []
    for batch in torch.utils.data.DataLoader(dm.stream(data, shuffle=False, drop_last=False), batch_size=None):
        ys.append(hazard_labels(batch))
        ps.append(head(encoder.image_features(batch["image"])).view(-1, len(HAZARDS), 2).argmax(2))
    y, p = torch.cat(ys), torch.cat(ps)
    out = {}
    for i, k in enumerate(HAZARDS):
        f1 = f1_positive(y[:, i], p[:, i])
        out[k] = {"f1": None if f1 is None else round(100 * f1, 1), "positives": int(y[:, i].sum())}
    return out


def main() -> None:
    ap = OneLineParser(description=__doc__.split("\n")[0])
    ap.add_argument("--train", required=True)
    ap.add_argument("--test", required=True)
    ap.add_argument("--encoders", nargs="+", default=["tiny", "tiny_grid"], help="configs of the encoder group")
    ap.add_argument("--steps", type=int, default=1500)
    ap.add_argument("--batch-size", type=int, default=64)
    ap.add_argument("--out", required=True, help="OUT.json and OUT.md")
    args = ap.parse_args()
    torch.set_num_threads(1)
    rows = {}
    for name in args.encoders:
        torch.manual_seed(0)
        encoder = build_plugin("encoders", plugin_config("encoder", name))
        start = time.time()
        head, losses = train(encoder, args.train, args.steps, args.batch_size)
        rows[name] = {"test": test(encoder, head, args.test), "losses_every_100_steps": losses,
                      "image_features": encoder.image_dim, "wall_s": round(time.time() - start)}
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    about = {"train": args.train, "test": args.test, "steps": args.steps, "batch_size": args.batch_size,
             "camera": "central", "inputs": "image", "encoders": rows}
    out.with_suffix(".json").write_text(json.dumps(about, indent=1))
    lines = [f"Fully supervised hazard F1 (image only, {args.steps} steps of {args.batch_size}, trained on "
             f"`{args.train}`, tested on `{args.test}`):", "",
             "| encoder | image features | " + " | ".join(HAZARDS) + " |", "|---|---|" + "---|" * len(HAZARDS)]
    for name, r in rows.items():
        f1s = ["–" if r["test"][k]["f1"] is None else f"{r['test'][k]['f1']:.1f}" for k in HAZARDS]
        lines.append(f"| {name} | {r['image_features']} | " + " | ".join(f1s) + " |")
    positives = next(iter(rows.values()))["test"]
    lines += ["", "Test positives: " + ", ".join(f"{k} {positives[k]['positives']}" for k in HAZARDS) + "."]
    out.with_suffix(".md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    with friendly_errors():
        main()
