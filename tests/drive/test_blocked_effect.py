"""tools/blocked_effect.py: what a blocked_s threshold ends, and frames with and without it."""

from __future__ import annotations

import csv

import pytest
from tool_helpers import load_tool

from arl.drive.episode import Episode

FIELDS = list(Episode.__dataclass_fields__)


def _write(folder, rows):
    folder.mkdir(parents=True)
    with open(folder / "episodes.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=FIELDS)
        w.writeheader()
        for route, outcome, steps, wait in rows:
            w.writerow({**dict.fromkeys(FIELDS, 0), "route": route, "weather": "clear_noon", "outcome": outcome,
                        "steps": steps, "stood_clear_s": wait, "completion": 100.0 * (outcome == "success")})


def test_waits_count_the_episodes_and_successes_each_threshold_ends(tmp_path):
    tool = load_tool("blocked_effect")
    _write(tmp_path / "off", [(0, "success", 900, 12.0), (1, "success", 800, 0.2), (2, "timeout", 4800, 200.0)])
    head, rule, row = tool.waits_table([str(tmp_path / "off")], [10.0, 30.0])
    assert "ends at 10 s (successes) | ends at 30 s (successes)" in head
    assert row.endswith("| 3 | 2 | 12.00 s | 200.00 s | 2 (1) | 1 (0) |")


def test_pairs_give_the_frames_ratio_and_the_changed_outcomes(tmp_path):
    tool = load_tool("blocked_effect")
    _write(tmp_path / "ref", [(0, "success", 900, 0.2), (1, "timeout", 4800, 200.0), (2, "collision_vehicle", 3000, 6)])
    _write(tmp_path / "new", [(0, "success", 900, 0.2), (1, "blocked", 700, 30.0), (2, "blocked", 800, 30.0)])
    (row,) = tool.pairs_table([f"{tmp_path / 'ref'}={tmp_path / 'new'}"])[2:]
    assert "| 3 | 8,700 | 2,400 | 0.276 | 33 / 33 | 33.3 / 33.3 |" in row
    assert row.endswith("| 1 collision_vehicle -> blocked, 1 timeout -> blocked |")


def test_bad_folders_are_one_line_errors(tmp_path):
    tool = load_tool("blocked_effect")
    with pytest.raises(SystemExit, match="nowhere/episodes.csv: no such file"):
        tool.waits_table([str(tmp_path / "nowhere")], [10.0])
    _write(tmp_path / "a", [(0, "success", 900, 0.2)])
    _write(tmp_path / "b", [(1, "success", 900, 0.2)])
    with pytest.raises(SystemExit, match="b: its episodes are not those of .*a"):
        tool.pairs_table([f"{tmp_path / 'a'}={tmp_path / 'b'}"])
    with pytest.raises(SystemExit, match="is not REF=BLOCKED"):
        tool.pairs_table([str(tmp_path / "a")])
    old = tmp_path / "old"
    old.mkdir()
    (old / "episodes.csv").write_text("route,outcome\n0,success\n")
    with pytest.raises(SystemExit, match="no stood_clear_s column"):
        tool.waits_table([str(old)], [10.0])
