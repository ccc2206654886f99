"""arl-experiment: every recipe composes at both scales into real stage commands."""

import json
import re
from pathlib import Path

import pytest
from omegaconf import OmegaConf

from arl.config import ConfigError, conf_dir
from arl.data.synthetic import make_dataset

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
def test_a_sweep_over_recipes_runs_each_experiment_in_its_own_folder(tmp_path):
    """Hydra's default would put the jobs in numbered folders below the first recipe's
    folder: their logs and summary.json apart from the stages' results."""
    run_cli("arl-experiment", "-m", "recipe=quickstart,table1_linear_probe", "dry_run=true",
            "out_dir=exp/${name}", "dataset_dir=data", f"hydra.sweep.dir={tmp_path / 'sweep'}", cwd=tmp_path)
    for name in ("quickstart", "table1_linear_probe"):
        assert sorted(p.name for p in (tmp_path / "exp" / name).iterdir()) == \
            [".hydra", "commands.log", "config.yaml", "experiment.log"]
        assert f"out_dir=exp/{name}/probe/" in (tmp_path / "exp" / name / "commands.log").read_text()
    assert sorted(p.name for p in (tmp_path / "exp").iterdir()) == ["quickstart", "table1_linear_probe"]
    assert [p.name for p in (tmp_path / "sweep").iterdir()] == ["multirun.yaml"]
    status = run_cli("arl-experiment", "-m", "recipe=quickstart,table1_linear_probe", "status=true",
                     "out_dir=exp/${name}", "dataset_dir=data", cwd=tmp_path).stdout
    assert [line.split(" in ")[-1] for line in status.splitlines() if " scale, in " in line] == \
        ["exp/quickstart", "exp/table1_linear_probe"]
    bad = run_cli("arl-experiment", "-m", "recipe=quickstart,[", "status=true", check=False)
    assert bad.returncode == 2 and bad.stderr.startswith("error: recipe=quickstart,[: mismatched input")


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
              "scale.pretrain_steps=50",  # one logged training loss (every 50 steps) for the loss curves
              "scale.probe_steps.linear=200", "datasets.expert=t1_test_1h", "scale.cameras=[central]"]
    run_cli("arl-experiment", *common)
    table = (out / "report" / "quickstart_mini.md").read_text()
    assert "| No pre-training |" in table and "| Behaviour Cloning |" in table
    logs = sorted(p.name for p in (out / "logs").iterdir())
    assert logs == ["collect_mini_t1_test_1h.log", "collect_mini_t2_test_1h.log", "pretrain_expert.log",
                    "probe_bc.log", "probe_none.log", "report.log", "report_loss.log", "subset_one_percent.log"]
    # the stage's own progress bar, as Lightning draws it ("Epoch 2: 100%|███| 14/14 [00:02<00:00, ...")
    assert re.search(r"Epoch \d+: +\d+%\|.*\| *\d+/\d+ \[", (out / "logs" / "pretrain_expert.log").read_text())
    status = run_cli("arl-experiment", *common, "status=true").stdout
    assert "left: 2 stages" in status and "done: 6 stages" in status  # the reports are made by every invocation
    proc = run_cli("arl-experiment", *common)
    logged = proc.stdout + proc.stderr
    assert "] collect" not in logged and "] pretrain" not in logged and "] probe" not in logged  # nothing redone
    assert "[1/2] report" in logged and "[2/2] report loss" in logged
    summary = json.loads((out / "summary.json").read_text())  # the first invocation's stages are kept
    assert len(summary["invocations"]) == 2 and "pretrain expert" in summary["stage_seconds"]
    assert summary["seconds"] >= summary["stage_seconds"]["pretrain expert"]


