"""Affordance learning: metrics against scikit-learn, probes with known answers, tables."""

import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml
from torch.nn import functional as F
from sklearn.metrics import f1_score

from arl.config import ConfigError, build_plugin
from arl.data.format import DatasetError
from arl.data.format import regime
from arl.probe.affordance import AngleAffordance, BinaryAffordance, RegressionAffordance, angle_mae_split, f1_positive
from arl.probe.fit import fit_linear
from arl.probe.model import AffordanceModel, affordances_by_name
from arl.registry import registry
from arl.report.probes import probe_table
from arl.report.table import Column, Row, marks, to_latex, to_markdown
from arl.train.export import save_encoder

from cli_helpers import run_cli
from arl.testing.compose import stage_config
from shard_helpers import with_meta

FOUR = ["pedestrian_hazard", "vehicle_hazard", "red_light", "relative_angle"]


@pytest.mark.parametrize("seed", range(5))
def test_f1_matches_sklearn(seed):
    rng = np.random.default_rng(seed)
    y, p = rng.integers(0, 2, 200), rng.integers(0, 2, 200)
    assert math.isclose(f1_positive(torch.tensor(y), torch.tensor(p)), f1_score(y, p), rel_tol=1e-6)


def test_f1_is_undefined_without_positives_and_zero_without_hits():
    none = torch.zeros(10, dtype=torch.long)
    assert f1_positive(none, none) is None and f1_positive(none, torch.ones(10, dtype=torch.long)) is None
    assert f1_positive(torch.ones(10, dtype=torch.long), none) == 0.0


def test_angle_mae_split_by_ground_truth():
    rng = np.random.default_rng(0)
    t, p = rng.normal(0, 0.2, 500), rng.normal(0, 0.2, 500)
    got = angle_mae_split(torch.tensor(t), torch.tensor(p))
    err = np.degrees(np.abs(p - t))
    assert math.isclose(got["left"], err[t < -0.1].mean(), rel_tol=1e-9)  # the paper's rule, verbatim
    assert math.isclose(got["straight"], err[np.abs(t) <= 0.1].mean(), rel_tol=1e-9)
    assert math.isclose(got["right"], err[t > 0.1].mean(), rel_tol=1e-9)
    assert math.isclose(got["all"], err.mean(), rel_tol=1e-9)


def test_angle_mae_split_on_constructed_values():
    """One frame per regime and its boundaries: -0.1 and 0.1 themselves are straight."""
    t = torch.tensor([-0.3, -0.1, 0.0, 0.1, 0.2], dtype=torch.float64)
    p = t + torch.tensor([1.0, 2.0, 3.0, 4.0, 5.0]) * math.pi / 180
    got = angle_mae_split(t, p)
    assert got["left"] == pytest.approx(1.0) and got["right"] == pytest.approx(5.0)
    assert got["straight"] == pytest.approx(3.0) and got["all"] == pytest.approx(3.0)
    assert [regime(float(v)) for v in t] == ["left", "straight", "straight", "straight", "right"]


def test_class_weights_from_label_frequency():
    stats = BinaryAffordance("x").fit_statistics(torch.tensor([0] * 90 + [1] * 10))
    assert torch.allclose(stats["class_weights"], torch.tensor([100 / 180, 100 / 20]))


def test_linear_probe_recovers_a_known_answer():
    """Separable labels and a linear angle: the probe must find them (F1 > 0.9, and an
    angle MAE under 30 % of predicting zero; 4,000 L1 steps do not take it to 0)."""
    g = torch.Generator().manual_seed(0)
    z = torch.randn(22000, 512, generator=g)  # enough frames that 512 dimensions cannot overfit
    w = torch.randn(512, generator=g) / 512 ** 0.5
    labels = {"pedestrian_hazard": (z[:, 0] > 1.0).long(), "vehicle_hazard": (z[:, 1] + z[:, 2] > 0).long(),
              "red_light": (z[:, 3] < -0.5).long(), "relative_angle": z @ w * 0.2}
    torch.manual_seed(0)  # the heads' initial weights, as arl-probe seeds them (not whatever earlier tests left)
    model = AffordanceModel(build_plugin("encoders", {"name": "tiny"}), {"name": "tiny"}, affordances_by_name(FOUR),
                            "linear")
    train = {"z": z[:20000], "labels": {k: v[:20000] for k, v in labels.items()}}
    fit_linear(model, train, steps=4000, batch_size=120, lr=1e-2, lr_milestones=[3000], lr_gamma=0.2, seed=0,
               progress=False)
    from arl.probe.run import evaluate
    with torch.no_grad():
        metrics, _ = evaluate(model.affordances, model.forward_features(z[20000:]),
                              {k: v[20000:] for k, v in labels.items()})
    for name in FOUR[:3]:
        assert metrics[name]["f1"] > 0.9, (name, metrics[name])
    predict_zero = float(labels["relative_angle"][20000:].abs().mean()) * 180 / math.pi
    assert metrics["relative_angle"]["mae_deg"]["all"] < 0.3 * predict_zero


