"""The markdown summary of a tools/gpu_check.sh run (the future docs/results/gpu.md).

Reads the JSON lines the check wrote (``arl bench`` rows and the script's ``part``
rows) and answers the issue's questions: how fast ResNet34 pre-trains in bf16 and fp32,
how close arl-train comes to the bare step, whether the loader feeds the GPU, and
whether the paper-scale pipeline runs end to end.

    python tools/gpu_summary.py RUN/gpu_check.jsonl > RUN/gpu.md
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

GOAL_IMAGES_PER_S = 20_000  # ResNet34 BC in bf16 on one H100
GOAL_OVERHEAD = 0.05  # arl-train within 5 % of the bare step
PAPER_STEPS, PAPER_BATCH, CHECKPOINT_EVERY = 100_000, 120, 1000


def read_rows(path: str | Path) -> list[dict]:
    rows = []
    for i, line in enumerate(Path(path).read_text().splitlines(), 1):
        line = line.strip()
        if not line.startswith("{"):
            continue
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError as exc:
            raise SystemExit(f"error: {path}:{i}: not a JSON line ({exc})") from None
    return rows


def _n(x, digits=0) -> str:
    return "–" if x is None else f"{x:,.{digits}f}"


def _pct(x) -> str:
    return "–" if x is None else f"{x:+.1%}"


def _all(rows, name):
    return [r for r in rows if r.get("name") == name]


def _by(rows, name):
    """The rows of one measurement that succeeded."""
    return [r for r in _all(rows, name) if r.get("ok", True)]


def _failures(rows, name, what) -> list[str]:
    return [f"- FAILED: {what(r)}: {r['error']}" for r in _all(rows, name) if r.get("ok") is False]


def _best(rows, **match):
    hits = [r for r in rows if all(r.get(k) == v for k, v in match.items())]
    return max(hits, key=lambda r: r["images_per_s"], default=None)


def _section(lines, title: str, rows: list, missing: str) -> bool:
    lines += [f"## {title}", ""]
    if not rows:
        lines += [missing, ""]
    return bool(rows)


def _training(rows, lines):
    train = _by(rows, "train_arl")
    if not _section(lines, "Training through arl-train (real shard loader) against the bare step", train,
                    "No training measurement finished (see Parts)."):
        lines += _failures(rows, "train_arl", lambda r: f"{r['objective']} {r['precision']} compile={r['compile']}")
        return
    first = train[0]
    lines += [f"{first['encoder']} at 88x200, batch {first['batch_size']}, {first['cameras']} cameras, "
              f"loader workers `{first['workers']}`; images are those the encoder sees (an inverse-model pair counts "
              f"two). Median of {first['windows']} windows of {first['steps_per_window']} steps after "
              f"{first['warmup']} warm-up steps. Overhead: arl-train's step time over the bare step's, minus 1 "
              "(the bare step: loss, backward and Adam on batches already on the device). Wait: median time between "
              "two steps (fetching, decoding, moving the next batch).", "",
              "| objective | precision | compile | decode | arl-train images/s | bare step images/s | overhead "
              "| wait ms | checkpoint s |", "|---|---|---|---|---|---|---|---|---|"]
    for r in train:
        lines.append(f"| {r['objective']} | {r['precision']} | {r['compile']} | {r['decode']} "
                     f"| {_n(r['images_per_s'])} | {_n(r['bare_images_per_s'])} | {_pct(r['framework_overhead'])} "
                     f"| {_n(r['wait_ms'], 1)} "
                     f"| {_n(r['checkpoint_s'], 2)} |")
    failed = _failures(rows, "train_arl", lambda r: f"{r['objective']} {r['precision']} compile={r['compile']} "
                                                   f"decode={r['decode']}")
    lines += ["", *failed] if failed else []
    lines.append("")


def _loader(rows, lines):
    loader = _by(rows, "loader_workers")
    if not _section(lines, "The loader", loader, "No loader measurement finished (see Parts)."):
        return
    train = _by(rows, "train_arl")
    need = {"frames": _best(train, objective="bc", precision="bf16-mixed"),
            "pairs": _best(train, objective="inverse", precision="bf16-mixed")}
    first = loader[0]
    lines += [f"The training loader as arl-train builds it (persistent workers, pinned memory: "
              f"{first['pin_memory']}), batch {first['batch_size']}, {first['cameras']} cameras, on "
              f"{first['cpus']} CPUs; median of {first['repeats']} windows. It feeds the GPU when it delivers at "
              "least the bare step's images/s of the fastest bf16 case (BC for frames, inverse for pairs).", "",
              "| batches of | decode | workers | images/s | the GPU trains (bare) | feeds it |",
              "|---|---|---|---|---|---|"]
    for r in loader:
        target = need.get(r["mode"])
        bare = target["bare_images_per_s"] if target else None
        feeds = "–" if bare is None else (
            "yes" if r["images_per_s"] >= bare else f"no ({r['images_per_s'] / bare:.0%})")
        lines.append(f"| {r['mode']} | {r['decode']} | {r['workers']} | {_n(r['images_per_s'])} | {_n(bare)} "
                     f"| {feeds} |")
    failed = (_failures(rows, "loader_workers", lambda r: f"{r['mode']} decode={r['decode']} {r['workers']} workers")
              + _failures(rows, "loader_device_decode", lambda r: f"decoding alone on {r['device']}"))
    lines += ["", *failed] if failed else []
    for r in _by(rows, "loader_device_decode"):
        lines += ["", f"Decoding alone on {r['device']} (`data.decode=device`, batches of {r['batch_size']}): "
                      f"{_n(r['images_per_s'])} images/s; pixels against the workers' decoder: "
                      f"{r['identical_fraction']:.1%} identical, mean |difference| {r['mean_abs_diff']:.3f}, "
                      f"max {r['max_abs_diff']}."]
    lines.append("")


def _pipeline(rows, lines):
    stages = _all(rows, "pipeline")
    if not _section(lines, "Paper-scale smoke pipeline", stages, "The pipeline did not run (see Parts)."):
        return
    lines += [f"`arl bench pipeline --scale {stages[0]['scale']}`: the scale's encoder, trainer, batch, cameras and "
              "loader workers on small `paper_*`-configured sets (a smoke run: its numbers say the path works, "
              "not how well a few hundred steps learn).", "", "| stage | step | seconds | result |",
              "|---|---|---|---|"]
    for r in stages:
        if not r["ok"]:
            result = f"FAILED: {r['error']}"
        elif r["stage"] == "collect":
            rate = "kept from an earlier run" if r.get("resumed") else f"{_n(r['frames_per_s'])} frames/s"
            result = f"{r['frames']:,} frames, {r['episodes']} episodes, {r['shards']} shards ({rate})"
        elif r["stage"] == "train":
            result = (f"{r['steps']} steps of {r['batch_size']} ({r['encoder']}, trainer={r['trainer']}): "
                      f"{_n(r['images_per_s_with_start'])} images/s with the start")
        elif r["stage"] == "probe" and "metrics" in r:
            result = ", ".join(f"{k} {_n(v, 2)}" for k, v in r["metrics"].items())
        elif r["stage"] == "drive":
            result = (f"{r['episodes']} episodes: success {_n(r['success_rate'])} %, route completion "
                      f"{_n(r['route_completion'])} %")
        else:
            result = "ok"
        lines.append(f"| {r['stage']} | {r['step']} | {_n(r.get('seconds'), 1)} | {result} |")
    lines.append("")


def verdict(rows) -> list[str]:
    """The issue's questions, answered from the rows (one line each)."""
    out = []
    train = _by(rows, "train_arl")
    bc = _best(train, objective="bc", precision="bf16-mixed")
    if bc is None:
        return ["- No bf16 BC measurement: the goal cannot be judged."]
    minutes = PAPER_STEPS * PAPER_BATCH / bc["images_per_s"] / 60
    goal = "met" if bc["images_per_s"] >= GOAL_IMAGES_PER_S else "NOT met"
    out.append(f"- {bc['encoder']} BC in bf16: {_n(bc['images_per_s'])} images/s through arl-train "
               f"(compile={bc['compile']}, decode={bc['decode']}); goal {GOAL_IMAGES_PER_S:,}: {goal}. "
               f"The paper's {PAPER_STEPS:,} x "
               f"{PAPER_BATCH} iterations would take {minutes:.0f} min.")
    within = "yes" if bc["framework_overhead"] <= GOAL_OVERHEAD else "NO"
    out.append(f"- arl-train against the bare step (the same case): {_pct(bc['framework_overhead'])}; "
               f"within 5 %: {within}.")
    step_s = bc["images_per_step"] / bc["images_per_s"]
    if bc.get("checkpoint_s") is not None:
        out.append(f"- A checkpoint every {CHECKPOINT_EVERY} steps (the default) adds "
                   f"{bc['checkpoint_s'] / (CHECKPOINT_EVERY * step_s):.1%} ({bc['checkpoint_s']:.2f} s each).")
    loader = [r for r in _by(rows, "loader_workers") if r["mode"] == "frames"]
    if loader:
        best = max(loader, key=lambda r: r["images_per_s"])
        feeds = best["images_per_s"] >= bc["bare_images_per_s"]
        out.append(f"- The loader's best for frames: {_n(best['images_per_s'])} images/s ({best['workers']} workers, "
                   f"decode={best['decode']}) against {_n(bc['bare_images_per_s'])} the bare bf16 step trains: "
                   f"{'it feeds the GPU' if feeds else 'it does NOT feed the GPU'}.")
    stages = _all(rows, "pipeline")
    if stages:
        failed = [r for r in stages if not r["ok"]]
        done = {r["stage"] for r in stages if r["ok"]}
        ok = not failed and {"collect", "train", "probe", "drive"} <= done
        out.append(f"- Paper-scale smoke pipeline: {'ran end to end' if ok else 'did NOT finish'}"
                   + (f" ({failed[0]['stage']} {failed[0]['step']}: {failed[0]['error']})" if failed else "") + ".")
    return out


