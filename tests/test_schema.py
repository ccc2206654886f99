"""The stage schemas (arl.schema): every kind of bad value is one line naming the key and
the value, checked before a stage writes anything, and a typed config keeps its keys."""

import pytest
from omegaconf import OmegaConf

from arl.config import ConfigError, check_types, describe, fits
from arl.testing.compose import check_stage, compose_stage, stage_config

GIVEN = {"train": ["data.train=DATA"], "report": ["runs=RUNS"],
         "probe": ["encoder_ckpt=RUN/encoder.pt", "data.train=LABELLED", "data.test=TEST"]}
RUNS = {"train": "arl.train.run", "probe": "arl.probe.run", "drive": "arl.drive.run", "collect": "arl.collect.run",
        "report": "arl.report.run", "reproduce": "arl.experiment.run"}


@pytest.mark.parametrize("stage,overrides,line", [
    ("train", ["trainer.max_steps=abc"], "trainer.max_steps: must be -1 or a whole number >= 1, not 'abc'"),
    ("train", ["data.batch_size=-1"], "data.batch_size: must be a whole number >= 1, not -1"),
    ("train", ["data.num_workers=many"], "data.num_workers: must be auto or a whole number >= 0, not 'many'"),
    ("train", ["data.on_error=ignore"], "data.on_error: 'ignore' is not one of raise, skip"),
    ("train", ["resume=sometimes"], "resume: 'sometimes' is not one of auto, never"),
    ("train", ["seed=1.5"], "seed: must be a whole number >= 0, not 1.5"),
    ("train", ["compile=fastest"], "compile: 'fastest' is not one of false, true, default, reduce-overhead, "
                                   "max-autotune, max-autotune-no-cudagraphs"),
    ("train", ["+data.bach_size=3"], "data.bach_size: unknown key; did you mean data.batch_size?"),
    ("train", ["trainer.precision=17"], "trainer.precision: must be one of 64, 32, 16, transformer-engine, "
                                        "transformer-engine-float16, 16-true, 16-mixed, bf16-true, bf16-mixed, "
                                        "32-true, 64-true, bf16 or null, not 17"),
    ("train", ["encoder.width=wide"], "encoder.width: must be a whole number, not 'wide'"),
    ("train", ["callbacks.checkpoint.every_n_minutes=often"],
     "callbacks.checkpoint.every_n_minutes: must be a number or null, not 'often'"),
    ("train", ["+logger.csv.nme=x"], "logger.csv.nme: not a parameter of lightning.pytorch.loggers.CSVLogger; "
                                     "did you mean logger.csv.name?"),
    ("probe", ["~encoder_ckpt"], "encoder_ckpt: is not set; give the encoder of an arl-train run, "
                                 "e.g. encoder_ckpt=RUN/encoder.pt"),
    ("probe", ["lr=-1"], "lr: must be a number > 0, not -1"),
    ("probe", ["lr=nan"], "lr: must be a number > 0, not nan"),
    ("probe", ["steps=0"], "steps: must be a whole number >= 1, not 0"),
    ("probe", ["mode=deep"], "mode: 'deep' is not one of linear, finetune"),
    ("probe", ["inputs=classes_on_image"], "inputs: classes_on_image needs mode=finetune, not mode=linear "
                                           "(a linear probe's controls are inputs=image and inputs=joint)"),
    ("probe", ["mode=finetune", "augment.gamma=0.5"], "augment.gamma: 0.5 does nothing with augment.name=none "
                                                     "(set augment.name=photometric, or leave augment.gamma at 0.0)"),
    ("probe", ["+trainer.max_stepz=3"], "trainer.max_stepz: unknown key; did you mean trainer.max_steps?"),
    ("drive", ["routes=abc"], "routes: must be a whole number, not 'abc'"),
    ("drive", ["max_route_m=-5"], "max_route_m: must be a number > 0 or null, not -5"),
    ("drive", ["video=maybe"], "video: must be true or false, not 'maybe'"),
    ("collect", ["jpeg_quality=high"], "jpeg_quality: must be a whole number in 1..100, not 'high'"),
    ("collect", ["cameras=central"], "cameras: must be a list of strings, not 'central'"),
    ("report", ["kind=table"], "kind: 'table' is not one of auto, probe, drive, loss"),
    ("report", ["~runs"], "runs: is not set; give a folder of run folders or a list of them, e.g. runs=runs/probe"),
    ("reproduce", ["scale.routes=0"], "scale.routes: must be a whole number in 1..25, not 0"),
    ("reproduce", ["scale.pretrain_steps=-3"], "scale.pretrain_steps: must be a whole number >= 1, not -3"),
    ("reproduce", ["scale.finetune.augment.gamma=5"], "scale.finetune.augment.gamma: must be a number in 0..3, not 5"),
    ("reproduce", ["scale.finetune.augment.name=none", "scale.finetune.augment.gamma=0.5"],
     "scale.finetune.augment.gamma: 0.5 does nothing with scale.finetune.augment.name=none (set "
     "scale.finetune.augment.name=photometric, or leave scale.finetune.augment.gamma at 0.0)"),
    ("reproduce", ["+scale.finetune.augment.hue=0.1"],
     "scale.finetune.augment.hue: unknown key; keys: gamma, name"),
    ("reproduce", ["probe.inputs=[joint,imag]"],
     "probe.inputs: 'imag' is not one of joint, image, no_speed, classes_on_image"),
    ("reproduce", ["+pretrain.0.data=x"], "pretrain[0].data: unknown key; did you mean pretrain[0].dataset?"),
    ("reproduce", ["pretrain.0.objective=[1]"], "pretrain[0].objective: must be a string, not [1]"),
    ("reproduce", ["pretrain.0.dataset=expertt"], "pretrain[0].dataset: 'expertt' is not a key of datasets "
                                                  "(expert, test)"),
    ("reproduce", ["labelled.labels=two_percent"], "labelled.labels: 'two_percent' is not a key of scale.labels "
                                                   "(one_percent, ten_percent, half_hour, five_hours)"),
    ("reproduce", ["scale.labels.one_percent=lots"], "scale.labels.one_percent: must be a fraction in (0, 1] "
                                                     "or hours as '5h', not 'lots'"),
    ("reproduce", ["recipe=table3_driving", "drive.conditions.0.town=[a]"],
     "drive.conditions[0].town: must be a string, not ['a']"),
    ("reproduce", ["recipe=supp_bc_driving_vs_pretraining", "drive.end_to_end=[bcc]"],
     "drive.end_to_end: 'bcc' is not the label of a pretrain row (bc)"),
    ("reproduce", ["probe=5"], "probe: must be a mapping or null, not 5"),
    # values only the objective judges, as arl-train builds it
    ("train", ["objective.action_weights=[0.5,-0.45,0.05]"], "objective.action_weights: must be 3 numbers >= 0, "
     "not all 0 (steer, throttle, brake), not [0.5, -0.45, 0.05]"),
    ("train", ["objective.speed_weight=-0.1"], "objective.speed_weight: must be a number in 0..1, not -0.1"),
    ("train", ["objective=forward", "objective.forward_weight=2"], "objective.forward_weight: must be a number "
                                                                   "in 0..1, not 2"),
    ("train", ["objective=inverse", "objective.action_weights=5"], "objective.action_weights: must be 3 numbers "
                                                                   ">= 0, not all 0 (steer, throttle, brake), not 5"),
    ("train", ["objective.lr=0"], "objective.lr: must be a number > 0, not 0"),
    ("train", ["encoder=tiny", "encoder.width=0"], "encoder.width: must be a whole number >= 1, not 0"),
    ("train", ["encoder.measurement_dim=0"], "encoder.measurement_dim: must be a whole number >= 1, not 0"),
    ("train", ["objective.dropout=1.5"], "objective.dropout: must be a number in 0..1, not 1.5"),
    ("train", ["+objective.weight_decay=-1"], "objective.weight_decay: must be a number >= 0, not -1"),
    ("train", ["objective.lr_milestones=[-5]"], "objective.lr_milestones: must be steps >= 1, not [-5]"),
    ("train", ["objective=stdim", "objective.stage=nope"], "objective.stage: encoder has no stage 'nope'; "
                                                             "stages: layer1, layer2, layer3, layer4"),
    # values the town or the benchmark judge
    ("drive", ["routes=0"], "routes: must be 1..25, not 0"),
    ("drive", ["route=25"], "route: town01 has routes 0..24, not 25"),
    ("drive", ["repetitions=0"], "repetitions: must be a whole number >= 1, not 0"),
    ("drive", ["traffic=[empty,jammed]"], "traffic: town town01 has no traffic 'jammed'; its presets: empty, "
                                          "regular, dense"),
    ("drive", ["weathers_per_route=some"], "weathers_per_route: 'some' is not one of all, one"),
])
def test_a_bad_value_is_one_line_and_the_stage_writes_nothing(stage, overrides, line, tmp_path):
    """The stage's run() as its console script calls it: the one line, and no run folder."""
    import importlib

    cfg = stage_config(stage, tmp_path / "run", *GIVEN.get(stage, []), *overrides)
    with pytest.raises(ConfigError) as err:
        importlib.import_module(RUNS[stage]).run(cfg, tmp_path / "run")
    assert str(err.value) == line
    assert not (tmp_path / "run").exists()


