"""How good must a predicted relative angle be to drive? The tuned controller, fed
ground-truth affordances with a constant bias or per-frame noise added to psi.

This isolates psi: hazards stay true, only psi is perturbed. psi is the angle to the
route point 5 m ahead, so a constant bias makes the car settle beside the centre line
(about 5 m * tan(bias)) rather than drift off it, and zero-mean noise averages out in
the car's own dynamics; the grid finds where either starts to cost routes. Writes
docs/results/psi_sensitivity.{md,json}.

    python tools/psi_sensitivity.py              # town01 empty, the 25 whole routes
    python tools/psi_sensitivity.py --routes 5 --max-route-m 300

``--models RUN...`` measures the other side instead: the psi error of arl-probe runs on
the frames they see while they drive (the first 3 s, before the car has left its lane,
and the whole episode), written to docs/results/psi_sensitivity_models.{md,json}:

    python tools/psi_sensitivity.py --models runs/experiments/table3_driving_mini/probe/{none,inverse,bc}/seed0 \
        --routes 3 --max-route-m 300
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np

from arl.api import (OneLineParser, build_agent, controller_config, episode_seed, friendly_errors, make_env, registry,
                     route_spec, run_episode, summarise)

AffordanceAgent = registry("agents").get("affordances")

# (bias in degrees, noise std in degrees per frame); a bias > 0 says the route lies further right
GRID = [(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (5.0, 0.0), (-5.0, 0.0), (10.0, 0.0), (-10.0, 0.0), (20.0, 0.0),
        (-20.0, 0.0), (0.0, 1.0), (0.0, 3.0), (0.0, 5.0), (0.0, 10.0), (5.0, 3.0)]


class PerturbedPsiAgent(AffordanceAgent):
    """The ground-truth affordance driver with psi + bias + N(0, noise^2), in degrees."""

    def __init__(self, bias_deg: float = 0.0, noise_deg: float = 0.0, seed: int = 0, **agent):
        super().__init__(**{**agent, "affordances": "ground_truth", "model_ckpt": None})
        self.bias, self.noise = math.radians(bias_deg), math.radians(noise_deg)
        self.seed, self.episode = seed, 0
        self.rng = np.random.default_rng(seed)

    def reset(self) -> None:
        super().reset()
        self.rng = np.random.default_rng([self.seed, self.episode])  # the same noise whatever the order
        self.episode += 1

    def affordances(self, obs: dict, info: dict) -> dict:
        a = dict(info["affordances"])
        a["relative_angle"] += self.bias + self.noise * self.rng.standard_normal()
        return a


def model_errors(models: list[str], town: str, traffic: str, routes: int, max_route_m: float | None,
                 seconds: float = 3.0) -> list[dict]:
    """Per run and route: predicted minus true psi (degrees) while the model drives."""
    base = controller_config()
    env = make_env(town, traffic, ["central"], None)
    first_frames = int(round(seconds / env.unwrapped.world.dt))
    rows = []
    for model in models:
        agent = build_agent({**base, "affordances": "model", "model_ckpt": model})
        for route in range(routes):
            err: list[float] = []

            def on_frame(obs, info, action):
                err.append(agent.last_affordances["relative_angle"]  # noqa: B023  (called within this iteration)
                           - info["affordances"]["relative_angle"])

            ep = run_episode(env, agent, town, traffic, route, route_spec(town, route, max_route_m), "clear_noon",
                             seed=episode_seed(0, route, 0), repetition=0, on_frame=on_frame)
            e = np.degrees(np.asarray(err))
            first = e[:first_frames]
            rows.append({"model": model, "route": route, "outcome": ep.outcome, "completion": ep.completion,
                         "frames": len(e), "first_s_mean_deg": round(float(first.mean()), 2),
                         "mean_deg": round(float(e.mean()), 2), "mae_deg": round(float(np.abs(e).mean()), 2)})
    return rows


def write_model_errors(args) -> None:
    t0 = time.perf_counter()
    rows = model_errors(args.models, args.town, args.traffic, args.routes, args.max_route_m)
    cmd = f"python tools/psi_sensitivity.py --models {' '.join(args.models)} --routes {args.routes}" + (
        f" --max-route-m {args.max_route_m:g}" if args.max_route_m else "")
    out = Path(f"{args.out}_models")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".json").write_text(json.dumps({"command": cmd, "rows": rows,
                                                    "seconds": round(time.perf_counter() - t0, 1)}, indent=1) + "\n")
    lines = [f"# Predicted minus true psi while the model drives ({args.town}, {args.traffic})", "",
             f"Command: `{cmd}`.", "",
             "| model | route | outcome | completion % | frames | mean ° (first 3 s) | mean ° | MAE ° |",
             "|---|---|---|---|---|---|---|---|"]
    lines += [f"| {r['model']} | {r['route']} | {r['outcome']} | {r['completion']:.0f} | {r['frames']} | "
              f"{r['first_s_mean_deg']:+.2f} | {r['mean_deg']:+.2f} | {r['mae_deg']:.2f} |" for r in rows]
    out.with_suffix(".md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def perturbed_driving(town: str, traffic: str, routes: int, max_route_m: float | None) -> list[dict]:
    """Per perturbation of GRID: the benchmark's summary and the car's lane offset (m, > 0
    right of the centre line; the mean over moving frames, and the largest)."""
    from tqdm import tqdm

    agent_cfg = {k: v for k, v in controller_config().items() if k != "name"}
    env = make_env(town, traffic, [], None)
    rows = []
    for bias, noise in tqdm(GRID, desc="perturbations"):
        agent = PerturbedPsiAgent(bias, noise, **agent_cfg)
        offsets: list[float] = []

        def on_frame(obs, info, action):
            labels = info["labels"]
            if labels["lane_offset"] is not None and labels["speed"] > 1.0:
                offsets.append(labels["lane_offset"])  # noqa: B023  (called within this iteration)

        eps = [run_episode(env, agent, town, traffic, r, route_spec(town, r, max_route_m), "clear_noon",
                           seed=episode_seed(0, r, 0), repetition=0, on_frame=on_frame) for r in range(routes)]
        res = summarise(eps, {})
        off = np.asarray(offsets)
        rows.append({"bias_deg": bias, "noise_deg": noise, "success_rate": res["success_rate"],
                     "route_completion": res["route_completion"],
                     "mean_offset_m": round(float(off.mean()), 3), "max_offset_m": round(float(np.abs(off).max()), 3),
                     "failures": {k: v for k, v in res["outcomes"].items() if k != "success" and v}})
    return rows


def main() -> None:
    ap = OneLineParser(description=__doc__.splitlines()[0])
    ap.add_argument("--town", default="town01")
    ap.add_argument("--traffic", default="empty")
    ap.add_argument("--routes", type=int, default=25)
    ap.add_argument("--max-route-m", type=float, default=None)
    ap.add_argument("--models", nargs="+", help="arl-probe run folders: measure their psi error while driving")
    ap.add_argument("--out", default="docs/results/psi_sensitivity")
    args = ap.parse_args()
    if args.models:
        return write_model_errors(args)
    t0 = time.perf_counter()
    rows = perturbed_driving(args.town, args.traffic, args.routes, args.max_route_m)
    cmd = "python tools/psi_sensitivity.py" + "".join(
        f" --{k.replace('_', '-')} {v}" for k, v in vars(args).items()
        if k not in ("out", "models") and v != ap.get_default(k))
    doc = {"command": cmd, "condition": {k: v for k, v in vars(args).items() if k not in ("out", "models")},
           "agent": controller_config(), "grid": rows, "seconds": round(time.perf_counter() - t0, 1)}
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".json").write_text(json.dumps(doc, indent=1) + "\n")
    lines = [f"# Driving from a perturbed relative angle ({args.town}, {args.traffic}, ground-truth hazards)", "",
             f"Command: `{cmd}` ({doc['seconds']:.0f} s). psi is the angle to the route point 5 m ahead; "
             "a bias > 0 tells the car that the route lies further right. Lane offset: metres right of the "
             "centre line, over the frames the car moves.", "",
             "| bias ° | noise ° (per frame) | success % | completion % | mean lane offset m | max lane offset m "
             "| failures |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        fails = ", ".join(f"{k} {v}" for k, v in r["failures"].items()) or "none"
        lines.append(f"| {r['bias_deg']:g} | {r['noise_deg']:g} | {r['success_rate']:.0f} | "
                     f"{r['route_completion']:.1f} | {r['mean_offset_m']:+.2f} | {r['max_offset_m']:.2f} | {fails} |")
    out.with_suffix(".md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    with friendly_errors():
        main()
