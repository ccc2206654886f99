"""The cpu scale: its dataset twins keep the paper's proportions, Tables 1 and 2 pre-train
three seeds per objective and probe each, the driving tables drive every seed's model in
every condition their recipe names."""

import re
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from arl.config import conf_dir

from cli_helpers import run_cli

FPS = 20


def preset(name: str):
    with initialize_config_dir(config_dir=conf_dir(), version_base="1.3"):
        return compose("collect", overrides=[f"dataset={name}"])


def frames(name: str) -> int:
    cfg = preset(name)
    return cfg.episodes * cfg.frames_per_episode


def test_cpu_presets_compose_as_twins_of_the_paper_sets():
    for name in ("t1_50h", "t1_20h", "t1_20h_random", "t1_5h", "t1_test_1h", "t2_test_1h"):
        cpu, paper = preset(f"cpu_{name}"), preset(f"paper_{name}")
        for key in ("town", "policy", "traffic", "weather", "cameras"):
            assert cpu[key] == paper[key], (name, key)
    # 50 h : 20 h : 5 h as in the paper, the random set as large as the expert 20 h one
    assert frames("cpu_t1_50h") == 10 * frames("cpu_t1_5h") == 2.5 * frames("cpu_t1_20h")
    assert frames("cpu_t1_20h_random") == frames("cpu_t1_20h")


def test_cpu_labels_keep_the_stated_proportions():
    scale = OmegaConf.load(Path(conf_dir()) / "scale" / "cpu.yaml")
    hours = {k: float(str(v).removesuffix("h")) for k, v in scale.labels.items()}
    unlabelled = frames("cpu_t1_50h")
    assert unlabelled / (hours["one_percent"] * 3600 * FPS) == pytest.approx(50)   # the paper's 100 : 1
    assert unlabelled / (hours["ten_percent"] * 3600 * FPS) == pytest.approx(2)    # 2 : 1, not 10 : 1 (it drives)
    assert hours["half_hour"] == hours["one_percent"] and hours["five_hours"] == hours["ten_percent"]
    assert scale.lr_halve_at == 0.75 * scale.pretrain_steps


def _commands(recipe: str, tmp_path) -> list[str]:
    out = tmp_path / recipe
    run_cli("arl-experiment", f"recipe={recipe}", "scale=cpu", "dry_run=true", f"out_dir={out}",
            f"dataset_dir={tmp_path / 'data'}", f"pretrain_dir={tmp_path / 'enc'}")
    return (out / "commands.log").read_text().splitlines()


@pytest.mark.cli
def test_table1_at_cpu_scale_pretrains_three_seeds_per_objective_and_probes_each(tmp_path):
    lines = _commands("table1_linear_probe", tmp_path)
    trains = [x for x in lines if x.startswith("arl-train")]
    assert len(trains) == 3  # one multirun per seed, each seed's encoders probed before the next is trained
    for seed, train in enumerate(trains):
        assert f"seed={seed} " in train and "objective=none,stdim,forward,inverse,bc,aco,ego_motion " in train
        assert lines.index(train) < min(i for i, x in enumerate(lines) if f"/seed{seed}/encoder.pt" in x)
    probes = [x for x in lines if x.startswith("arl-probe")]
    for objective in ("none", "stdim", "forward", "inverse", "bc", "aco", "ego_motion"):
        for seed in range(3):
            ckpt = f"/{objective}/seed{seed}/encoder.pt"
            joint = [x for x in probes if ckpt in x and "inputs=image" not in x]
            image = [x for x in probes if ckpt in x and "inputs=image" in x]
            assert len(joint) == len(image) == 1, (objective, seed)  # each encoder probed, and its control
            assert re.search(r"-m seed=0 ", joint[0])


@pytest.mark.cli
@pytest.mark.parametrize("recipe", ["table3_driving", "table4_data_ablation", "supp_bc_driving_vs_pretraining"])
def test_driving_tables_drive_every_pretraining_seed_in_the_conditions_the_recipe_names(recipe, tmp_path):
    """Each row's fine-tuned model of each of the 3 pre-training seeds (of the first alone
    where the row says ``encoder_seeds: first``) drives each condition (town and weather
    set) of the recipe, in a folder per seed: the paper's Training Town and New Town under
    the training weathers, and the new town under the new weathers."""
    recipe_cfg = OmegaConf.load(Path(conf_dir()) / "recipe" / f"{recipe}.yaml")
    conditions = [(c.town, c.weather) for c in recipe_cfg.drive.conditions]
    assert conditions == [("town01", "train"), ("town02", "train"), ("town02", "new")]
    lines = _commands(recipe, tmp_path)
    trains = [x for x in lines if x.startswith("arl-train")]
    assert {re.search(r" seed=(\d) ", x).group(1) for x in trains} == {"0", "1", "2"}
    first = {row.label for row in recipe_cfg.pretrain if row.get("encoder_seeds") == "first"}
    drives = [x for x in lines if x.startswith("arl-drive")]
    driven = {}
    for drive in drives:
        town, weather = re.search(r" town=(\S+) ", drive).group(1), re.search(r" weather=(\S+) ", drive).group(1)
        folder = re.search(r" out_dir=(\S+) ", drive).group(1)
        row, seed, cond = re.search(r"/drive/(.+)/encoder_seed(\d)/(\w+)$", folder).groups()
        assert cond == f"{town}_{weather}" and "weathers_per_route=one" in drive, drive
        if "agent=affordances" in drive:
            assert f"/encoder_seed{seed}/seed0 " in drive  # the model fine-tuned from that seed's encoder
        driven.setdefault(row, set()).add((int(seed), town, weather))
    assert driven and all(v == {(s, t, w) for s in (range(1) if row in first else range(3)) for t, w in conditions}
                          for row, v in driven.items())