# ---- tables

def _rows():
    a, b, c = Row("A"), Row("B"), Row("C")
    a.values = {"f1": [0.80, 0.82, 0.78], "mae": [3.0, 3.2, 2.8]}
    b.values = {"f1": [0.79, 0.78, 0.80], "mae": [2.0, 2.1, 1.9]}
    c.values = {"f1": [0.50, 0.52, 0.48], "mae": [2.3, 2.2, 2.4]}
    return [a, b, c], [Column("f1", "hp", "F1", True, 100.0, 0), Column("mae", "left", "MAE°", False, 1.0, 2)]


def test_bold_best_and_underline_within_one_std():
    rows, cols = _rows()
    mk = marks(rows, cols)
    assert mk[("A", "f1")] == "best" and mk[("B", "f1")] == "near" and ("C", "f1") not in mk
    assert mk[("B", "mae")] == "best" and ("C", "mae") not in mk and ("A", "mae") not in mk
    md = to_markdown(rows, cols)
    assert "| A | **80 ± 2** | 3.00 ± 0.20 | 3 |" in md
    assert "| B | <u>79 ± 1</u> | **2.00 ± 0.10** | 3 |" in md
    tex = to_latex(rows, cols)
    assert "\\textbf{$80\\pm2$}" in tex and "\\underline{$79\\pm1$}" in tex


def test_probe_table_from_fixture_runs(tmp_path):
    for label, seeds in (("bc", [0.9, 0.8]), ("none", [0.1, 0.3]), ("inverse random", [0.5])):
        for i, f1 in enumerate(seeds):
            run = tmp_path / f"{label}_{i}"
            run.mkdir()
            (run / "metrics.json").write_text(json.dumps({
                "pedestrian_hazard": {"f1": f1}, "vehicle_hazard": {"f1": f1}, "red_light": {"f1": f1},
                "relative_angle": {"mae_deg": {"left": 1 / f1, "straight": 1.0, "right": 2.0, "all": 1.5}}}))
            (run / "probe.json").write_text(json.dumps({"label": label}))
    rows, cols = probe_table([tmp_path])
    assert [r.label for r in rows] == ["No pre-training", "Inverse Random", "Behaviour Cloning"]
    assert [c.title for c in cols] == ["hp", "hv", "hr", "left", "straight", "right", "all"]
    bc = rows[2].mean_std("pedestrian_hazard.f1")
    assert bc[0] == pytest.approx(0.85) and bc[1] == pytest.approx(np.std([0.9, 0.8], ddof=1))
    md = to_markdown(rows, cols)
    assert "**85 ± 7**" in md


# ---- the stage end to end

def _encoder_run(tmp_path, objective, frames_data, steps=2):
    """An encoder exported as arl-train does, after a few steps of ``objective``."""
    from arl.testing.compose import plugin_config
    from arl.testing.steps import train_steps

    enc = build_plugin("encoders", plugin_config("encoder", "tiny"))
    obj = build_plugin("objectives", plugin_config("objective", objective), enc)
    if obj.trains:
        train_steps(obj, frames_data, steps=steps, batch_size=8)
    run = tmp_path / f"enc_{objective}"
    run.mkdir()
    save_encoder(obj.encoder, {"name": "tiny", **plugin_config("encoder", "tiny")}, run)
    (run / "config.yaml").write_text(yaml.safe_dump({"objective": {"name": objective},
                                                     "data": {"train": str(frames_data)}}))
    return run / "encoder.pt"


def _probe_cfg(tmp_path, *overrides):
    return stage_config("probe", tmp_path, "progress=false", "data.num_workers=0",
                        f"feature_cache={tmp_path / 'cache'}", *overrides)


@pytest.mark.parametrize("objective", [o for o in registry("objectives").names() if o != "imagenet"])
def test_linear_probe_on_an_encoder_of_each_objective(objective, frames_data, tmp_path):
    from arl.probe.run import run

    ckpt = _encoder_run(tmp_path, objective, frames_data)
    out = tmp_path / "probe"
    run(_probe_cfg(out, f"encoder_ckpt={ckpt}", f"data.train={frames_data}", f"data.test={frames_data}",
                   "steps=100"), out)
    metrics = json.loads((out / "metrics.json").read_text())
    assert set(metrics) == set(FOUR)
    assert 0 <= metrics["red_light"]["f1"] <= 1 and metrics["relative_angle"]["mae_deg"]["all"] >= 0
    about = json.loads((out / "probe.json").read_text())
    assert about["label"] == objective and about["test_frames"] == 160
    rows = (out / "predictions.csv").read_text().splitlines()
    assert rows[0].split(",") == ["key", *[c for a in FOUR for c in (a, f"{a}_pred")]] and len(rows) == 161
    model = AffordanceModel.load(out)
    pred = model.predict(np.zeros((3, 88, 200, 3), np.uint8), np.zeros(3), np.zeros(3, int))
    assert set(pred) == set(FOUR) and pred["red_light"].shape == (3,)


