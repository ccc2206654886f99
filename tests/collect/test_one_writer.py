"""Issue #39, items 5, 6 and 7: one arl-collect per folder, workers that die with it, a
damaged shard redone on resume, a sensor listed once."""

import logging
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest

from arl.atomic import LOCK_NAME, WriteError, exclusive
from arl.collect.run import run
from arl.collect.spec import spec_from_config
from arl.config import ConfigError
from arl.data.check import check_dataset
from arl.data.format import DatasetError, read_manifest
from arl.testing.compose import compose_stage

from cli_helpers import run_cli

TINY = ["episodes=3", "frames_per_episode=6", "cameras=[central]", "progress=false", "workers=1"]


def test_a_second_writer_gets_one_line_naming_the_first(tmp_path):
    with exclusive(tmp_path, "arl-collect"):
        assert (tmp_path / LOCK_NAME).read_text() == f"{os.getpid()}\n"
        with pytest.raises(WriteError, match=rf"^{tmp_path}: arl-collect \(pid {os.getpid()}\) is writing here; "):
            with exclusive(tmp_path, "arl-collect"):
                pass
    assert not (tmp_path / LOCK_NAME).exists()
    with exclusive(tmp_path, "arl-collect"):  # released on exit, also by an error
        pass


def test_a_collect_into_a_held_folder_is_refused_before_it_writes(tmp_path):
    out = tmp_path / "data"
    out.mkdir()
    cfg = compose_stage("collect", f"out_dir={out}", *TINY, "seed=4")
    with exclusive(out, "arl-collect"):
        with pytest.raises(DatasetError, match=rf"^{out}: arl-collect \(pid {os.getpid()}\) is writing here"):
            run(cfg, out)
    assert sorted(p.name for p in out.iterdir()) == []  # no marker of seed=4, no shard


def test_a_sensor_listed_twice_is_one_line(tmp_path):
    cfg = compose_stage("collect", f"out_dir={tmp_path}", "cameras=[central,left,central]")
    with pytest.raises(ConfigError, match="^cameras: central listed more than once; each sensor is collected once$"):
        spec_from_config(cfg)


def _damage(path: Path, how: str) -> None:
    import tarfile

    with tarfile.open(path) as tar:
        middle = tar.getmembers()[len(tar.getmembers()) // 2]
    data = path.read_bytes()
    if how == "zeroed tail":  # a disk that lost the end: the rest reads as end-of-archive blocks
        path.write_bytes(data[:middle.offset_data + 100] + bytes(len(data) - middle.offset_data - 100))
    else:
        path.write_bytes(data[:middle.offset if how == "cut at a member" else middle.offset_data + middle.size // 2])


@pytest.mark.parametrize("how", ["cut at a member", "cut in a member", "zeroed tail"])
def test_resume_redoes_a_damaged_shard_and_keeps_the_good_ones(tmp_path, caplog, how):
    out = tmp_path / "data"
    cfg = compose_stage("collect", f"out_dir={out}", *TINY)
    run(cfg, out)
    before = {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in out.glob("*.tar")}
    (out / "manifest.json").unlink()
    damaged = out / "shard-000001.tar"
    _damage(damaged, how)
    with caplog.at_level(logging.WARNING, logger="arl.collect"):
        run(cfg, out)
    [warning] = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert warning.startswith(f"{damaged} is damaged (") and warning.endswith("; collecting it again")
    assert {p.name: p.read_bytes() for p in out.glob("*.tar")} == {n: b for n, (b, _) in before.items()}
    assert (out / "shard-000000.tar").stat().st_mtime_ns == before["shard-000000.tar"][1]  # not redone
    assert check_dataset(out) == [] and read_manifest(out)["frames"] == 18


def _children(pid: int) -> list[int]:
    out = subprocess.run(["ps", "-o", "pid=", "--ppid", str(pid)], capture_output=True, text=True).stdout
    return [int(p) for p in out.split()]


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split(") ")[1][0] != "Z"
    except FileNotFoundError:
        return False


@pytest.mark.cli
def test_concurrent_collects_one_writes_the_other_is_refused(tmp_path):
    out = tmp_path / "data"
    long = ["episodes=2", "frames_per_episode=400", *TINY[2:]]  # long enough for the second to start
    first = subprocess.Popen(["arl-collect", f"out_dir={out}", *long, "seed=0"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while time.time() < deadline and not (out / LOCK_NAME).exists() and first.poll() is None:
        time.sleep(0.02)
    second = run_cli("arl-collect", f"out_dir={out}", *long, "seed=4", check=False)
    assert first.poll() is None, "the first collect ended before the second tried"
    assert first.wait(timeout=300) == 0, first.stderr.read()
    assert second.returncode == 2
    assert second.stderr.strip().splitlines()[-1] == (
        f"error: {out}: a run (pid {first.pid}) is writing here; wait for it to end, or use another folder")
    assert read_manifest(out)["config"]["seed"] == 0 and check_dataset(out) == []
    assert "seed=0" in (out / ".hydra" / "overrides.yaml").read_text()  # the first's record, not the second's


@pytest.mark.cli
@pytest.mark.slow  # over 8 s (pytest --durations); .ci/run runs it
def test_pool_workers_die_with_a_killed_collect(tmp_path):
    out = tmp_path / "data"
    proc = subprocess.Popen(["arl-collect", f"out_dir={out}", "episodes=4", "frames_per_episode=150",
                             "cameras=[central]", "progress=false", "workers=2"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 300
    while time.time() < deadline and not list(out.glob("shard-*.tar")):  # the other worker is mid-shard
        time.sleep(0.05)
    workers = _children(proc.pid)
    assert workers and list(out.glob("shard-*.tar")), "the pool never finished a shard"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    time.sleep(0.5)
    assert [pid for pid in workers if _alive(pid)] == []
    written = sorted(p.name for p in out.iterdir())
    time.sleep(2)
    assert sorted(p.name for p in out.iterdir()) == written  # nothing goes on writing