@pytest.mark.cli
def test_a_drive_cut_short_runs_again_only_its_missing_traffic_levels(tmp_path):
    done = tmp_path / "table3_driving" / "drive" / "none" / "encoder_seed0" / "town01_train" / "empty"
    done.mkdir(parents=True)
    (done / "results.json").write_text("{}")
    drives = [x for x in _commands("table3_driving", tmp_path) if x.startswith("arl-drive")]
    first = [x for x in drives if "/drive/none/encoder_seed0/town01_train " in x + " "]
    assert len(first) == 1 and "traffic=regular,dense " in first[0]
    others = [x for x in drives if x not in first]
    assert others and all("traffic=empty,regular,dense " in x for x in others)


@pytest.mark.cli
def test_each_drive_loads_the_model_its_probe_stage_writes(tmp_path):
    """Table 4 names its rows "five hours labels, 5 h data": the fine-tuned model is looked
    for in the folder the probe stage writes, not in one named after the row."""
    lines = _commands("table4_data_ablation", tmp_path)
    written = {re.search(r"out_dir=(\S+)", x).group(1) for x in lines if x.startswith("arl-probe")}
    drives = [x for x in lines if x.startswith("arl-drive")]
    assert len(drives) == 3 * len(written) == 3 * 8 * 3  # conditions x rows x pre-training seeds
    for drive in drives:
        ckpt = re.search(r"model_ckpt=(\S+)/seed0 ", drive)
        assert ckpt and ckpt.group(1) in written, drive


@pytest.mark.cli
def test_a_row_name_with_a_comma_is_one_value_not_a_sweep(tmp_path):
    """Under -m an unquoted comma sweeps: "five hours labels, 5 h data" ran two probes and
    labelled the first "five hours labels"."""
    import shlex

    from hydra.core.override_parser.overrides_parser import OverridesParser

    parser = OverridesParser.create()
    labels = set()
    for line in _commands("table4_data_ablation", tmp_path):
        if line.startswith(("arl-probe", "arl-drive")):
            (arg,) = [a for a in shlex.split(line) if a.startswith("label=")]
            override = parser.parse_override(arg)
            assert not override.is_sweep_override(), arg
            labels.add(override.value())
    assert "five hours labels, 5 h data" in labels and len(labels) == 8


@pytest.mark.parametrize("value", ["five hours labels, 5 h data", "bc end_to_end", "it's", "a\\b", "a\\", "a\\'b",
                                   "x=[1,2]", ""])
def test_hydra_string_reads_back_as_the_value(value):
    from hydra.core.override_parser.overrides_parser import OverridesParser

    from arl.experiment.stages import _hydra_string

    override = OverridesParser.create().parse_override(f"label={_hydra_string(value)}")
    assert override.value() == value and not override.is_sweep_override()


@pytest.mark.cli
def test_fine_tunings_take_the_scales_measures_against_inertia_and_linear_probes_none(tmp_path):
    """scale.finetune reaches every fine-tuning (speed dropout only where the heads see the
    speed), and no linear probe, which arl-probe would refuse them for."""
    finetune = OmegaConf.load(Path(conf_dir()) / "scale" / "cpu.yaml").finetune
    wanted = [f"speed_loss={finetune.speed_loss}", f"augment.name={finetune.augment.name}",
              f"augment.gamma={finetune.augment.gamma}", f"balance={finetune.balance}"]
    assert finetune.augment.name == "photometric" and finetune.augment.gamma > 0  # docs/results: town02's look
    for recipe, inputs in [("table3_driving", "joint"), ("supp_speed_control", "no_speed")]:
        probes = [x.split() for x in _commands(recipe, tmp_path) if x.startswith("arl-probe")]
        assert probes and all(f"inputs={inputs}" in p and set(wanted) <= set(p) for p in probes)
        assert all((f"speed_dropout={finetune.speed_dropout}" in p) == (inputs == "joint") for p in probes)
    linear = [x for x in _commands("table1_linear_probe", tmp_path) if x.startswith("arl-probe")]
    assert linear and not any("speed_loss=" in x or "speed_dropout=" in x or "augment." in x for x in linear)