def test_features_are_cached(frames_data, tmp_path):
    from arl.probe.run import run

    ckpt = _encoder_run(tmp_path, "none", frames_data)
    common = [f"encoder_ckpt={ckpt}", f"data.train={frames_data}", f"data.test={frames_data}", "steps=20"]
    run(_probe_cfg(tmp_path / "a", *common), tmp_path / "a")
    cache = tmp_path / "a" / "cache"
    files = sorted(cache.glob("*.pt"))
    assert len(files) == 1  # train and test are the same folder: one entry
    mtime = files[0].stat().st_mtime_ns
    run(_probe_cfg(tmp_path / "a", *common, "seed=1"), tmp_path / "a")
    assert files[0].stat().st_mtime_ns == mtime


def test_an_extra_affordance_plugin(frames_data, tmp_path):
    from arl.probe.run import run

    registry("affordances").register("collision", BinaryAffordance("collision", key="collision"))
    try:
        ckpt = _encoder_run(tmp_path, "none", frames_data)
        out = tmp_path / "probe"
        run(_probe_cfg(out, f"encoder_ckpt={ckpt}", f"data.train={frames_data}", f"data.test={frames_data}",
                       "steps=20", "affordances=[collision,relative_angle]"), out)
        metrics = json.loads((out / "metrics.json").read_text())
        assert set(metrics) == {"collision", "relative_angle"} and "f1" in metrics["collision"]
    finally:
        registry("affordances").unregister("collision")


def test_a_label_the_test_set_lacks_is_named(frames_data, tmp_path):
    from arl.probe.run import run

    registry("affordances").register("speed_limit", BinaryAffordance("speed_limit"))
    try:
        ckpt = _encoder_run(tmp_path, "none", frames_data)
        with pytest.raises(DatasetError, match=r"shard-00000\d.tar: sample 'e00000\d_f\d+' has no label "
                                               r"'affordances.speed_limit', which affordance 'speed_limit' "
                                               r"\(registered in-process\) reads$"):
            run(_probe_cfg(tmp_path / "p", f"encoder_ckpt={ckpt}", f"data.train={frames_data}",
                           f"data.test={frames_data}", "steps=5", "affordances=[speed_limit]"), tmp_path / "p")
    finally:
        registry("affordances").unregister("speed_limit")


def test_not_an_encoder_is_named(frames_data, tmp_path):
    from arl.nn.load import load_encoder

    ckpt = _encoder_run(tmp_path, "none", frames_data)
    torch.save({"fc.weight": torch.zeros(2, 2)}, ckpt)
    with pytest.raises(ConfigError, match=r"encoder.pt: not an encoder of kind 'tiny'"):
        load_encoder(ckpt)
    ckpt.write_bytes(b"not a torch file")
    with pytest.raises(ConfigError, match=r"encoder.pt: not a weights file"):
        load_encoder(ckpt)
    (ckpt.parent / "encoder.yaml").write_text("name: resnet99\n")
    with pytest.raises(ConfigError, match=r"encoder.yaml: unknown encoder 'resnet99'; installed: resnet34, tiny"):
        load_encoder(ckpt)


