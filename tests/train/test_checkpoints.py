"""Checkpoints that survive a full disk, an unwritable folder, a damaged file and SIGTERM
(issue #15, cases 1-3): a failed write is one line and leaves the previous last.ckpt
intact, so that a run folder can always be resumed."""

import errno
import os
import subprocess
from pathlib import Path

import pytest
import torch

import arl.atomic
from arl.atomic import WriteError
from arl.config import ConfigError
from arl.train.checkpoints import AtomicCheckpointIO
from arl.train.run import check_config, run

from cli_helpers import run_cli
from arl.testing.compose import stage_config

QUIET = ["debug=default", "callbacks.progress.refresh_rate=0"]


def train(run_dir: Path, data: Path, steps: int, *overrides: str) -> dict:
    return run(stage_config("train", run_dir, f"data.train={data}", *QUIET, f"trainer.max_steps={steps}",
                            *overrides), run_dir)


def step_of(path: Path) -> int:
    return torch.load(path, weights_only=True)["global_step"]


def leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def logged_steps(run_dir: Path) -> list[int]:
    import csv

    steps = []
    for path in sorted((run_dir / "logs").glob("version_*/metrics.csv")):
        with open(path) as fh:
            steps += [int(r["step"]) for r in csv.DictReader(fh) if r.get("train/loss")]
    return sorted(steps)


# -- 1: a full disk -------------------------------------------------------------------

