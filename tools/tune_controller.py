"""Tune the affordance controller's gains with ground-truth affordances (the paper's rule).

The paper tuned its PID until Town 1 dense traffic drove without a failure when fed
perfect affordances, so that driving scores measure the affordance predictions and not
the controller. This does the same on ARL-Town: every candidate drives town01 dense
traffic on all 25 of the benchmark's fixed routes, the best by (successes, fewest red
lights) is kept, and the grid with every score goes to
docs/results/controller_tuning.{md,json}. The chosen gains are then copied by hand into
conf/agent/affordances.yaml.

    python tools/tune_controller.py             # the committed grid (150 episodes)
    python tools/tune_controller.py --routes 12  # a quicker look on the first 12 routes
"""

from __future__ import annotations

import json
import time
from pathlib import Path

from arl.api import Condition, OneLineParser, friendly_errors, run_conditions, summarise

BASE = {"name": "affordances", "affordances": "ground_truth", "model_ckpt": None,
        "longitudinal": {"kp": 0.1, "ki": 0.05, "kd": 0.0, "i_limit": 2.0},
        "overspeed_kmh": 2.0, "overspeed_brake": 0.3}
# on psi, the angle to the route point 5 m ahead: "paper" is the original's Kp 1 (its Kd
# 0.02 is nothing at our dt), "pursuit" about pure pursuit's gain (steer 1.9 per rad)
LATERAL = {"paper": {"kp": 1.0, "ki": 0.0, "kd": 0.0, "i_limit": 1.0},
           "pursuit": {"kp": 2.0, "ki": 0.0, "kd": 0.1, "i_limit": 1.0},
           "pursuit+I": {"kp": 2.0, "ki": 0.5, "kd": 0.1, "i_limit": 1.0},
           "stiff": {"kp": 3.0, "ki": 0.0, "kd": 0.1, "i_limit": 1.0}}
# (lateral, target km/h, turn km/h): the paper's 20 km/h, and 18 km/h, at which a car
# seeing a red light 10 m from its pole can still stop before the line
GRID = [("paper", 18.0, None), ("pursuit", 18.0, None), ("pursuit+I", 18.0, None), ("stiff", 18.0, None),
        ("pursuit", 20.0, None), ("pursuit", 18.0, 12.0)]


def candidate(lateral: str, target: float, turn: float | None) -> dict:
    return {**BASE, "lateral": LATERAL[lateral], "target_speed_kmh": target, "turn_speed_kmh": turn}


def main() -> None:
    ap = OneLineParser(description=__doc__.splitlines()[0])
    ap.add_argument("--routes", type=int, default=25)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="docs/results/controller_tuning")
    args = ap.parse_args()
    routes = list(range(args.routes))
    conditions = [Condition(agent=candidate(*g), town="town01", traffic="dense", weather="clear_noon", routes=routes)
                  for g in GRID]
    t0 = time.perf_counter()
    episodes = run_conditions(conditions, args.workers, progress=True)
    rows = []
    for g, eps in zip(GRID, episodes):
        res = summarise(eps, {})
        rows.append({"lateral": g[0], **LATERAL[g[0]], "target_speed_kmh": g[1], "turn_speed_kmh": g[2],
                     "success_rate": res["success_rate"], "red_light_rate": res["red_light_rate"],
                     "failures": {k: v for k, v in res["outcomes"].items() if k != "success" and v},
                     "route_completion": res["route_completion"]})
    best = max(range(len(rows)), key=lambda i: (rows[i]["success_rate"], -rows[i]["red_light_rate"]))
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    doc = {"command": "python tools/tune_controller.py" + (f" --routes {args.routes}" if args.routes != 25 else ""),
           "condition": {"town": "town01", "traffic": "dense", "routes": args.routes, "seed": 0},
           "base": BASE, "grid": rows, "chosen": {**candidate(*GRID[best]), "index": best},
           "seconds": round(time.perf_counter() - t0, 1)}
    out.with_suffix(".json").write_text(json.dumps(doc, indent=1) + "\n")
    lines = ["# Controller tuning (ground-truth affordances, town01 dense)", "",
             f"Command: `{doc['command']}` ({doc['seconds']:.0f} s). Longitudinal PID (km/h): "
             f"{BASE['longitudinal']}. Lateral PID on psi (rad), the angle to the route point 5 m ahead "
             "(I held while the car stands).", "",
             "| lateral | Kp | Ki | Kd | target km/h | turn km/h | success % | T.L. % | failures | completion % |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for i, r in enumerate(rows):
        mark = " **(chosen)**" if i == best else ""
        fails = ", ".join(f"{k} {v}" for k, v in r["failures"].items()) or "none"
        lines.append(f"| {r['lateral']}{mark} | {r['kp']} | {r['ki']} | {r['kd']} | {r['target_speed_kmh']:g} | "
                     f"{r['turn_speed_kmh'] or '-'} | {r['success_rate']:.0f} | {r['red_light_rate']:.1f} | "
                     f"{fails} | {r['route_completion']:.1f} |")
    out.with_suffix(".md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    with friendly_errors():
        main()
