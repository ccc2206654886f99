"""tools/encoder_sight.py: encoders trained fully supervised on the hazards, image only."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

TOOL = Path(__file__).parents[2] / "tools" / "encoder_sight.py"


def test_each_encoder_gets_its_hazard_f1s(frames_data, tmp_path):
    out = tmp_path / "sight"
    proc = subprocess.run([sys.executable, str(TOOL), "--train", str(frames_data), "--test", str(frames_data),
                           "--encoders", "tiny", "tiny_grid", "--steps", "3", "--batch-size", "8", "--out", str(out)],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    about = json.loads(out.with_suffix(".json").read_text())
    assert about["steps"] == 3 and set(about["encoders"]) == {"tiny", "tiny_grid"}
    assert about["encoders"]["tiny"]["image_features"] == 128 and about["encoders"]["tiny_grid"]["image_features"] == 1024
    for row in about["encoders"].values():
        assert set(row["test"]) == {"pedestrian_hazard", "vehicle_hazard", "red_light"}
        for hazard in row["test"].values():
            assert hazard["f1"] is None or 0 <= hazard["f1"] <= 100
    table = out.with_suffix(".md").read_text()
    assert "| tiny_grid | 1024 |" in table and "Test positives:" in table
