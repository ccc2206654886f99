"""Why a learned affordance driver fails: what it predicted, against the truth, on the
frames it drove itself.

A probe's F1 is measured on the expert's frames; a driver meets its own (stopped at a
spawn point, rolling up to a stop line), so its failures are explained by the on-policy
errors: a car that never leaves its spawn point is held by a hazard or red light it
predicts and the truth does not hold (a false stop), and a red light crossed is one it
did not predict in the seconds before the line. A model that reads the speed may learn
that a standing car stands for a reason (the expert stops only for hazards and lights),
so each standing frame is also predicted as if the car were moving. ``--look
town01:road`` drives the towns with part of their palette (a ground material by name,
``buildings``, or ``all``) taken from another town's, the layout, lights and routes
unchanged: which part of a new town's look holds the car. Writes OUT.{md,json}:

    python tools/drive_diagnosis.py --models runs/experiments/table3_driving_cpu/probe/{bc,inverse}/seed0 \
        --conditions town01/train town02/new --routes 17 --max-route-m 300 --max-steps 200 \
        --out docs/results/drive_diagnosis_cpu
"""

from __future__ import annotations

import json
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from arl.api import BINARY_AFFORDANCES as BINARY, STANDING_MPS, OneLineParser, friendly_errors

MOVING_MS = 5.0    # the speed told to the model on a standing frame, to ask whether the image alone stops it
BEFORE_S = 2.0     # a red light crossed: was it predicted in these seconds before the line?


def town_with_look(town: str, look: str | None):
    """The town's spec; with ``look`` ('DONOR:PART,PART'), part of its palette from the
    donor town's (a one-line ConfigError naming a bad town or part)."""
    from arl.api import ConfigError, borrowed, palette_for, resolve_town

    spec = resolve_town(town)
    if look is None:
        return spec
    donor, _, parts = look.partition(":")
    if not parts:
        raise ConfigError(f"--look: '{look}' is not DONOR:PART[,PART] (e.g. town01:road)")
    return replace(spec, style=borrowed(palette_for(spec.style), palette_for(resolve_town(donor).style),
                                        parts.split(",")))


def diagnose(model: str, town: str, traffic: str, weather: str, routes: int, max_route_m: float | None,
             max_steps: int | None, look: str | None = None) -> list[dict]:
    """Per route: the outcome, the frames it stood still and what held it there, and for
    each red light crossed whether the model saw it."""
    # the driving stack (torch, the agent) loads only to drive, so that --help is quick
    from arl.api import CENTRAL, Condition, build_agent, controller_config, make_env, route_spec, run_episode

    env = make_env(town_with_look(town, look), traffic, ["central"], max_steps)
    before = int(round(BEFORE_S / env.unwrapped.world.dt))
    agent = build_agent({**controller_config(), "affordances": "model", "model_ckpt": model})
    cond = Condition(agent={}, town=town, traffic=traffic, weather=weather, routes=list(range(routes)),
                     weathers_per_route="one")
    rows = []
    for route, repetition, w, seed in cond.episodes():
        frames: list[dict] = []

        def on_frame(obs, info, action):
            speed = float(np.asarray(obs["speed"]).reshape(-1)[0])
            frame = {"speed": speed, "pred": {k: bool(agent.last_affordances[k] > 0.5) for k in BINARY},  # noqa: B023
                     "true": {k: bool(info["affordances"][k]) for k in BINARY},
                     "crossed": int(info["infractions"]["red_lights_crossed"])}
            if speed < STANDING_MPS:  # the same image, the model told the car is moving
                moving = agent.model.predict(obs[CENTRAL][None], np.array([MOVING_MS], np.float32),  # noqa: B023
                                             np.array([obs["command"]]))
                frame["pred_moving"] = {k: bool(moving[k][0] > 0.5) for k in BINARY}
            frames.append(frame)  # noqa: B023

        ep = run_episode(env, agent, town, traffic, route, route_spec(town, route, max_route_m), w, seed,
                         repetition, on_frame)
        stopped = [f for f in frames if f["speed"] < STANDING_MPS]
        false_stop = {k: sum(f["pred"][k] and not f["true"][k] for f in stopped) for k in BINARY}
        false_stop_moving = {k: sum(f["pred_moving"][k] and not f["true"][k] for f in stopped) for k in BINARY}
        seen = missed = 0
        for i in range(1, len(frames)):
            if frames[i]["crossed"] > frames[i - 1]["crossed"]:
                window = frames[max(0, i - before):i]
                if any(f["pred"]["red_light"] for f in window):
                    seen += 1
                else:
                    missed += 1
        on_policy = {}
        for k in BINARY:
            tp = sum(f["pred"][k] and f["true"][k] for f in frames)
            fp = sum(f["pred"][k] and not f["true"][k] for f in frames)
            fn = sum(not f["pred"][k] and f["true"][k] for f in frames)
            on_policy[k] = {"tp": tp, "fp": fp, "fn": fn}
        rows.append({"model": model, "town": town if look is None else f"{town} ({look})", "route": route,
                     "weather": w, "outcome": ep.outcome,
                     "completion": ep.completion, "frames": len(frames), "stopped_frames": len(stopped),
                     "false_stop_frames": false_stop, "false_stop_frames_if_moving": false_stop_moving,
                     "red_crossed_seen": seen, "red_crossed_missed": missed,
                     "on_policy": on_policy})
    return rows


