"""tools/keep_runs.py: the files a committed experiment folder needs, and nothing heavy."""

from __future__ import annotations

import pytest
from tool_helpers import load_tool


def _experiment(root):
    exp, enc = root / "runs" / "table3_driving_cpu", root / "enc" / "bc" / "seed0"
    files = {
        exp / "config.yaml": "name: table3_driving\n", exp / "summary.json": "{}", exp / "commands.log": "arl-probe\n",
        exp / "drive/bc/encoder_seed0/town01_train/empty/results.json": "{}",
        exp / "drive/bc/encoder_seed0/town01_train/empty/episodes.csv": "route\n",
        exp / "drive/bc/encoder_seed0/town01_train/empty/config.yaml": "town: town01\n",
        exp / "drive/bc/encoder_seed0/town01_train/empty/.hydra/config.yaml": "town: town01\n",
        exp / "drive/bc/encoder_seed0/town01_train/empty/episode_0.gif": "GIF",
        exp / "probe/bc/encoder_seed0/seed0/probe.json": "{}", exp / "probe/bc/encoder_seed0/seed0/metrics.json": "{}",
        exp / "probe/bc/encoder_seed0/seed0/config.yaml": f"encoder_ckpt: {enc / 'encoder.pt'}\n",
        exp / "probe/bc/encoder_seed0/seed0/logs/version_0/metrics.csv": "step\n",
        exp / "probe/bc/encoder_seed0/seed0/affordance_model.pt": "weights",
        exp / "probe/bc/encoder_seed0/seed0/predictions.csv": "frame\n",
        exp / "probe/bc/encoder_seed0/seed0/checkpoints/last.ckpt": "ckpt",
        enc / "config.yaml": "objective: bc\n", enc / "encoder.pt": "weights", enc / "checkpoints/last.ckpt": "ckpt",
        enc / "logs/version_0/metrics.csv": "step,train/loss\n"}
    for path, text in files.items():
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return exp


def test_the_kept_files_are_what_the_pages_read_and_the_configs(tmp_path):
    tool = load_tool("keep_runs")
    exp, dest = _experiment(tmp_path), tmp_path / "docs" / "table3_driving_cpu"
    assert tool.keep(exp, dest) == 12
    kept = sorted(str(p.relative_to(dest)) for p in dest.rglob("*") if p.is_file())
    run, probe = "drive/bc/encoder_seed0/town01_train/empty", "probe/bc/encoder_seed0/seed0"
    assert kept == sorted(["commands.log", "config.yaml", "summary.json",
                           f"{run}/config.yaml", f"{run}/episodes.csv", f"{run}/results.json",
                           f"{probe}/config.yaml", f"{probe}/logs/version_0/metrics.csv", f"{probe}/metrics.json",
                           f"{probe}/probe.json", "pretrain/bc/seed0/config.yaml",
                           "pretrain/bc/seed0/logs/version_0/metrics.csv"])
    assert (dest / "pretrain/bc/seed0/logs/version_0/metrics.csv").read_text() == "step,train/loss\n"


def test_a_folder_with_files_is_refused_unless_replaced_and_a_bad_source_named(tmp_path, capsys):
    tool = load_tool("keep_runs")
    exp, dest = _experiment(tmp_path), tmp_path / "dest"
    (dest / "old").mkdir(parents=True)
    (dest / "old" / "results.json").write_text("{}")
    with pytest.raises(SystemExit, match=f"error: {dest}: holds files already; --replace empties it first"):
        tool.main([str(exp), str(dest)])
    assert (dest / "old" / "results.json").exists()
    tool.main([str(exp), str(dest), "--replace"])
    assert not (dest / "old").exists() and (dest / "summary.json").exists()
    with pytest.raises(SystemExit, match=f"error: {tmp_path}: no config.yaml, not an arl-experiment folder"):
        tool.main([str(tmp_path), str(tmp_path / "d2")])
    (exp / "probe/bc/encoder_seed0/seed0/config.yaml").write_text("encoder_ckpt: nowhere/bc/seed0/encoder.pt\n")
    with pytest.raises(SystemExit, match="its encoder_ckpt's run nowhere/bc/seed0 is not here"):
        tool.main([str(exp), str(tmp_path / "d3")])
