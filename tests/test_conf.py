"""The experiment override files of conf/experiment/: each composes with a stage config
and passes that stage's key checks (a typo in one is an error, as on the command line)."""

from pathlib import Path

import pytest
from arl.config import ConfigError, check_keys, conf_dir

from cli_helpers import run_cli
from arl.testing.stages import compose_stage

OVERRIDE_FILES = sorted(p.stem for p in (Path(conf_dir()) / "experiment").glob("*.yaml"))


def _checked(stage: str, cfg) -> None:
    """The key checks the stage's run() starts with."""
    if stage == "train":
        from arl.train.run import check_config

        check_config(cfg)
    else:
        from arl.probe.run import DATA_KEYS, TOP_LEVEL

        check_keys(cfg, TOP_LEVEL, "")
        check_keys(cfg.data, DATA_KEYS, "data.")


@pytest.mark.parametrize("name", OVERRIDE_FILES)
def test_every_override_file_composes_with_a_stage(name):
    """An override file is written for one stage: the others may lack its groups or keys."""
    fits = []
    for stage in ("train", "probe"):
        try:
            _checked(stage, compose_stage(stage, f"experiment={name}"))
        except Exception:  # noqa: BLE001  a group or key this stage lacks
            continue
        fits.append(stage)
    assert fits, f"conf/experiment/{name}.yaml fits no stage"


def test_paper_bc_sets_the_papers_pretraining():
    cfg = compose_stage("train", "experiment=paper_bc", "data.train=DATA")
    assert cfg.objective.name == "bc" and cfg.encoder.name == "resnet34" and cfg.trainer.accelerator == "gpu"
    assert cfg.data.batch_size == 120 and cfg.trainer.max_steps == 100000
    assert list(cfg.objective.lr_milestones) == [75000] and list(cfg.data.cameras) == ["central", "left", "right"]
    assert cfg.data.train == "DATA"  # the command line still wins


def test_paper_finetune_sets_the_papers_finetuning():
    cfg = compose_stage("probe", "experiment=paper_finetune")
    assert cfg.mode == "finetune" and cfg.steps == 100000 and cfg.batch_size == 120
    assert cfg.trainer.accelerator == "gpu"


def test_a_recipe_is_not_an_override_file():
    """Recipes (conf/recipe/) are arl-experiment's; a stage never composes one."""
    with pytest.raises(Exception, match="experiment/quickstart"):
        compose_stage("train", "experiment=quickstart")


def test_a_typo_in_an_override_file_is_an_error(tmp_path):
    conf = tmp_path / "experiment"
    conf.mkdir()
    (conf / "typo.yaml").write_text("# @package _global_\ndata:\n  bach_size: 3\n")
    cfg = compose_stage("train", f"hydra.searchpath=[file://{tmp_path}]", "experiment=typo")
    with pytest.raises(ConfigError, match="data.bach_size: unknown key"):
        _checked("train", cfg)


@pytest.mark.cli
def test_arl_train_composes_an_override_file():
    proc = run_cli("arl-train", "experiment=paper_bc", "data.train=DATA", "--cfg", "job")
    assert "name: resnet34" in proc.stdout and "batch_size: 120" in proc.stdout and "max_steps: 100000" in proc.stdout


@pytest.mark.cli
def test_an_unknown_override_file_is_named_with_the_existing_ones():
    proc = run_cli("arl-train", "experiment=paper_bcc", "data.train=DATA", check=False)
    assert proc.returncode != 0
    assert "Could not find 'experiment/paper_bcc'" in proc.stderr
    assert all(name in proc.stderr for name in OVERRIDE_FILES)