def label(model: str) -> str:
    """A probe run's row name: its folder, or the folder above a seedN one."""
    path = Path(model)
    return path.parent.name if path.name.startswith("seed") else path.name


def rates(counts: list[tuple[dict, int]]) -> str:
    """'false-positive % of the negative frames / recall % of the positive ones' over
    (on_policy counts, frames) pairs; '–' where no frame is positive."""
    tp, fp, fn = (sum(c[s] for c, _ in counts) for s in ("tp", "fp", "fn"))
    negatives = sum(n for _, n in counts) - tp - fn
    recall = f"{100 * tp / (tp + fn):.1f}" if tp + fn else "–"
    return f"{100 * fp / max(1, negatives):.1f} / {recall}"


def to_markdown(rows: list[dict], cmd: str, seconds: float, condition: str) -> str:
    lines = [f"# Why the learned drivers fail ({condition})", "", f"Command: `{cmd}` ({seconds:.0f} s).", "",
             f"Per route: frames standing still (speed < {STANDING_MPS} m/s) and, of those, the frames where the",
             "model predicted a hazard or red light that the truth did not hold (a false stop); red lights",
             f"crossed, and whether the model predicted the light in the {BEFORE_S:g} s before the line",
             "(an episode cut by --max-steps ends as a timeout).",
             f"'Told {MOVING_MS:g} m/s': the false stops left when the model is given the same standing",
             "frame with that speed (its input besides the image and the command): where they vanish,",
             "the speed, not the picture, held the car.", "",
             "| model | town | route | weather | outcome | completion % | frames | standing "
             f"| false stop: ped / veh / red | the same, told {MOVING_MS:g} m/s | red crossed: seen / missed |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        fs, fm = r["false_stop_frames"], r["false_stop_frames_if_moving"]
        lines.append(f"| {label(r['model'])} | {r['town']} | {r['route']} | {r['weather']} | {r['outcome']} | "
                     f"{r['completion']:.0f} | {r['frames']} | "
                     f"{r['stopped_frames']} | {fs['pedestrian_hazard']} / {fs['vehicle_hazard']} / "
                     f"{fs['red_light']} | {fm['pedestrian_hazard']} / {fm['vehicle_hazard']} / {fm['red_light']} | "
                     f"{r['red_crossed_seen']} / {r['red_crossed_missed']} |")
    lines += ["", "On the frames each model drove, per affordance: false positives (% of the frames where the",
              "truth is negative) / recall (% of the positive frames; – where none was):", "",
              "| model | town | " + " | ".join(BINARY) + " |", "|---|---|" + "---|" * len(BINARY)]
    for model, town in dict.fromkeys((r["model"], r["town"]) for r in rows):
        mine = [r for r in rows if (r["model"], r["town"]) == (model, town)]
        cells = [rates([(r["on_policy"][k], r["frames"]) for r in mine]) for k in BINARY]
        lines.append(f"| {label(model)} | {town} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = OneLineParser(description=__doc__.splitlines()[0])
    ap.add_argument("--models", nargs="+", required=True, help="arl-probe run folders (fine-tuned)")
    ap.add_argument("--conditions", nargs="+", default=["town01/train"], help="TOWN/WEATHER-SET each")
    ap.add_argument("--traffic", default="empty")
    ap.add_argument("--routes", type=int, default=25, help="the first N routes, weathers cycled as the benchmark's")
    ap.add_argument("--max-route-m", type=float, default=None)
    ap.add_argument("--max-steps", type=int, default=None, help="cut each episode (a standing car costs the most)")
    ap.add_argument("--look", default=None, help="DONOR:PART[,PART]: paint PARTs (ground materials, buildings, all) "
                                                 "of each town with the DONOR town's colours")
    ap.add_argument("--out", default="docs/results/drive_diagnosis")
    args = ap.parse_args()
    t0 = time.perf_counter()
    conditions = [c.split("/") for c in args.conditions]
    bad = [c for c, parts in zip(args.conditions, conditions) if len(parts) != 2]
    if bad:
        ap.error(f"--conditions: '{bad[0]}' is not TOWN/WEATHER-SET (e.g. town02/new)")
    from arl.api import ConfigError, PluginError

    try:  # a bad --look is one line before anything drives
        for town, _ in conditions:
            town_with_look(town, args.look)
    except (ConfigError, PluginError) as e:
        ap.error(str(e))
    rows = [r for m in args.models for town, weather in conditions
            for r in diagnose(m, town, args.traffic, weather, args.routes, args.max_route_m, args.max_steps,
                              args.look)]
    seconds = time.perf_counter() - t0
    cmd = "python tools/drive_diagnosis.py " + " ".join(
        f"--{k.replace('_', '-')} {' '.join(v) if isinstance(v, list) else v}" for k, v in vars(args).items()
        if v is not None and v != ap.get_default(k))
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".json").write_text(json.dumps({"command": cmd, "seconds": round(seconds, 1), "rows": rows},
                                                   indent=1) + "\n")
    text = to_markdown(rows, cmd, seconds, f"{', '.join(args.conditions)}, {args.traffic} traffic")
    out.with_suffix(".md").write_text(text)
    print(text)


if __name__ == "__main__":
    with friendly_errors():
        main()
