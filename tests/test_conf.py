"""Every config of conf/ (and of the installed arl.conf packages) composes with every
stage that takes its group and passes that stage's checks: a typo or a bad value anywhere
in a config file fails here, as it would on the command line."""

import itertools
from pathlib import Path

import pytest
from arl.config import ConfigError

from cli_helpers import run_cli
from arl.testing.compose import STAGE_CHECKS, check_stage, compose_stage, group_options, stage_config, stage_groups

#: what each stage needs from the command line (its ``???`` keys)
GIVEN = {"probe": ["encoder_ckpt=RUN/encoder.pt", "data.train=LABELLED", "data.test=TEST"], "report": ["runs=RUNS"]}
#: and what a config of a group needs (``???`` keys of its own)
GIVEN_WITH = {("callbacks", "probe"): ["callbacks.probe.data=LABELLED"]}
#: override files (conf/experiment/) are each written for one stage; recipes and scales go together
ONE_STAGE_GROUPS = {"experiment"}
PAIRED_GROUPS = {"reproduce": ("recipe", "scale")}

SINGLE = [(stage, group, option) for stage in STAGE_CHECKS for group in stage_groups(stage)
          if group not in ONE_STAGE_GROUPS and group not in PAIRED_GROUPS.get(stage, ())
          for option in group_options(group)]
PAIRED = [(stage, *options) for stage, groups in PAIRED_GROUPS.items()
          for options in itertools.product(*(group_options(g) for g in groups))]
OVERRIDE_FILES = group_options("experiment")


def checked(stage: str, tmp_path: Path, *overrides: str):
    """The stage's config with ``overrides``, through the checks its run() starts with."""
    return check_stage(stage, stage_config(stage, tmp_path / "run", *GIVEN.get(stage, []), *overrides))


@pytest.mark.parametrize("stage,group,option", SINGLE, ids=[f"{s}-{g}={o}" for s, g, o in SINGLE])
def test_every_config_of_every_group_passes_its_stage(stage, group, option, tmp_path):
    checked(stage, tmp_path, f"{group}={option}", *GIVEN_WITH.get((group, option), []))
    assert not (tmp_path / "run").exists()  # checking writes nothing


@pytest.mark.parametrize("stage,recipe,scale", PAIRED, ids=[f"{s}-{r}-{c}" for s, r, c in PAIRED])
def test_every_recipe_passes_at_every_scale(stage, recipe, scale, tmp_path):
    checked(stage, tmp_path, f"recipe={recipe}", f"scale={scale}")


@pytest.mark.parametrize("name", OVERRIDE_FILES)
def test_every_override_file_passes_a_stage(name, tmp_path):
    """An override file is written for one stage: the others may lack its groups or keys."""
    fits = []
    for stage in (s for s in STAGE_CHECKS if "experiment" in stage_groups(s)):
        try:
            checked(stage, tmp_path, f"experiment={name}")
        except Exception:  # noqa: BLE001  a group or key this stage lacks
            continue
        fits.append(stage)
    assert fits, f"conf/experiment/{name}.yaml passes no stage"


def test_the_typed_config_keeps_the_composed_keys(tmp_path):
    """The schema converts values, never adds keys: the config.yaml a run saves is the composed one."""
    from omegaconf import OmegaConf

    for stage in STAGE_CHECKS:
        cfg = stage_config(stage, tmp_path / "run", *GIVEN.get(stage, []))
        typed = checked(stage, tmp_path)
        if stage != "collect":  # its check returns the CollectSpec
            assert OmegaConf.to_container(typed).keys() == OmegaConf.to_container(cfg).keys()
            assert OmegaConf.to_yaml(typed) == OmegaConf.to_yaml(cfg), stage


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


@pytest.mark.parametrize("text,message", [
    ("data:\n  bach_size: 3\n", "data.bach_size: unknown key; did you mean data.batch_size?"),
    ("data:\n  batch_size: -3\n", "data.batch_size: must be a whole number >= 1, not -3"),
    ("trainer:\n  max_steps: many\n", "trainer.max_steps: must be -1 or a whole number >= 1, not 'many'"),
    ("objective:\n  lr: fast\n", "objective.lr: must be a number, not 'fast'"),
    ("callbacks:\n  progress:\n    refresh_rat: 3\n", "callbacks.progress.refresh_rat: not a parameter of "
                                                       "lightning.pytorch.callbacks.TQDMProgressBar"),
])
def test_a_typo_in_an_override_file_is_an_error(tmp_path, text, message):
    conf = tmp_path / "experiment"
    conf.mkdir()
    (conf / "typo.yaml").write_text("# @package _global_\n" + text)
    with pytest.raises(ConfigError) as err:
        checked("train", tmp_path, f"hydra.searchpath=[file://{tmp_path}]", "experiment=typo")
    assert str(err.value).startswith(message) and "\n" not in str(err.value)


@pytest.mark.cli
def test_arl_train_composes_an_override_file():
    proc = run_cli("arl-train", "experiment=paper_bc", "data.train=DATA", "--cfg", "job")
    assert "name: resnet34" in proc.stdout and "batch_size: 120" in proc.stdout and "max_steps: 100000" in proc.stdout


@pytest.mark.cli
def test_an_unknown_override_file_is_named_with_the_existing_ones():
    proc = run_cli("arl-train", "experiment=paper_bcc", "data.train=DATA", check=False)
    assert proc.returncode == 2
    assert proc.stderr == f"error: experiment: 'paper_bcc' is not one of {', '.join(sorted(OVERRIDE_FILES))}\n"
