"""arl-train as users run it: outputs, strict configs, resume, sweeps, DDP, plugins."""

import csv
from pathlib import Path

import pytest
import torch
import yaml

from arl.config import build_plugin

from cli_helpers import install_for_cli, run_cli

pytestmark = pytest.mark.cli  # every test here runs console scripts

DEBUG = ["debug=default", "data.batch_size=8"]


def train(out, data, *overrides, check=True, env=None):
    return run_cli("arl-train", f"data.train={data}", f"out_dir={out}", *DEBUG, *overrides, check=check, env=env)


def metrics(run_dir: Path) -> list[dict]:
    rows = []
    for path in sorted((run_dir / "logs").glob("version_*/metrics.csv")):
        with open(path) as fh:
            rows += list(csv.DictReader(fh))
    return rows


def test_outputs_of_a_run(frames_data, tmp_path):
    out = tmp_path / "run"
    train(out, frames_data, "trainer.max_steps=4")
    state = torch.load(out / "encoder.pt", weights_only=True)
    spec = yaml.safe_load((out / "encoder.yaml").read_text())
    assert spec["name"] == "tiny"
    encoder = build_plugin("encoders", spec)
    encoder.load_state_dict(state)  # strict: the exported keys are exactly the encoder's
    ckpt = torch.load(out / "checkpoints" / "last.ckpt", weights_only=True)
    assert ckpt["global_step"] == 4
    assert ckpt["arl_config"]["objective"]["name"] == "bc"
    cfg = yaml.safe_load((out / "config.yaml").read_text())
    assert cfg["trainer"]["max_steps"] == 4 and cfg["data"]["train"] == str(frames_data)
    steps = [int(r["step"]) for r in metrics(out) if r.get("train/loss")]
    assert steps == [0, 1, 2, 3]


@pytest.mark.parametrize("override,message", [
    ("trainer.max_stepz=3", "max_stepz"),  # Hydra's own error: no config has the key
    ("objective.speed_wieght=0.1", "speed_wieght"),
    ("data.bach_size=4", "bach_size"),
    ("trainer.max_steps=abc", "error: trainer.max_steps: must be -1 or a whole number >= 1, not 'abc'"),
    ("data.batch_size=-1", "error: data.batch_size: must be a whole number >= 1, not -1"),
])
def test_mistyped_keys_and_bad_values_are_errors(frames_data, tmp_path, override, message):
    """A bad value (issue #15, case 8: these were tracebacks, after the run folder was made)
    is arl's one line; neither leaves a run folder, not even Hydra's .hydra/ and train.log."""
    proc = train(tmp_path / "run", frames_data, override, check=False)
    assert proc.returncode != 0 and message in proc.stderr
    if message.startswith("error: "):
        assert proc.returncode == 2 and proc.stderr.strip() == message
    assert not (tmp_path / "run").exists()


def test_mistyped_key_in_an_experiment_file(frames_data, tmp_path):
    conf = tmp_path / "conf" / "experiment"
    conf.mkdir(parents=True)
    (conf / "typo.yaml").write_text("# @package _global_\ntrainer:\n  max_stpes: 3\n")
    proc = train(tmp_path / "run", frames_data, f"hydra.searchpath=[file://{tmp_path / 'conf'}]",
                 "experiment=typo", check=False)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines()[-1] == ("error: trainer.max_stpes: unknown key; "
                                                    "did you mean trainer.max_steps?")


@pytest.mark.slow  # over 8 s (pytest --durations); .ci/run runs it
def test_unknown_objective_lists_installed(frames_data, tmp_path):
    proc = train(tmp_path / "run", frames_data, "objective=bcc", check=False)
    assert proc.returncode != 0
    for name in ("bc", "inverse", "forward", "stdim", "none", "imagenet"):
        assert name in proc.stderr
    proc = train(tmp_path / "run", frames_data, "objective.name=bcc", check=False)
    from arl.registry import registry

    installed = ", ".join(registry("objectives").names())  # outside packages' too (contrib/arl-peers)
    assert f"error: unknown objective 'bcc'; installed: {installed}" in proc.stderr


def test_missing_data_folder_is_one_line(tmp_path):
    proc = train(tmp_path / "run", tmp_path / "nodata", check=False)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines()[-1] == f"error: {tmp_path / 'nodata'}: data folder does not exist"