def test_recipe_sections_are_strict():
    """A renamed or mistyped key inside a recipe's rows and sections is named, not read as missing."""
    from omegaconf import open_dict

    from arl.experiment.run import check_recipe
    from arl.testing.compose import compose_stage

    cfg = compose_stage("reproduce", "recipe=table3_driving")
    check_recipe(cfg)
    with open_dict(cfg):
        cfg.drive.tasks = ["empty"]
    with pytest.raises(ConfigError, match=r"drive.tasks: unknown key; keys: borrows, conditions, end_to_end, traffic"):
        check_recipe(cfg)
    with open_dict(cfg):
        del cfg.drive["tasks"]
        cfg.pretrain[1].data = "expert"
    with pytest.raises(ConfigError, match=r"pretrain\[1\].data: unknown key"):
        check_recipe(cfg)


def _status(*args: str) -> str:
    return run_cli("arl-experiment", *args, "status=true").stdout


@pytest.mark.cli
def test_status_of_a_dry_run_lists_every_stage_left_and_writes_nothing(tmp_path):
    args = ["recipe=quickstart", f"out_dir={tmp_path / 'exp'}", f"dataset_dir={tmp_path / 'data'}",
            f"pretrain_dir={tmp_path / 'enc'}"]
    first = _status(*args).splitlines()
    assert first[1:3] == ["running: nothing", "done: 0 stages, 0 s"] and first[3].startswith("left: 8 stages, about ")
    assert not (tmp_path / "exp").exists()  # the status of a folder that does not exist creates none
    run_cli("arl-experiment", *args, "dry_run=true")
    before = sorted(p.name for p in (tmp_path / "exp").iterdir())
    lines = _status(*args).splitlines()
    assert sorted(p.name for p in (tmp_path / "exp").iterdir()) == before
    logged = [line.split("] ", 1)[1] for line in (tmp_path / "exp" / "commands.log").read_text().splitlines()
              if line.startswith("# [")]
    assert logged == ["collect mini_t1_20h", "collect mini_t2_test_1h", "subset one_percent", "pretrain expert",
                      "probe none", "probe bc", "report", "report loss"]
    assert lines[3].startswith("left: 8 stages, about ")
    assert [line.split("~")[0].strip() for line in lines[4:]] == logged  # the same stages, each with its estimate
    assert not (tmp_path / "exp" / "logs").exists()  # a dry run runs nothing


@pytest.mark.cli
@pytest.mark.slow  # over 8 s (pytest --durations); .ci/run runs it
def test_a_failing_stage_shows_its_last_lines_and_its_log(tmp_path):
    """The data sets are there (synthetic), so the labelled subset is the first stage and
    pre-training the second; a trainer that does not exist makes arl-train fail at once."""
    data = tmp_path / "data"
    make_dataset(data / "mini_t1_20h", episodes=2, frames_per_episode=30, episodes_per_shard=1)
    make_dataset(data / "mini_t2_test_1h", episodes=1, frames_per_episode=30, episodes_per_shard=1)
    out = tmp_path / "exp"
    args = ["recipe=quickstart", f"out_dir={out}", f"dataset_dir={data}", f"pretrain_dir={tmp_path / 'enc'}",
            "scale.trainer=no_such_trainer"]
    proc = run_cli("arl-experiment", *args, check=False)
    log = out / "logs" / "pretrain_expert.log"
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines()[-1] == (
        f"error: stage pretrain expert failed (2): trainer: 'no_such_trainer' is not one of cpu, ddp, gpu  "
        f"[log: {log}]")
    assert "[2/6] pretrain expert failed (exit code 2); its last lines:" in proc.stdout
    text = log.read_text()
    assert "arl-train -m objective=none,bc seed=0" in text and "trainer: 'no_such_trainer' is not one of" in text
    status = _status(*args)
    assert "stopped before the end" in status and "done: 1 stage" in status
    assert "left: 5 stages" in status and "pretrain expert" in status
    assert not (out / "running.json").exists()


