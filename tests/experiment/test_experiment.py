"""arl-experiment: every recipe composes at both scales into real stage commands."""

import json
import sys
from pathlib import Path

import pytest
from omegaconf import OmegaConf

from arl.config import ConfigError, conf_dir
from arl.experiment.runner import Runner
from arl.experiment.summary import Summary

from cli_helpers import run_cli

RECIPES = sorted(p.stem for p in (Path(conf_dir()) / "recipe").glob("*.yaml"))


@pytest.mark.cli
@pytest.mark.parametrize("scale", ["mini", "cpu", "paper"])
@pytest.mark.parametrize("recipe", RECIPES)
def test_recipe_composes_its_stages(recipe, scale, tmp_path):
    out = tmp_path / "exp"
    run_cli("arl-experiment", f"recipe={recipe}", f"scale={scale}", "dry_run=true",
            f"out_dir={out}", f"dataset_dir={tmp_path / 'data'}")
    commands = (out / "commands.log").read_text()
    assert f"dataset={scale}_" in commands
    assert "arl-train -m" in commands or "arl-drive -m" in commands
    encoder = "resnet34" if scale == "paper" else OmegaConf.load(Path(conf_dir()) / "scale" / f"{scale}.yaml").encoder
    if "arl-train" in commands:
        assert f"encoder={encoder}" in commands
    if scale != "paper":
        assert "objective=imagenet" not in commands.replace("objective=imagenet,", "")


@pytest.mark.cli
def test_experiments_share_identical_pretraining(tmp_path):
    """Table 1 and its town01 twin pre-train the same encoders: one folder for both."""
    folders = []
    for recipe in ("table1_linear_probe", "supp_town01_probe", "table2_random_vs_expert"):
        out = tmp_path / recipe
        run_cli("arl-experiment", f"recipe={recipe}", "dry_run=true", f"out_dir={out}",
                f"dataset_dir={tmp_path / 'data'}", f"pretrain_dir={tmp_path / 'enc'}")
        line = next(x for x in (out / "commands.log").read_text().splitlines() if x.startswith("arl-train"))
        folders.append(next(a for a in line.split() if a.startswith("out_dir=")))
    assert folders[0] == folders[1] != folders[2]
    assert folders[0].startswith(f"out_dir={tmp_path / 'enc'}/mini_t1_50h_")


@pytest.mark.cli
def test_experiment_keys_are_strict(tmp_path):
    proc = run_cli("arl-experiment", "recipe=quickstart", "dry_run=true", f"out_dir={tmp_path}",
                   "+pretrian=[]", check=False)
    assert proc.returncode == 2 and "pretrian: unknown key" in proc.stderr


@pytest.mark.cli
@pytest.mark.slow
def test_quickstart_runs_end_to_end_and_resumes(tmp_path):
    out, data = tmp_path / "exp", tmp_path / "data"
    common = ["recipe=quickstart", f"out_dir={out}", f"dataset_dir={data}", f"pretrain_dir={tmp_path / 'enc'}",
              "scale.pretrain_steps=20",
              "scale.probe_steps.linear=200", "datasets.expert=t1_test_1h", "scale.cameras=[central]"]
    run_cli("arl-experiment", *common)
    table = (out / "report" / "quickstart_mini.md").read_text()
    assert "| No pre-training |" in table and "| Behaviour Cloning |" in table
    proc = run_cli("arl-experiment", *common)
    logged = proc.stdout + proc.stderr
    assert "[collect" not in logged and "[pretrain" not in logged and "[probe" not in logged  # nothing redone
    assert "[report]" in logged
    summary = json.loads((out / "summary.json").read_text())  # the first invocation's stages are kept
    assert len(summary["invocations"]) == 2 and "pretrain expert" in summary["stage_seconds"]
    assert summary["seconds"] >= summary["stage_seconds"]["pretrain expert"]


def test_summary_keeps_the_stages_of_an_interrupted_invocation(tmp_path):
    """Each finished stage is in summary.json at once: a run that dies later keeps it."""
    cfg = OmegaConf.create({"name": "t", "scale": {"name": "mini"}})
    path = tmp_path / "summary.json"
    for attempt in range(2):
        run = Runner(tmp_path, Summary(path, cfg, tmp_path / "report"))
        run(f"ok {attempt}", [sys.executable, "-c", "pass"])
        with pytest.raises(ConfigError, match=f"stage broken {attempt} failed"):
            run(f"broken {attempt}", [sys.executable, "-c", "raise SystemExit(3)"])
    summary = json.loads(path.read_text())
    assert [i["stages"] for i in summary["invocations"]] == [["ok 0"], ["ok 1"]]
    assert not any(i["finished"] for i in summary["invocations"])
    assert set(summary["stage_seconds"]) == {"ok 0", "ok 1"}
    assert summary["seconds"] == pytest.approx(sum(i["seconds"] for i in summary["invocations"]))


def test_recipe_sections_are_strict():
    """A renamed or mistyped key inside a recipe's rows and sections is named, not read as missing."""
    from omegaconf import open_dict

    from arl.experiment.run import check_recipe
    from stage_helpers import compose_stage

    cfg = compose_stage("reproduce", "recipe=table3_driving")
    check_recipe(cfg)
    with open_dict(cfg):
        cfg.drive.tasks = ["empty"]
    with pytest.raises(ConfigError, match=r"drive.tasks: unknown key; keys: conditions, end_to_end, traffic"):
        check_recipe(cfg)
    with open_dict(cfg):
        del cfg.drive["tasks"]
        cfg.pretrain[1].data = "expert"
    with pytest.raises(ConfigError, match=r"pretrain\[1\].data: unknown key"):
        check_recipe(cfg)
