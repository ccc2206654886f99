"""A dataset file that may not be read is "permission denied", with its name, wherever a
dataset file is opened: arl data check, stats, subset and merge, the loader, the probe's
labels. The tests run as root, whom mode bits do not stop, so ``open`` is made to refuse
the file as the system would; one test chmods for real where it can."""

from __future__ import annotations

import builtins
import errno
import io
import os
import shutil
from pathlib import Path

import pytest

from arl.cli.main import main
from arl.data.check import check_dataset
from arl.data.datamodule import ShardDataModule
from arl.data.format import DatasetError, read_manifest
from arl.data.merge import merge_datasets
from arl.data.stats import dataset_stats
from arl.data.subset import make_subset
from arl.data.synthetic import make_dataset
from arl.probe.labels import read_labels
from arl.probe.model import affordances_by_name


@pytest.fixture(scope="module")
def source(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("perm")
    make_dataset(out, episodes=4, frames_per_episode=10, episodes_per_shard=2)
    return out


@pytest.fixture
def data(source, tmp_path) -> Path:
    return Path(shutil.copytree(source, tmp_path / "data"))


@pytest.fixture
def deny(monkeypatch):
    """``deny(path)``: from now on, opening ``path`` raises PermissionError (EACCES)."""
    denied: set[str] = set()
    real = builtins.open

    def guarded(file, *args, **kw):
        if isinstance(file, (str, os.PathLike)) and os.path.abspath(file) in denied:
            raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), os.fspath(file))
        return real(file, *args, **kw)

    monkeypatch.setattr(builtins, "open", guarded)
    monkeypatch.setattr(io, "open", guarded)
    return lambda path: denied.add(os.path.abspath(path))


def _line(fn) -> str:
    with pytest.raises(DatasetError) as info:
        fn()
    assert "\n" not in str(info.value)
    return str(info.value)


def test_an_unreadable_shard_is_named_by_every_reader(data, deny, tmp_path):
    shard = data / "shard-000001.tar"
    deny(shard)
    expected = f"{shard}: permission denied"
    assert [str(p) for p in check_dataset(data)] == [expected]
    assert _line(lambda: dataset_stats(data)) == expected
    assert _line(lambda: make_subset(data, tmp_path / "sub", fraction=0.5)) == expected
    assert _line(lambda: merge_datasets([data], tmp_path / "merged")) == expected
    assert _line(lambda: read_labels(data, affordances_by_name(["red_light"]))) == expected
    dm = ShardDataModule(str(data), batch_size=4, num_workers=0)
    dm.setup()
    assert _line(lambda: list(dm.train_dataloader())) == expected
    assert not (tmp_path / "sub").exists() and not (tmp_path / "merged").exists()


def test_arl_data_check_and_stats_say_it_in_one_line(data, deny, capsys):
    deny(data / "shard-000000.tar")
    with pytest.raises(SystemExit) as exit_:
        main(["data", "check", str(data)])
    assert exit_.value.code == 1
    assert capsys.readouterr().out.strip() == f"{data / 'shard-000000.tar'}: permission denied"
    with pytest.raises(SystemExit) as exit_:
        main(["data", "stats", str(data)])
    assert exit_.value.code == 2
    assert capsys.readouterr().err.strip() == f"error: {data / 'shard-000000.tar'}: permission denied"


def test_an_unreadable_manifest_is_named(data, deny):
    deny(data / "manifest.json")
    assert _line(lambda: read_manifest(data)) == f"{data / 'manifest.json'}: permission denied"
    assert [str(p) for p in check_dataset(data)] == [f"{data / 'manifest.json'}: permission denied"]


def test_skip_mode_counts_an_unreadable_shard_and_goes_on(data, deny):
    deny(data / "shard-000000.tar")
    dm = ShardDataModule(str(data), batch_size=2, num_workers=0, on_error="skip")
    dm.setup()
    loader = dm.train_dataloader()
    with pytest.warns(UserWarning, match="shard-000000.tar: permission denied"):
        keys = [k for b in loader for k in b["key"]]
    assert loader.stream.errors.skipped == 1 and {k[:7] for k in keys} == {"e000002", "e000003"}


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads a file of mode 000: the permission bits cannot be tested")
def test_a_shard_of_mode_000(data, tmp_path):
    shard = data / "shard-000001.tar"
    shard.chmod(0)
    try:
        assert [str(p) for p in check_dataset(data)] == [f"{shard}: permission denied"]
        assert _line(lambda: dataset_stats(data)) == f"{shard}: permission denied"
        dm = ShardDataModule(str(data), batch_size=4, num_workers=0)
        dm.setup()
        assert _line(lambda: list(dm.train_dataloader())) == f"{shard}: permission denied"
    finally:
        shard.chmod(0o644)


def test_a_loader_worker_error_is_still_one_line(data, deny, capsys):
    """Raised in a DataLoader worker process, the error comes back wrapped in the worker's
    traceback; the commands print the line it ends with."""
    from arl.cli.errors import friendly_errors

    deny(data / "shard-000001.tar")
    dm = ShardDataModule(str(data), batch_size=4, num_workers=1)
    dm.setup()
    with pytest.raises(SystemExit), friendly_errors():
        list(dm.train_dataloader())
    assert capsys.readouterr().err.splitlines() == [f"error: {data / 'shard-000001.tar'}: permission denied"]
