"""Bad input is one line naming the key, value or file, before anything is written
(issue #39, item 7: these were Lightning's traceback, Hydra's "Error in call to target",
Hydra's OSError leaving a 0-byte .hydra/config.yaml, a raw [Errno 2], 8 lines of torch)."""

from __future__ import annotations

import errno
import os
import sys
from pathlib import Path

import pytest
import torch

from arl.cli.errors import check_run_folder, one_line
from arl.config import ConfigError, build_plugin
from arl.nn.load import load_encoder
from arl.testing.compose import stage_config
from arl.train.export import save_encoder
from arl.train.run import check_config

from cli_helpers import run_cli


@pytest.mark.parametrize("override,message", [
    ("trainer.max_steps=-5", "trainer.max_steps: must be -1 or a whole number >= 1, not -5"),
    ("trainer.max_steps=0", "trainer.max_steps: must be -1 or a whole number >= 1, not 0"),
    ("trainer.max_epochs=-2", "trainer.max_epochs: must be -1 or a whole number >= 1, not -2"),
    ("+trainer.accumulate_grad_batches=0", "trainer.accumulate_grad_batches: must be a whole number >= 1, not 0"),
    ("+trainer.gradient_clip_val=-1.0", "trainer.gradient_clip_val: must be a number >= 0 or null, not -1.0"),
    ("callbacks.checkpoint.every_n_train_steps=0",
     "callbacks.checkpoint.every_n_train_steps: must be a whole number >= 1 or null, not 0"),
    ("callbacks.checkpoint.every_n_train_steps=2.5",
     "callbacks.checkpoint.every_n_train_steps: must be a whole number or null, not 2.5"),
    ("callbacks.checkpoint.every_n_minutes=0", "callbacks.checkpoint.every_n_minutes: must be a number > 0 or null, "
                                               "not 0"),
    ("callbacks.checkpoint.every_n_minutes=abc", "callbacks.checkpoint.every_n_minutes: must be a number or null, "
                                                 "not 'abc'"),
])
def test_out_of_range_trainer_and_callback_values(tmp_path, override, message):
    with pytest.raises(ConfigError) as info:
        check_config(stage_config("train", tmp_path, "data.train=DATA", override))
    assert str(info.value) == message


def test_trainer_ranges_take_what_lightning_means_by_no_limit(tmp_path):
    check_config(stage_config("train", tmp_path, "data.train=DATA", "trainer.max_steps=-1", "trainer.max_epochs=null",
                               "callbacks.checkpoint.every_n_train_steps=null"))


@pytest.mark.cli
@pytest.mark.parametrize("mode,override,message", [
    ("run", "trainer.max_steps=-5", "error: trainer.max_steps: must be -1 or a whole number >= 1, not -5"),
    ("multirun", "callbacks.checkpoint.every_n_train_steps=0",
     "error: callbacks.checkpoint.every_n_train_steps: must be a whole number >= 1 or null, not 0"),
])
def test_the_command_line_gets_one_line_and_no_run_folder(frames_data, tmp_path, mode, override, message):
    """Nor the folders above it that the run made (Hydra's sweep folder and its multirun.yaml
    among them), and none that were there before."""
    (tmp_path / "runs").mkdir()
    flags = ["-m"] if mode == "multirun" else []
    proc = run_cli("arl-train", *flags, f"data.train={frames_data}", f"out_dir={tmp_path / 'runs/train/a/run'}",
                   override, check=False)
    assert proc.returncode == 2 and proc.stderr.strip() == message
    assert [p.name for p in tmp_path.iterdir()] == ["runs"]
    assert not any((tmp_path / "runs").iterdir())


@pytest.mark.cli
@pytest.mark.parametrize("flags,override", [([], "objective=bogus"), (["-m"], "objective=bc,bogus")])
def test_an_option_no_group_has_is_one_line_listing_the_options_and_leaves_no_folder(tmp_path, flags, override):
    """Hydra's own message is 15 lines (the options one per line, its config search path)
    and exit status 1; a sweep's folder, which Hydra makes before it composes the jobs, goes."""
    from arl.testing.compose import group_options

    proc = run_cli("arl-train", *flags, "data.train=DATA", f"out_dir={tmp_path / 'runs/a'}", override, check=False)
    assert proc.returncode == 2
    assert proc.stderr == f"error: objective: 'bogus' is not one of {', '.join(sorted(group_options('objective')))}\n"
    assert list(tmp_path.iterdir()) == []