@pytest.mark.cli
@pytest.mark.slow  # over 8 s (pytest --durations); .ci/run runs it
def test_arl_probe_finetune_and_report_cli(frames_data, tmp_path):
    ckpt = _encoder_run(tmp_path, "bc", frames_data)
    for seed in (0, 1):
        run_cli("arl-probe", f"encoder_ckpt={ckpt}", "mode=finetune", f"data.train={frames_data}",
                f"data.test={frames_data}", "steps=3", "batch_size=8", "data.num_workers=0", f"seed={seed}",
                f"out_dir={tmp_path / 'runs' / f'ft{seed}'}", "progress=false")
    assert (tmp_path / "runs" / "ft0" / "affordance_model.pt").exists()
    assert yaml.safe_load((tmp_path / "runs" / "ft0" / "affordance_model.yaml").read_text())["mode"] == "finetune"
    proc = run_cli("arl-report", f"runs={tmp_path / 'runs'}", f"out_dir={tmp_path / 'report'}")
    row = next(line for line in proc.stdout.splitlines() if line.startswith("| Behaviour Cloning |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert len(cells) == 9 and cells[-1] == "2" and "±" in cells[1]
    assert {p.name for p in (tmp_path / "report").glob("table.*")} == {"table.md", "table.tex", "table.csv"}


def test_probe_callback_logs_metrics(frames_data, tmp_path):
    from arl.probe.callback import ProbeCallback

    cb = ProbeCallback(str(frames_data), every_n_steps=1, steps=30, max_frames=120)
    cb._frames = cb._load()
    enc = build_plugin("encoders", {"name": "tiny"})
    metrics = cb.probe(enc)
    assert set(metrics) == set(FOUR) and enc.training
    assert cb._frames["test"].any() and not cb._frames["test"].all()


# ---- the controls: image only, no speed

# what each ``inputs`` lets the heads see, (speed, command): of the class heads, of relative_angle
SEES = {"joint": ((True, True), (True, True)), "image": ((False, False), (False, False)),
        "no_speed": ((False, True), (False, True)), "classes_on_image": ((False, False), (True, True))}
CLASS_HEADS = ("pedestrian_hazard", "vehicle_hazard", "red_light")


@pytest.mark.parametrize("inputs", sorted(SEES))
def test_the_heads_see_what_their_inputs_name(inputs):
    """``inputs=image``: the heads see the encoder's image features, so speed and command
    change nothing (and their branches never run); ``no_speed``: the command changes the
    output and the speed does not; ``classes_on_image``: the class heads as ``image``,
    relative_angle as the joint model, which sees both."""
    torch.manual_seed(0)
    image = torch.randint(0, 255, (4, 3, 88, 200), dtype=torch.uint8)
    speed, command = torch.tensor([0.0, 1.0, 5.0, 9.0]), torch.tensor([0, 1, 2, 3])
    enc = build_plugin("encoders", {"name": "tiny"})
    model = AffordanceModel(enc, {"name": "tiny"}, affordances_by_name(FOUR), "finetune", inputs).eval()
    calls = []
    for part in (enc.speed_mlp, enc.command_mlp):
        part.register_forward_hook(lambda *a, calls=calls: calls.append(1))
    with torch.no_grad():
        base = model(image, speed, command)
        other_speed, other_command = model(image, speed.flip(0) + 3, command), model(image, speed, (command + 1) % 4)
    sees = tuple(tuple(not all(torch.equal(base[k], o[k]) for k in heads) for o in (other_speed, other_command))
                 for heads in (CLASS_HEADS, ["relative_angle"]))
    assert sees == SEES[inputs] and bool(calls) == (inputs != "image")
    if inputs in ("image", "classes_on_image"):
        assert model.heads["red_light"][0].in_features == enc.image_dim
        assert model.heads["relative_angle"][0].in_features == (enc.image_dim if inputs == "image" else enc.out_dim)
    if inputs == "image":
        assert not any(p.requires_grad for p in enc.join.parameters())


def test_unknown_inputs_are_refused_with_the_known_ones():
    with pytest.raises(ConfigError, match="inputs: 'speed' is not one of joint, image, no_speed, classes_on_image"):
        AffordanceModel(build_plugin("encoders", {"name": "tiny"}), {"name": "tiny"}, affordances_by_name(FOUR),
                        "linear", "speed")


@pytest.mark.parametrize("mode", ["linear", "finetune"])
def test_control_probe_runs_are_recorded_and_cached_apart(mode, frames_data, tmp_path):
    from arl.probe.run import run

    ckpt = _encoder_run(tmp_path, "none", frames_data)
    common = [f"encoder_ckpt={ckpt}", f"data.train={frames_data}", f"data.test={frames_data}", f"mode={mode}",
              "steps=3" if mode == "finetune" else "steps=20", "batch_size=16"]
    for inputs in ("joint", "image", "no_speed") if mode == "linear" else ("image", "no_speed", "classes_on_image"):
        # joint: the CLI test
        out = tmp_path / inputs
        run(_probe_cfg(out, *common, f"inputs={inputs}", f"feature_cache={tmp_path / 'cache'}"), out)
        assert json.loads((out / "probe.json").read_text())["inputs"] == inputs
        model = AffordanceModel.load(out)
        assert model.inputs == inputs
        pred = [model.predict(np.zeros((2, 88, 200, 3), np.uint8), np.full(2, v), np.full(2, c))
                for v, c in ((0, 0), (8, 3))]
        if inputs in ("image", "classes_on_image"):
            assert all(np.array_equal(pred[0][k], pred[1][k]) for k in (FOUR if inputs == "image" else CLASS_HEADS))
        if inputs == "no_speed":  # the same command at another speed: the same prediction
            same_command = model.predict(np.zeros((2, 88, 200, 3), np.uint8), np.full(2, 8.0), np.full(2, 0))
            assert all(np.array_equal(pred[0][k], same_command[k]) for k in FOUR)
    if mode == "linear":
        assert len(list((tmp_path / "cache").glob("*.pt"))) == 3  # the key holds the inputs


def test_report_puts_control_rows_below_their_joint_rows(tmp_path):
    for label, inputs, f1 in (("bc", "image", 0.5), ("none", "joint", 0.2), ("bc", "joint", 0.9),
                              ("none", "image", 0.1), ("bc", "no_speed", 0.7)):
        run = tmp_path / f"{label}_{inputs}"
        run.mkdir()
        (run / "metrics.json").write_text(json.dumps({"red_light": {"f1": f1}}))
        (run / "probe.json").write_text(json.dumps({"label": label, "inputs": inputs}))
    rows, _ = probe_table([tmp_path])
    assert [r.label for r in rows] == ["No pre-training", "No pre-training (image only)", "Behaviour Cloning",
                                       "Behaviour Cloning (image only)", "Behaviour Cloning (no speed)"]
    assert rows[3].mean_std("red_light.f1") == (0.5, 0.0) and rows[4].mean_std("red_light.f1") == (0.7, 0.0)


# ---- the feature cache hides no damage

def test_a_shard_damaged_after_caching_is_read_again(frames_data, tmp_path):
    from arl.probe.run import run

    data = Path(shutil.copytree(frames_data, tmp_path / "data"))
    ckpt = _encoder_run(tmp_path, "none", frames_data)
    common = [f"encoder_ckpt={ckpt}", f"data.train={data}", f"data.test={data}", "steps=5"]
    run(_probe_cfg(tmp_path / "a", *common), tmp_path / "a")
    shard = data / "shard-000002.tar"
    shard.write_bytes(shard.read_bytes()[:30000])
    with pytest.raises(DatasetError, match=rf"^{shard}: corrupt or truncated tar"):
        run(_probe_cfg(tmp_path / "a", *common), tmp_path / "a")


def test_an_unusable_cache_is_a_miss_with_a_warning(frames_data, tmp_path, caplog):
    from arl.nn.load import load_encoder
    from arl.probe.features import cache_key, cached_features

    ckpt = _encoder_run(tmp_path, "none", frames_data)
    encoder, affs = load_encoder(ckpt), affordances_by_name(FOUR)
    cache = tmp_path / "cache"
    cache.mkdir()
    (cache / f"{cache_key(ckpt, frames_data)}.pt").write_bytes(b"not a cache")
    with caplog.at_level("WARNING", logger="arl.probe"):
        got = cached_features(encoder, ckpt, frames_data, affs, str(cache), progress=False)
    assert len(got["z"]) == 160 and "cannot be read" in caplog.text
    assert torch.equal(torch.load(cache / f"{cache_key(ckpt, frames_data)}.pt", weights_only=True)["z"], got["z"])
    blocker = tmp_path / "blocker"
    blocker.write_text("")  # a file where the cache folder should be: unwritable even for root
    caplog.clear()
    with caplog.at_level("WARNING", logger="arl.probe"):
        got = cached_features(encoder, ckpt, frames_data, affs, str(blocker / "cache"), progress=False)
    assert len(got["z"]) == 160 and "cannot be written" in caplog.text


# ---- labels held to their kind

def _with_meta(src, tmp_path, change):
    """A copy of ``src`` whose sample e000001_f000003 has ``change`` applied to its meta.json."""
    def text(meta):
        change(meta)
        return json.dumps(meta)
    return with_meta(src, tmp_path / "bad", "shard-000001.tar", "e000001_f000003", text)


@pytest.mark.parametrize("mode", ["linear", "finetune"])
def test_a_hazard_label_of_2_is_named(mode, frames_data, tmp_path):
    from arl.probe.run import run

    data, shard = _with_meta(frames_data, tmp_path, lambda m: m["affordances"].update(red_light=2))
    ckpt = _encoder_run(tmp_path, "none", frames_data)
    with pytest.raises(DatasetError, match=rf"^{shard}: sample 'e000001_f000003': affordances.red_light = 2 "
                                           r"is not 0 or 1$"):
        run(_probe_cfg(tmp_path / "p", f"encoder_ckpt={ckpt}", f"data.train={data}", f"data.test={frames_data}",
                       f"mode={mode}", "steps=3", "batch_size=8"), tmp_path / "p")


def test_a_plugin_label_out_of_its_kind_is_named(frames_data, tmp_path):
    from arl.probe.labels import read_labels

    data, shard = _with_meta(frames_data, tmp_path, lambda m: m["labels"].update(route_progress="far"))
    registry("affordances").register("progress", AngleAffordance("progress", key="labels.route_progress"))
    try:
        assert len(read_labels(frames_data, affordances_by_name(["progress"]))["progress"]) == 160
        with pytest.raises(DatasetError, match=rf"^{shard}: sample 'e000001_f000003': label "
                                               r"'labels.route_progress' of affordance 'progress' "
                                               r"\(registered in-process\): 'far' is not a number$"):
            read_labels(data, affordances_by_name(["progress"]))
    finally:
        registry("affordances").unregister("progress")


# ---- fine-tuning against the inertia problem: speed branch, speed dropout, augmentation

def _tuner(frames_data, **options):
    """A FineTuner on the tiny encoder and one batch of 8 frames of ``frames_data``."""
    from arl.data.datamodule import ShardDataModule
    from arl.probe.fit import FineTuner, fit_statistics
    from arl.probe.labels import read_labels

    torch.manual_seed(0)
    affs = affordances_by_name(FOUR)
    model = AffordanceModel(build_plugin("encoders", {"name": "tiny"}), {"name": "tiny"}, affs, "finetune")
    tuner = FineTuner(model, fit_statistics(affs, read_labels(frames_data, affs)), lr=1e-3, lr_milestones=[],
                      lr_gamma=0.5, freeze_bn=False, **options)
    tuner.log = lambda *a, **k: None  # outside a Trainer
    stream = ShardDataModule(str(frames_data), batch_size=8).stream(str(frames_data), shuffle=False)
    return tuner.train(), next(iter(torch.utils.data.DataLoader(stream, batch_size=None)))


def _inputs_of(module, calls):
    return module.register_forward_hook(lambda m, args, out: calls.append(args[0].detach().clone()))


def test_the_speed_branch_reads_the_image_features_and_learns_the_true_speed(frames_data):
    """CILRS's branch: its input is the image features of the trunk pass the heads use,
    never the speed input; its L1 to the true speed joins the loss with its weight."""
    from arl.probe.fit import speed_branch

    assert [m.in_features for m in speed_branch(512) if isinstance(m, torch.nn.Linear)] == [512, 256, 256]
    assert [m.out_features for m in speed_branch(128) if isinstance(m, torch.nn.Linear)] == [64, 64, 1]
    tuner, batch = _tuner(frames_data, speed_loss=0.5, speed_dropout=1.0)
    seen = []
    _inputs_of(tuner.speed_head, seen)
    loss = tuner.training_step(batch, 0)
    enc = tuner.model.encoder
    assert torch.allclose(seen[0], enc.image_features(batch["image"]).detach(), atol=1e-5)
    tuner.eval()
    with torch.no_grad():
        speed_pred = tuner.speed_head(enc.image_features(batch["image"])).reshape(-1)
        heads_only = sum(a.loss_weight * a.loss(o, lab, tuner.stats[a.name]) for a, o, lab in
                         _outputs_and_labels(tuner, batch))
        again = tuner.training_step(batch, 0)  # eval mode: no dropout, running statistics
    expected = heads_only + 0.5 * (speed_pred - batch["speed"].float()).abs().mean()
    assert torch.isfinite(loss) and float(again) == pytest.approx(float(expected), rel=1e-5)
    loss.backward()
    assert all(p.grad is not None for p in tuner.speed_head.parameters())


def _outputs_and_labels(tuner, batch):
    from arl.probe.labels import labels_of_batch

    zeros = torch.zeros_like(batch["speed"])  # speed_dropout=1: the heads saw the speed held at 0
    out = tuner.model(batch["image"], zeros, batch["command"])
    labels = labels_of_batch(tuner.model.affordances, batch["meta"], batch["key"], batch["url"])
    return [(a, out[a.name], labels[a.name]) for a in tuner.model.affordances]


@pytest.mark.parametrize("p", [0.0, 0.5, 1.0])
def test_speed_dropout_holds_the_speed_at_0_for_its_share_of_frames(p, frames_data):
    from arl.nn.encoder import SPEED_SCALE

    tuner, batch = _tuner(frames_data, speed_dropout=p, seed=3)
    batch["speed"] = torch.arange(1, 9, dtype=torch.float32)  # none standing: a 0 is a dropped one
    seen = []
    _inputs_of(tuner.model.encoder.speed_mlp, seen)
    tuner.training_step(batch, 0)
    heard = seen[0].reshape(-1) * SPEED_SCALE
    dropped = heard == 0
    assert torch.allclose(heard[~dropped], batch["speed"][~dropped])
    assert int(dropped.sum()) == {0.0: 0, 1.0: 8}.get(p, int(dropped.sum())) and (p != 0.5 or 0 < dropped.sum() < 8)
    tuner.eval()
    with torch.no_grad():  # evaluation hears every speed
        seen.clear()
        tuner.model(batch["image"], batch["speed"], batch["command"])
    assert torch.allclose(seen[0].reshape(-1) * SPEED_SCALE, batch["speed"])


def test_photometric_augment_is_torchvisions_jitter_per_image():
    """Each image's brightness, contrast, saturation, hue and gamma, as torchvision's
    functional ops apply them one image at a time with the factors drawn for it."""
    from torchvision.transforms.v2 import functional as TF

    from arl.probe.augment import Photometric

    image = torch.randint(0, 256, (5, 3, 88, 200), dtype=torch.uint8, generator=torch.Generator().manual_seed(1))
    got = Photometric(0.4, 0.3, 0.5, 0.1, 0.0, gamma=0.5)(image, torch.Generator().manual_seed(7))
    g = torch.Generator().manual_seed(7)
    factors = [1 + s * (2 * torch.rand(5, generator=g) - 1) for s in (0.4, 0.3, 0.5)] + \
              [0.1 * (2 * torch.rand(5, generator=g) - 1), 1.5 ** (2 * torch.rand(5, generator=g) - 1)]
    assert 1 / 1.5 <= float(factors[4].min()) and float(factors[4].max()) <= 1.5
    ops = (TF.adjust_brightness, TF.adjust_contrast, TF.adjust_saturation, TF.adjust_hue, TF.adjust_gamma)
    for i in range(5):
        x = image[i].float() / 255
        for op, f in zip(ops, factors):
            x = op(x, float(f[i]))
        assert torch.allclose(got[i], x, atol=1e-5), i
    assert got.dtype == torch.float32 and 0 <= float(got.min()) and float(got.max()) <= 1
    assert len({float(f) for f in factors[0]}) == 5  # a draw per image


def test_photometric_augment_comes_from_the_seed_and_nothing_at_0():
    from arl.probe.augment import Photometric

    image = torch.randint(0, 256, (4, 3, 88, 200), dtype=torch.uint8, generator=torch.Generator().manual_seed(1))
    jitter = Photometric(0.4, 0.4, 0.4, 0.05, 0.02)
    a, b, c = (jitter(image, torch.Generator().manual_seed(s)) for s in (0, 0, 1))
    assert torch.equal(a, b) and not torch.equal(a, c)
    off = Photometric(0.0, 0.0, 0.0, 0.0, 0.0)(image, torch.Generator().manual_seed(0))
    assert torch.allclose(off, image.float() / 255, atol=1e-6)


def test_standing_weights_make_each_label_independent_of_standing():
    """Hand-counted cells: moving 6 go / 2 stop, standing 1 go / 7 stop (16 frames, 4
    cells): each weight is 16 / (4 * count), and under them every cell weighs 4."""
    from arl.probe.fit import balance_weights

    aff = BinaryAffordance("stop")
    standing = torch.tensor([False] * 8 + [True] * 8)
    labels = {"stop": torch.tensor([0] * 6 + [1] * 2 + [0] * 1 + [1] * 7)}
    table = balance_weights([aff, RegressionAffordance("angle")], labels, standing, {})
    assert list(table) == ["stop"]  # a regression has no class to weigh
    assert torch.allclose(table["stop"], torch.tensor([[16 / 24, 16 / 8], [16 / 4, 16 / 28]]))
    w = table["stop"][standing.long(), labels["stop"]]
    cells = {(s, c): float(w[(standing == s) & (labels["stop"] == c)].sum()) for s in (0, 1) for c in (0, 1)}
    assert all(v == pytest.approx(4.0) for v in cells.values())


def test_standing_near_weights_make_each_label_independent_of_standing_and_range():
    """Hand-counted cells of (standing, light in range): moving far 6 go, moving near 2 go /
    2 red, standing far 2 go, standing near 1 go / 7 red (20 frames, 8 cells of which 2
    can hold nothing: red with no light in range); each weight is 20 / (8 * count), and
    under them the label says nothing of the stratum within the cells it can be in."""
    from arl.probe.fit import balance_weights, strata

    aff = BinaryAffordance("red", near_key="labels.light_distance")
    standing = torch.tensor([False] * 10 + [True] * 10)
    near = {"red": torch.tensor([False] * 6 + [True] * 4 + [False] * 2 + [True] * 8)}
    labels = {"red": torch.tensor([0] * 6 + [0, 0, 1, 1] + [0, 0] + [0] + [1] * 7)}
    table = balance_weights([aff], labels, standing, near)
    # strata 0..3: moving far, standing far, moving near, standing near
    counts = torch.tensor([[6, 0], [2, 0], [2, 2], [1, 7]], dtype=torch.float)
    assert torch.allclose(table["red"], 20 / (8 * counts.clamp(min=1)))
    cell = strata([aff], standing, near)["red"]
    assert cell.tolist() == [0] * 6 + [2] * 4 + [1] * 2 + [3] * 8
    w = table["red"][cell, labels["red"]]
    near_cells = [float(w[(cell == s) & (labels["red"] == c)].sum()) for s in (2, 3) for c in (0, 1)]
    assert near_cells == pytest.approx([2.5] * 4)


def test_the_builtin_hazards_name_their_distance_labels_as_range():
    from arl.probe.labels import near_of_batch

    hazards = [registry("affordances").get(n) for n in ("pedestrian_hazard", "vehicle_hazard", "red_light")]
    meta = {"labels": {"pedestrian_distance": None, "vehicle_distance": 14.0, "light_distance": 9.0}}
    flags = near_of_batch(hazards, [meta], ["k"], ["shard.tar"])
    assert {k: v.tolist() for k, v in flags.items()} == {
        "pedestrian_hazard": [False], "vehicle_hazard": [True], "red_light": [True]}
    with pytest.raises(DatasetError, match=r"shard.tar: sample 'k' has no label 'labels.light_distance', which "
                                           r"balance=standing_near reads"):
        near_of_batch(hazards, [{"labels": {"pedestrian_distance": None, "vehicle_distance": None}}], ["k"],
                      ["shard.tar"])


def test_balance_standing_weighs_each_frame_by_its_cell(frames_data):
    """The loss of a class affordance is the per-frame cross-entropy weighted by the
    (standing, label) cell of the true speed, whatever the heads heard (speed dropout)."""
    from arl.probe.labels import labels_of_batch

    table = {"vehicle_hazard": torch.tensor([[1.0, 2.0], [3.0, 5.0]])}
    tuner, batch = _tuner(frames_data, speed_dropout=1.0, balance=table)
    batch["speed"] = torch.tensor([0.0, 0.2, 3.0, 4.0, 0.0, 5.0, 0.1, 6.0])
    tuner.eval()
    with torch.no_grad():
        loss = tuner.training_step(batch, 0)
        out = tuner.model(batch["image"], torch.zeros_like(batch["speed"]), batch["command"])
    labels = labels_of_batch(tuner.model.affordances, batch["meta"], batch["key"], batch["url"])
    total = 0.0
    for a in tuner.model.affordances:
        if a.name in table:
            w = table[a.name][(batch["speed"] < 0.5).long(), labels[a.name].long()]
            part = (F.cross_entropy(out[a.name], labels[a.name].long(), reduction="none") * w).sum() / w.sum()
        else:
            part = a.loss(out[a.name], labels[a.name], tuner.stats[a.name])
        total = total + a.loss_weight * part
    assert float(loss) == pytest.approx(float(total), rel=1e-5)


FINETUNE_OPTIONS = {"speed_loss": ["speed_loss=0.5"], "speed_dropout": ["speed_dropout=0.5"],
                    "augment": ["augment.name=photometric", "augment.noise=0.02", "augment.gamma=0.5"],
                    "balance": ["balance=standing"], "balance_near": ["balance=standing_near"],
                    "all": ["speed_loss=0.1", "speed_dropout=0.3", "augment.name=photometric"],
                    "classes_on_image": ["inputs=classes_on_image", "speed_loss=0.1", "balance=standing_near"]}


@pytest.mark.parametrize("option", sorted(FINETUNE_OPTIONS))
def test_each_finetune_option_composes_trains_and_is_recorded(option, frames_data, tmp_path):
    from arl.probe.run import run

    ckpt = _encoder_run(tmp_path, "none", frames_data)
    out = tmp_path / "ft"
    run(_probe_cfg(out, f"encoder_ckpt={ckpt}", f"data.train={frames_data}", f"data.test={frames_data}",
                   "mode=finetune", "steps=2", "batch_size=16", *FINETUNE_OPTIONS[option]), out)
    cfg = yaml.safe_load((out / "config.yaml").read_text())
    for override in FINETUNE_OPTIONS[option]:
        key, value = override.split("=")
        section, _, name = key.rpartition(".")
        assert str((cfg[section] if section else cfg)[name]) == value
    model = AffordanceModel.load(out)  # the speed branch is training's: the driver's model is as before
    assert not any("speed_head" in k for k in model.state_dict())
    assert json.loads((out / "metrics.json").read_text()).keys() == set(FOUR)


@pytest.mark.parametrize("overrides, message", [
    (["mode=finetune", "speed_loss=-0.1"], "speed_loss: must be a number >= 0, not -0.1"),
    (["mode=finetune", "speed_dropout=1.5"], "speed_dropout: must be a number in 0..1, not 1.5"),
    (["mode=finetune", "augment.name=strong"], "augment.name: 'strong' is not one of none, photometric"),
    (["mode=finetune", "augment.hue=0.6"], "augment.hue: must be a number in 0..0.5, not 0.6"),
    (["mode=finetune", "augment.noise=-1"], "augment.noise: must be a number in 0..1, not -1"),
    (["mode=finetune", "augment.gamma=4"], "augment.gamma: must be a number in 0..3, not 4"),
    (["speed_loss=0.1"], "speed_loss: 0.1 trains only with mode=finetune, not mode=linear "
                         "(a linear probe fits cached features)"),
    (["augment.name=photometric"], "augment.name: photometric trains only with mode=finetune, not mode=linear "
                                   "(a linear probe fits cached features)"),
    (["mode=finetune", "balance=speed"], "balance: 'speed' is not one of label, standing, standing_near"),
    (["balance=standing"], "balance: standing trains only with mode=finetune, not mode=linear "
                           "(a linear probe fits cached features)"),
    (["mode=finetune", "inputs=image", "speed_dropout=0.2"],
     "speed_dropout: 0.2 needs inputs=joint; the heads of inputs=image never see the speed"),
])
def test_finetune_options_out_of_range_are_one_line(overrides, message, tmp_path):
    from arl.probe.run import check_config

    with pytest.raises(ConfigError) as err:
        check_config(_probe_cfg(tmp_path, "encoder_ckpt=E", "data.train=A", "data.test=B", *overrides))
    assert str(err.value) == message