@pytest.mark.cli
def test_control_probes_beside_the_joint_ones(tmp_path):
    """probe.inputs=[joint,image,no_speed]: each encoder is probed each way, the controls'
    runs in their own folders, named after their rows, with the encoder's row label
    (arl-report adds "(image only)", "(no speed)")."""
    out = tmp_path / "exp"
    run_cli("arl-experiment", "recipe=quickstart", "dry_run=true", f"out_dir={out}",
            f"dataset_dir={tmp_path / 'data'}", "probe.inputs=[joint,image,no_speed]")
    probes = [line for line in (out / "commands.log").read_text().splitlines() if line.startswith("arl-probe")]
    bc = [line.split() for line in probes if "label=bc" in line.split()]
    assert sorted(next(a for a in args if a.startswith("inputs=")) for args in bc) == [
        "inputs=image", "inputs=joint", "inputs=no_speed"]
    folders = sorted(next(a for a in args if a.startswith("out_dir=")) for args in bc)
    assert folders == [f"out_dir={out}/probe/{name}" for name in ("bc", "bc_image_only", "bc_no_speed")]


def test_a_row_of_an_outside_package_is_left_out_without_it(tmp_path):
    """A row that says the package its objective comes from is skipped where that package
    is not installed (one log line); a row of an unknown objective without one is an error."""
    from omegaconf import open_dict

    from arl.experiment import stages
    from arl.testing.compose import compose_stage

    cfg = compose_stage("reproduce", "recipe=table1_linear_probe", "scale=cpu", f"out_dir={tmp_path / 'x'}",
                        f"pretrain_dir={tmp_path / 'enc'}")
    assert {row.objective: row.get("package") for row in cfg.pretrain}["aco"] == "arl-peers"
    with open_dict(cfg):
        cfg.pretrain.append({"label": "elsewhere", "objective": "not_installed", "dataset": "expert",
                             "package": "arl-elsewhere"})
    commands = []
    encoders = stages.pretrain(cfg, {"expert": tmp_path / "data"}, lambda name, args: commands.append(args))
    assert "elsewhere" not in encoders and {"bc", "aco", "ego_motion"} <= encoders.keys()  # arl-peers is installed
    assert not any("not_installed" in arg for args in commands for arg in args)
    with open_dict(cfg):
        del cfg.pretrain[-1]["package"]
    with pytest.raises(ConfigError, match=r"pretrain: row 'elsewhere': unknown objective 'not_installed'; "
                                          r"installed: .*bc"):
        stages.pretrain(cfg, {"expert": tmp_path / "data"}, lambda name, args: None)


def test_a_row_of_first_encoder_seeds_runs_from_the_first_seed_only(tmp_path):
    """Table 3's peer rows say ``encoder_seeds: first``: they pre-train, fine-tune and drive
    from seed 0 alone while the rows its claims compare go over every seed."""
    from arl.experiment.run import queue
    from arl.testing.compose import compose_stage

    cfg = compose_stage("reproduce", "recipe=table3_driving", "scale=cpu", f"out_dir={tmp_path / 'x'}",
                        f"pretrain_dir={tmp_path / 'enc'}", f"dataset_dir={tmp_path / 'data'}")
    assert {row.label: row.get("encoder_seeds") for row in cfg.pretrain}["aco"] == "first"
    commands = []
    queue(cfg, lambda name, args: commands.append((name, args)))

    def seeds_of(label: str, tool: str) -> set[str]:
        found = set()
        for _, args in commands:
            if args[0] != tool:
                continue
            if tool == "arl-train":
                objectives = next(a for a in args if a.startswith("objective=")).split("=")[1].split(",")
                if label in objectives:
                    found.add(next(a for a in args if a.startswith("seed=")).split("=")[1])
            elif f"label={label}" in args:
                out = next(a for a in args if a.startswith("out_dir="))
                found.add(next(p for p in out.split("/") if p.startswith("encoder_seed")))
        return found

    seeds = [str(s) for s in cfg.scale.pretrain_seeds]
    assert len(seeds) == 3
    assert seeds_of("bc", "arl-train") == set(seeds) and seeds_of("aco", "arl-train") == {seeds[0]}
    for tool in ("arl-probe", "arl-drive"):
        assert seeds_of("bc", tool) == {f"encoder_seed{s}" for s in seeds}
        assert seeds_of("aco", tool) == seeds_of("ego_motion", tool) == {f"encoder_seed{seeds[0]}"}