def summarize(rows: list[dict]) -> str:
    device = next(iter(_by(rows, "device")), {})
    on_gpu = device.get("device") == "cuda"
    what = device.get("gpu") if on_gpu else "CPU (the check's CPU mode)"
    lines = [f"# arl on {what}: training throughput and a paper-scale smoke run", ""]
    if not on_gpu:
        lines += ["**CPU mode at toy sizes: a test of the check itself, not a GPU result.**", ""]
    lines += ["    tools/gpu_check.sh" + ("" if on_gpu else " --cpu"), "",
              f"{what}" + (f" ({device.get('gpu_memory_gb')} GiB, compute capability {device.get('capability')})"
                           if on_gpu else "") +
              f"; {device.get('cpus', '?')} CPUs ({device.get('cpu', '?')}); torch {device.get('torch', '?')}, "
              f"CUDA {device.get('cuda')}, torchvision {device.get('torchvision', '?')}, lightning "
              f"{device.get('lightning', '?')}.", "", "## Verdict", "",
              *([] if on_gpu else ["(Computed as on a GPU; on a CPU the goals mean nothing.)", ""]), *verdict(rows), ""]
    _training(rows, lines)
    _loader(rows, lines)
    _pipeline(rows, lines)
    parts = _by(rows, "part")
    if parts:
        total = sum(p["seconds"] for p in parts)
        lines += ["## Parts", "", f"Each part of the check ran under its own time limit; {total:.0f} s in all.", "",
                  "| part | status | seconds | limit s |", "|---|---|---|---|"]
        lines += [f"| {p['part']} | {p['status']} | {p['seconds']:.0f} | {p['limit_s']} |" for p in parts]
        lines.append("")
    return "\n".join(lines)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("jsonl", help="the check's JSON lines (RUN/gpu_check.jsonl)")
    args = p.parse_args(argv)
    if not Path(args.jsonl).exists():
        raise SystemExit(f"error: {args.jsonl}: no such file")
    sys.stdout.write(summarize(read_rows(args.jsonl)))


if __name__ == "__main__":
    main()