def test_data_train_is_needed_only_by_an_objective_that_trains(tmp_path):
    from arl.train.run import run

    with pytest.raises(ConfigError, match=r"^data.train: is not set; give the dataset folder, e.g. data.train=DATA$"):
        run(stage_config("train", tmp_path / "bc"), tmp_path / "bc")
    assert not (tmp_path / "bc").exists()
    assert run(stage_config("train", tmp_path / "none", "objective=none"), tmp_path / "none")["steps"] == 0


def test_the_controller_parameters_of_the_agent_are_typed(tmp_path):
    from arl.config import to_kwargs
    from arl.drive.agent import build_agent

    cfg = check_stage("drive", stage_config("drive", tmp_path / "run", "agent.target_speed_kmh=fast"))
    with pytest.raises(ConfigError, match=r"^agent.target_speed_kmh: must be a number, not 'fast'$"):
        build_agent(to_kwargs(cfg.agent))


def test_values_are_converted_and_nothing_is_added(tmp_path):
    cfg = stage_config("train", tmp_path / "run", "data.batch_size='7'", *GIVEN["train"])
    typed = check_stage("train", cfg)
    assert typed.data.batch_size == 7 and set(typed) == set(cfg) and set(typed.data) == set(cfg.data)
    recipe = stage_config("reproduce", tmp_path / "run", "recipe=table3_driving")
    typed = check_stage("reproduce", recipe)  # its probe: leaves out inputs, its drive: end_to_end
    assert set(typed.probe) == {"mode", "seeds", "encoder_seeds"} and "end_to_end" not in typed.drive
    assert OmegaConf.to_yaml(typed) == OmegaConf.to_yaml(recipe)