@pytest.mark.slow  # over 8 s (pytest --durations); .ci/run runs it
def test_resume_continues_steps_and_schedule(frames_data, tmp_path):
    out = tmp_path / "run"
    sched = ["objective.lr_milestones=[6]", "callbacks.checkpoint.every_n_train_steps=4"]
    train(out, frames_data, "trainer.max_steps=4", *sched)
    first = torch.load(out / "checkpoints" / "last.ckpt", weights_only=True)
    assert first["global_step"] == 4
    train(out, frames_data, "trainer.max_steps=10", *sched)
    ckpt = torch.load(out / "checkpoints" / "last.ckpt", weights_only=True)
    assert ckpt["global_step"] == 10
    assert ckpt["lr_schedulers"][0]["last_epoch"] == 10
    assert ckpt["lr_schedulers"][0]["_last_lr"] == [pytest.approx(1e-4)]  # halved at step 6
    rows = metrics(out)
    steps = sorted(int(r["step"]) for r in rows if r.get("train/loss"))
    assert steps == list(range(10))  # no step twice, none missing
    lrs = {int(r["step"]): float(r["lr-Adam"]) for r in rows if r.get("lr-Adam")}
    assert lrs[5] == pytest.approx(2e-4) and lrs[6] == pytest.approx(1e-4) and lrs[9] == pytest.approx(1e-4)


@pytest.mark.slow  # over 8 s (pytest --durations); .ci/run runs it
def test_resume_never_refuses_an_existing_run(frames_data, tmp_path):
    out = tmp_path / "run"
    train(out, frames_data, "trainer.max_steps=2", "callbacks.checkpoint.every_n_train_steps=2")
    proc = train(out, frames_data, "trainer.max_steps=4", "resume=never", check=False)
    assert proc.returncode == 2 and "already holds a run" in proc.stderr


@pytest.mark.slow  # over 8 s (pytest --durations); .ci/run runs it
def test_baseline_objectives_export_without_data(tmp_path):
    out = tmp_path / "none"
    run_cli("arl-train", "objective=none", f"out_dir={out}", "data.train=unused", "seed=3")
    a = torch.load(out / "encoder.pt", weights_only=True)
    run_cli("arl-train", "objective=none", f"out_dir={tmp_path / 'none2'}", "data.train=unused", "seed=3")
    b = torch.load(tmp_path / "none2" / "encoder.pt", weights_only=True)
    assert all(torch.equal(a[k], b[k]) for k in a)  # seeded


@pytest.mark.slow  # over 8 s (pytest --durations); .ci/run runs it
def test_multirun_sweep(frames_data, tmp_path):
    out = tmp_path / "sweep"
    run_cli("arl-train", "-m", "objective=bc,inverse", "seed=0,1", f"data.train={frames_data}",
            f"out_dir={out}", *DEBUG, "trainer.max_steps=2")
    runs = sorted(p for p in out.iterdir() if p.is_dir() and (p / "encoder.pt").exists())
    assert len(runs) == 4
    combos = {(yaml.safe_load((r / "config.yaml").read_text())["objective"]["name"],
               yaml.safe_load((r / "config.yaml").read_text())["seed"]) for r in runs}
    assert combos == {("bc", 0), ("bc", 1), ("inverse", 0), ("inverse", 1)}


@pytest.mark.slow  # over 8 s (pytest --durations); .ci/run runs it
def test_ddp_on_two_cpu_processes(frames_data, tmp_path):
    out = tmp_path / "ddp"
    proc = train(out, frames_data, "trainer=ddp", "trainer.accelerator=cpu", "trainer.max_steps=3")
    assert "distributed_backend=gloo" in proc.stdout + proc.stderr
    assert torch.load(out / "checkpoints" / "last.ckpt", weights_only=True)["global_step"] == 3
    assert (out / "encoder.pt").exists()


@pytest.mark.slow  # over 8 s (pytest --durations); .ci/run runs it
def test_third_party_plugin_package(frames_data, tmp_path):
    """The plugin in tests/plugin_pkg trains through arl-train with no change to arl/."""
    env = install_for_cli(Path(__file__).parents[1] / "plugin_pkg", tmp_path / "site")
    listing = run_cli("arl", "plugins", "objectives", env=env).stdout
    assert "speed_prediction" in listing and "arl-example-plugin" in listing
    out = tmp_path / "run"
    train(out, frames_data, "objective=speed_prediction", "trainer.max_steps=3", env=env)
    cfg = yaml.safe_load((out / "config.yaml").read_text())
    assert cfg["objective"] == {"name": "speed_prediction", "hidden": 32, "lr": 1e-3}
    assert torch.load(out / "checkpoints" / "last.ckpt", weights_only=True)["global_step"] == 3