@pytest.mark.cli
def test_an_override_hydra_cannot_parse_is_one_line_naming_it_and_hydra_full_error_keeps_the_traceback():
    proc = run_cli("arl-drive", "weather=[train", check=False)
    assert proc.returncode == 2 and proc.stderr.startswith("error: weather=[train: ") and proc.stderr.count("\n") == 1
    full = run_cli("arl-drive", "weather=[train", env={"HYDRA_FULL_ERROR": "1"}, check=False)
    assert full.returncode == 1 and "Traceback (most recent call last)" in full.stderr


@pytest.mark.cli
def test_a_model_found_missing_after_the_config_is_written_leaves_no_folder(tmp_path):
    """The driving workers build the agent, so its model file is looked at once the stage
    has written its config.yaml: that goes with the folder."""
    run = tmp_path / "runs" / "drive"
    proc = run_cli("arl-drive", "affordances=model", f"model_ckpt={tmp_path / 'nope'}", "workers=1", "routes=1",
                   f"out_dir={run}", check=False)
    assert proc.returncode == 2 and proc.stderr.startswith(f"error: {tmp_path / 'nope'}: not an arl-probe run")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("argv,line", [
    (["attention", "--encoders", "E", "--data", "D", "--frames", "0"],
     "error: arl attention: argument --frames: must be a whole number >= 1, not '0' (--help shows the usage)"),
    (["data", "synth", "OUT", "--episodes", "0"],
     "error: arl data synth: argument --episodes: must be a whole number >= 1, not '0' (--help shows the usage)"),
    (["data"], "error: arl data: needs a command: synth, check, stats, subset, merge, import-carla "
               "(--help shows the usage)"),
    (["data", "stats", "D", "--bogus"], "error: arl: unrecognized arguments: --bogus (--help shows the usage)"),
])
def test_a_command_line_argparse_refuses_is_one_line(argv, line, capsys, tmp_path):
    from arl.cli.main import main

    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2 and capsys.readouterr().err == line + "\n"


def test_a_constructor_refusing_its_values_is_one_line_naming_the_section(frames_data, tmp_path):
    """One that only its constructor judges (the routes of the driving callback), before config.yaml."""
    from arl.train.run import run

    cfg = stage_config("train", tmp_path / "run", f"data.train={frames_data}", "callbacks=driving",
                       "callbacks.driving.routes=99")
    with pytest.raises(ConfigError) as info:
        run(cfg, tmp_path / "run")
    assert str(info.value) == "callbacks.driving: routes: must be 1..25, not 99"
    assert not (tmp_path / "run" / "config.yaml").exists()


def test_a_full_disk_when_hydra_saves_the_config(tmp_path, monkeypatch, capsys):
    """The collect of the issue: Hydra's .hydra/ is written by arl.cli.app.RunFolder, whole or not at all."""
    from arl.cli.collect import main

    real = Path.write_bytes

    def full(self, data):
        if self.parent.name == ".hydra":
            real(self, data[:10])
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(self, data)

    monkeypatch.setattr(Path, "write_bytes", full)
    out = tmp_path / "data"
    monkeypatch.setattr(sys, "argv", ["arl-collect", "episodes=1", "frames_per_episode=2", f"out_dir={out}"])
    with pytest.raises(SystemExit) as info:
        main()
    assert info.value.code == 2
    assert capsys.readouterr().err.strip() == f"error: {out}/.hydra/config.yaml: cannot write (No space left on device)"
    assert not out.exists()