def _enospc_mid_file(real_save):
    """torch.save that writes half of the checkpoint, then finds the disk full."""

    def save(obj, fh, *args, **kwargs):
        import io

        buf = io.BytesIO()
        real_save(obj, buf)
        fh.write(buf.getvalue()[: len(buf.getvalue()) // 2])
        fh.flush()
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    return save


def test_a_full_disk_mid_checkpoint_keeps_the_last_one_and_the_folder_resumable(frames_data, tmp_path, monkeypatch):
    run_dir = tmp_path / "run"
    last = run_dir / "checkpoints" / "last.ckpt"
    train(run_dir, frames_data, 2)
    assert step_of(last) == 2
    with monkeypatch.context() as m:
        m.setattr(torch, "save", _enospc_mid_file(torch.save))
        with pytest.raises(WriteError) as err:
            train(run_dir, frames_data, 4)
    message = str(err.value)
    assert "\n" not in message and message.startswith(f"{last}: cannot write checkpoint (No space left on device)")
    assert "the same command resumes" in message
    assert step_of(last) == 2 and leftovers(last.parent) == []  # the old one whole, no temporary
    assert train(run_dir, frames_data, 4)["steps"] == 4  # the disk has room again: it resumes
    assert step_of(last) == 4


@pytest.fixture
def small_tmpfs(tmp_path):
    """A tmpfs of its own (a real file system that fills up), where the test may mount one."""
    where = tmp_path / "tmpfs"
    where.mkdir()
    proc = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=32m", "tmpfs", str(where)],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here ({proc.stderr.strip() or proc.returncode}); "
                    f"the patched ENOSPC test covers the case")
    yield where
    subprocess.run(["umount", "-l", str(where)], check=False)


def test_a_really_full_disk(frames_data, tmp_path, small_tmpfs):
    run_dir = tmp_path / "run"
    (run_dir).mkdir()
    (run_dir / "checkpoints").symlink_to(small_tmpfs)
    last = small_tmpfs / "last.ckpt"
    train(run_dir, frames_data, 2)
    size = last.stat().st_size
    stat = os.statvfs(small_tmpfs)
    filler = small_tmpfs / "filler"
    filler.write_bytes(b"\0" * (stat.f_bavail * stat.f_frsize - size // 2))  # room for half a checkpoint
    with pytest.raises(WriteError, match="No space left on device"):
        train(run_dir, frames_data, 4)
    assert step_of(last) == 2 and leftovers(small_tmpfs) == []
    filler.unlink()
    assert train(run_dir, frames_data, 4)["steps"] == 4 and step_of(last) == 4


def test_a_damaged_last_checkpoint_is_one_line_naming_it(frames_data, tmp_path):
    run_dir = tmp_path / "run"
    last = run_dir / "checkpoints" / "last.ckpt"
    train(run_dir, frames_data, 2)
    data = last.read_bytes()
    last.write_bytes(data[: len(data) // 2])  # what a full disk left before checkpoints were atomic
    with pytest.raises(ConfigError) as err:
        train(run_dir, frames_data, 4)
    assert str(err.value) == (f"{last}: cannot resume from it (truncated or corrupt: PytorchStreamReader failed "
                              f"reading zip archive: failed finding central directory); move it away to start "
                              f"this run again from step 0")
    (last.parent / "step=1.ckpt").write_bytes(data)  # an older one kept beside it is named
    with pytest.raises(ConfigError, match=r"or copy an older one over it \(step=1.ckpt\)$"):
        train(run_dir, frames_data, 4)


def test_a_file_that_is_no_checkpoint_is_refused(frames_data, tmp_path):
    run_dir = tmp_path / "run"
    (run_dir / "checkpoints").mkdir(parents=True)
    torch.save({"fc.weight": torch.zeros(1)}, run_dir / "checkpoints" / "last.ckpt")
    with pytest.raises(ConfigError, match="cannot resume from it \\(not a Lightning checkpoint\\)"):
        train(run_dir, frames_data, 2)


# -- 2: an unwritable checkpoints folder --------------------------------------------------

def _deny(folder: Path, real):
    """``real`` (os.open or open) failing as it does for a folder without write permission."""

    def opener(path, flags="r", *args, **kwargs):
        writes = flags & (os.O_WRONLY | os.O_RDWR | os.O_CREAT) if isinstance(flags, int) else \
            any(c in flags for c in "wax+")
        if writes and Path(path).resolve().is_relative_to(folder.resolve()):
            raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), str(path))
        return real(path, flags, *args, **kwargs)

    return opener


def test_an_unwritable_checkpoints_folder_fails_before_training(frames_data, tmp_path, monkeypatch):
    run_dir = tmp_path / "run"
    folder = run_dir / "checkpoints"
    folder.mkdir(parents=True)
    monkeypatch.setattr(os, "open", _deny(folder, os.open))
    with pytest.raises(WriteError) as err:
        train(run_dir, frames_data, 4)
    assert str(err.value) == f"{folder}: cannot write checkpoints there (Permission denied)"
    assert logged_steps(run_dir) == [] and not (run_dir / "encoder.pt").exists()


def test_a_checkpoint_that_cannot_be_written_later_fails_the_run(frames_data, tmp_path, monkeypatch):
    """The folder takes the probe but not the checkpoint (say, its quota is spent)."""
    run_dir = tmp_path / "run"
    last = run_dir / "checkpoints" / "last.ckpt"
    monkeypatch.setattr(arl.atomic, "open", _deny(last.parent, open), raising=False)
    with pytest.raises(WriteError) as err:
        train(run_dir, frames_data, 4, "callbacks.checkpoint.every_n_train_steps=2")
    assert str(err.value).startswith(f"{last}: cannot write checkpoint (Permission denied);")
    assert not last.exists() and not (run_dir / "encoder.pt").exists()
    assert max(logged_steps(run_dir)) < 2  # it stopped at the first save, after step 2


def test_lightnings_own_writer_is_replaced(tmp_path):
    """Lightning's TorchCheckpointIO swallows a PermissionError; ours raises it as one line."""
    io = AtomicCheckpointIO()
    target = tmp_path / "ro" / "last.ckpt"
    with pytest.MonkeyPatch.context() as m:
        m.setattr(arl.atomic, "open", _deny(target.parent, open), raising=False)
        with pytest.raises(WriteError, match="Permission denied"):
            io.save_checkpoint({"state_dict": {}}, target)
    io.save_checkpoint({"state_dict": {}, "global_step": 0}, target)
    assert torch.load(target, weights_only=True)["global_step"] == 0 and leftovers(target.parent) == []


@pytest.mark.cli
@pytest.mark.skipif(os.geteuid() == 0, reason="root ignores mode bits; the patched tests above stand in for it")
def test_a_read_only_checkpoints_folder_for_real(frames_data, tmp_path):
    run_dir = tmp_path / "run"
    folder = run_dir / "checkpoints"
    folder.mkdir(parents=True)
    folder.chmod(0o555)
    try:
        proc = run_cli("arl-train", f"data.train={frames_data}", f"out_dir={run_dir}", *QUIET,
                       "trainer.max_steps=2", check=False)
    finally:
        folder.chmod(0o755)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines()[-1] == (f"error: {folder}: cannot write checkpoints there "
                                                    "(Permission denied)")
    assert not (run_dir / "encoder.pt").exists()


# -- 3: checkpoints by time and on SIGTERM ------------------------------------------------

def _saved_steps(monkeypatch) -> list[int]:
    steps = []
    real = AtomicCheckpointIO.save_checkpoint

    def spy(self, checkpoint, path, storage_options=None):
        steps.append(checkpoint["global_step"])
        real(self, checkpoint, path, storage_options)

    monkeypatch.setattr(AtomicCheckpointIO, "save_checkpoint", spy)
    return steps


def test_checkpoints_by_time(frames_data, tmp_path, monkeypatch):
    steps = _saved_steps(monkeypatch)
    # every 60 µs: each step takes longer, so every step is saved (and the run's end once more)
    train(tmp_path / "often", frames_data, 3, "callbacks.checkpoint.every_n_train_steps=null",
          "callbacks.checkpoint.every_n_minutes=0.000001")
    assert steps == [1, 2, 3, 3]
    steps.clear()
    train(tmp_path / "never", frames_data, 3, "callbacks.checkpoint.every_n_train_steps=null",
          "callbacks.checkpoint.every_n_minutes=null")
    assert steps == [3]  # only the run's end


@pytest.mark.parametrize("key,value", [("every_n_minutes", 0), ("every_n_minutes", "abc"),
                                       ("every_n_train_steps", -5), ("every_n_train_steps", 2.5)])
def test_bad_checkpoint_intervals_are_one_line(tmp_path, key, value):
    """Checked with the config (arl.schema.train), before Hydra builds the callback."""
    with pytest.raises(ConfigError, match=f"^callbacks.checkpoint.{key}: must be"):
        check_config(stage_config("train", tmp_path, "data.train=DATA", f"callbacks.checkpoint.{key}={value}"))


def test_the_default_checkpoints_every_10_minutes():
    from arl.testing.compose import compose_stage

    cfg = compose_stage("train")
    assert cfg.callbacks.checkpoint.every_n_minutes == 10
    assert cfg.callbacks.checkpoint.every_n_train_steps == 1000


@pytest.mark.cli
def test_sigterm_mid_training_saves_and_the_rerun_resumes_from_there(frames_data, tmp_path):
    """SIGTERM to the whole process group (loader workers too, as SLURM sends it) at step 3."""
    run_dir = tmp_path / "run"
    last = run_dir / "checkpoints" / "last.ckpt"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(Path(__file__).parent), os.environ.get("PYTHONPATH", "")])}
    # debug=default saves every 5 steps: the checkpoint at step 3 can only come from SIGTERM
    proc = subprocess.run(["arl-train", f"data.train={frames_data}", f"out_dir={run_dir}", *QUIET,
                           "trainer.max_steps=8", "data.num_workers=2",
                           "+callbacks.sigterm._target_=sigterm_callback.SigtermAt", "+callbacks.sigterm.step=3",
                           "+callbacks.sigterm.group=true"],
                          env=env, capture_output=True, text=True, timeout=600, start_new_session=True)
    assert proc.returncode == 143, proc.stderr[-2000:]
    assert proc.stderr.strip().splitlines()[-1] == (
        f"stopped: SIGTERM at step 3; {last} holds it: the same command resumes from there")
    assert step_of(last) == 3 and not (run_dir / "encoder.pt").exists()
    assert train(run_dir, frames_data, 8, "data.num_workers=2")["steps"] == 8  # rerun (in-process: quicker)
    assert step_of(last) == 8 and (run_dir / "encoder.pt").exists()
    assert logged_steps(run_dir) == list(range(8))  # from step 3 on, not from zero; none twice