def test_the_run_folder_time_is_the_one_hydra_resolved(tmp_path):
    """${now:...} is resolved once per config (Hydra named the run folder with it): the
    typed config keeps that time, so config.yaml names the folder the run is in."""
    import time

    cfg = compose_stage("report", "runs=RUNS", "out_dir=${now:%H-%M-%S-%f}")
    first = cfg.out_dir
    time.sleep(0.01)
    assert check_stage("report", cfg).out_dir == first


def test_an_interpolated_value_is_typed_when_resolved(tmp_path, monkeypatch):
    monkeypatch.setenv("ARL_TEST_STEPS", "many")
    cfg = stage_config("probe", tmp_path / "run", *GIVEN["probe"], "steps=${oc.env:ARL_TEST_STEPS}")
    with pytest.raises(ConfigError, match=r"^steps: must be a whole number >= 1, not 'many'$"):
        check_stage("probe", cfg)


@pytest.mark.parametrize("value,hint,ok", [
    (3, int, True), (True, int, False), (3, float, True), ("3", float, False), (None, int | None, True),
    ([1, 2], tuple[int, int], True), ([1], tuple[int, int], False), ([1, "a"], list[int], False),
    ("bf16-mixed", "Literal", True), (17, "Literal", False), ("x", object, True), ({"a": 1}, dict[str, int], True),
])
def test_fits(value, hint, ok):
    from typing import Literal, Optional

    if hint == "Literal":
        hint = Optional[Literal[16, 32, "bf16-mixed"]]
    assert fits(value, hint) is ok


def test_describe():
    from pathlib import Path
    from typing import Optional, Union

    assert describe(Optional[int]) == "a whole number or null"
    assert describe(Union[float, int, None]) == "a number or null"
    assert describe(list[str]) == "a list of strings"
    assert describe(Union[str, Path]) == "a string or a Path"


def test_check_types_leaves_unjudgeable_classes_to_the_class():
    from pathlib import Path

    class Plugin:
        def __init__(self, folder: Path, count: int = 1, anything=None):
            pass

    check_types(Plugin, {"folder": "a/b", "anything": [1]}, "x.")
    with pytest.raises(ConfigError, match=r"^x.count: must be a whole number, not '2'$"):
        check_types(Plugin, {"count": "2"}, "x.")