def test_a_default_run_folder_in_an_unwritable_folder(tmp_path, monkeypatch, capsys):
    """No out_dir, a working folder that is not writable: one line, as for a given out_dir."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(os, "access", lambda path, mode: Path(path) != tmp_path)
    with pytest.raises(SystemExit) as info:
        check_run_folder("runs/train/2026-01-01_00-00-00")
    assert info.value.code == 2
    assert capsys.readouterr().err.strip() == (
        f"error: out_dir={tmp_path}/runs/train/2026-01-01_00-00-00: {tmp_path} is not writable")


def test_an_os_error_is_one_line_naming_the_file():
    exc = FileNotFoundError(errno.ENOENT, os.strerror(errno.ENOENT), "/data/manifest.json")
    assert one_line(exc) == "/data/manifest.json: no such file or directory"


@pytest.mark.cli
@pytest.mark.slow  # over 8 s (pytest --durations); .ci/run runs it
def test_probe_on_a_folder_without_a_manifest(tmp_path):
    run_cli("arl-train", "objective=none", f"out_dir={tmp_path / 'enc'}")
    empty = tmp_path / "empty"
    empty.mkdir()
    proc = run_cli("arl-probe", f"encoder_ckpt={tmp_path / 'enc' / 'encoder.pt'}", f"data.train={empty}",
                   f"data.test={empty}", f"out_dir={tmp_path / 'probe'}", check=False)
    assert proc.returncode == 2
    assert proc.stderr.strip() == (
        f"error: {empty}: no shards and no manifest.json (is this an arl-collect output folder?)")
    assert not (tmp_path / "probe").exists()


class _Payload:
    def __reduce__(self):
        return (os.system, ("touch PWNED",))


def test_a_malicious_encoder_is_refused_in_one_line(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    spec = {"name": "tiny"}
    save_encoder(build_plugin("encoders", spec), spec, tmp_path)
    with open(tmp_path / "encoder.pt", "wb") as fh:
        torch.save({"weight": _Payload()}, fh)
    with pytest.raises(ConfigError) as info:
        load_encoder(tmp_path / "encoder.pt")
    message = str(info.value)
    assert "\n" not in message and "posix.system" in message
    assert message.startswith(f"{tmp_path / 'encoder.pt'}: not a weights file that torch.load(weights_only=True) reads")
    assert not (tmp_path / "PWNED").exists()


@pytest.mark.parametrize("module,args,line", [
    ("train", ["data.train=DATA", "data.batch_size=-1"], "data.batch_size: must be a whole number >= 1, not -1"),
    ("train", ["trainer.max_steps=0"], "trainer.max_steps: must be -1 or a whole number >= 1, not 0"),
    ("train", ["callbacks.checkpoint.every_n_minutes=0"],
     "callbacks.checkpoint.every_n_minutes: must be a number > 0 or null, not 0"),
    ("probe", ["encoder_ckpt=RUN/encoder.pt", "data.train=L", "data.test=T", "mode=linear", "speed_dropout=0.5"],
     "speed_dropout: 0.5 trains only with mode=finetune, not mode=linear (a linear probe fits cached features)"),
    ("probe", ["steps=0"], "encoder_ckpt: is not set"),
    ("drive", ["routes=abc"], "routes: must be a whole number, not 'abc'"),
    ("collect", ["jpeg_quality=high"], "jpeg_quality: must be a whole number in 1..100, not 'high'"),
    ("report", ["runs=RUNS", "kind=table"], "kind: 'table' is not one of auto, probe, drive, loss"),
    ("experiment", ["scale.routes=0"], "scale.routes: must be a whole number in 1..25, not 0"),
])
def test_a_bad_value_is_refused_before_torch_loads(tmp_path, module, args, line):
    """Each stage checks its schema before it imports its run module: the line in about a
    second, not after torch's and Lightning's imports."""
    import subprocess

    code = (f"import atexit, sys; sys.argv = ['arl-{module}', *{args!r}, 'hydra.run.dir={tmp_path}/run']; "
            "atexit.register(lambda: print('torch loaded:', 'torch' in sys.modules, file=sys.stderr)); "
            f"from arl.cli.{module} import main; main()")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode != 0 and line in done.stderr and "torch loaded: False" in done.stderr, done.stderr
