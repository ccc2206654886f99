"""results.json and episodes.csv of a driving run (the contract's two files)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

from arl.drive.episode import OUTCOMES, Episode

KINDS = ("vehicle", "pedestrian", "static")


def _rates(episodes: list[Episode]) -> tuple[float, float, float]:
    """Success, red lights crossed (of those passed) and mean route completion, in %."""
    n = max(1, len(episodes))
    passed = sum(e.lights_passed for e in episodes)
    crossed = sum(e.red_lights_crossed for e in episodes)
    return (100.0 * sum(e.outcome == "success" for e in episodes) / n, 100.0 * crossed / max(1, passed),
            sum(e.completion for e in episodes) / n)


def summarise(episodes: list[Episode], meta: dict) -> dict:
    """Rates in %; ``per_repetition`` holds what the tables' mean and std are taken over."""
    success, red, completion = _rates(episodes)
    reps = sorted({e.repetition for e in episodes})
    per_rep = [_rates([e for e in episodes if e.repetition == k]) for k in reps]
    return {
        **meta,
        "episodes": len(episodes),
        "success_rate": round(success, 2),
        "red_light_rate": round(red, 2),
        "red_lights_crossed": sum(e.red_lights_crossed for e in episodes),
        "lights_passed": sum(e.lights_passed for e in episodes),
        "collisions": {k: sum(getattr(e, f"collisions_{k}") for e in episodes) for k in KINDS},
        "timeouts": sum(e.outcome == "timeout" for e in episodes),
        "off_route": sum(e.outcome == "off_route" for e in episodes),
        "outcomes": {o: sum(e.outcome == o for e in episodes) for o in OUTCOMES},
        "route_completion": round(completion, 2),
        "per_repetition": {key: [round(rates[i], 2) for rates in per_rep]
                           for i, key in enumerate(("success_rate", "red_light_rate", "route_completion"))},
        "driven_km": round(sum(e.route_length_m * e.completion / 100 for e in episodes) / 1000, 3),
        "episode_wall_s": round(sum(e.wall_s for e in episodes), 1),
        "episode_cpu_s": round(sum(e.cpu_s for e in episodes), 1),
    }


def write_run(run_dir: Path, episodes: list[Episode], meta: dict) -> dict:
    run_dir.mkdir(parents=True, exist_ok=True)
    result = summarise(episodes, meta)
    (run_dir / "results.json").write_text(json.dumps(result, indent=1) + "\n")
    with open(run_dir / "episodes.csv", "w", newline="") as fh:
        fields = list(Episode.__dataclass_fields__)
        writer = csv.DictWriter(fh, fieldnames=fields)
        writer.writeheader()
        for e in episodes:
            writer.writerow(e.row())
    return result
