"""The shard datamodule: episodes respected, every sample once, bad data named."""

import io
import json
import math
import shutil
import tarfile

import numpy as np
import pytest
import torch

from arl.data.datamodule import ShardDataModule
from arl.data.format import DatasetError, read_manifest
from arl.data.parts import assign_parts
from arl.data.pipeline import ShardStream, StreamSpec, shard_urls, steer_correction
from arl.data.synthetic import episode
from arl.data.writer import write_manifest, write_shard


def _all_batches(dm):
    dm.setup()
    return list(dm.train_dataloader())


def test_frames_batches_are_uint8_channels_last(frames_data):
    batches = _all_batches(ShardDataModule(str(frames_data), batch_size=16, num_workers=0))
    assert len(batches) == 160 // 16
    img = batches[0]["image"]
    assert img.dtype == torch.uint8 and img.shape == (16, 3, 88, 200)
    assert img.is_contiguous(memory_format=torch.channels_last)
    keys = [k for b in batches for k in b["key"]]
    assert len(keys) == len(set(keys)) == 160


def test_pairs_never_cross_episodes(three_camera_data):
    dm = ShardDataModule(str(three_camera_data), batch_size=5, num_workers=0, pairs=True, offset=5, shuffle_buffer=50)
    pairs = [(a, b) for batch in _all_batches(dm) for a, b in zip(batch["t"]["key"], batch["tk"]["key"])]
    assert pairs
    for a, b in pairs:
        ea, fa = _parse(a)
        eb, fb = _parse(b)
        assert ea == eb and fb - fa == 5
    # two episodes share a shard: every within-episode pair is there and no other
    assert len(pairs) == 3 * (30 - 5)


def _parse(key):
    e, f = key.split("_")
    return int(e[1:]), int(f[1:])


@pytest.fixture(scope="module")
def gappy(tmp_path_factory):
    """One shard: episode 0 with frames 0-11 but 3 and 7 missing, episode 1 with 0-8."""
    out = tmp_path_factory.mktemp("gappy")
    ep0 = [fr for fr in episode(0, 12, np.random.default_rng(0)) if fr["meta"]["frame"] not in (3, 7)]
    shards = [write_shard(out / "shard-000000.tar", [ep0, episode(1, 9, np.random.default_rng(1))])]
    write_manifest(out, shards, fps=20, sensors=["central"], config={}, episodes=2)
    return out


@pytest.mark.parametrize("workers,shuffle", [(1, True), (1, False), (2, True)])
def test_pairs_skip_gaps_and_episode_changes(gappy, workers, shuffle):
    """Every (t, t+2) of one episode whose frames are both there, once, and no other."""
    urls, shards = shard_urls(gappy, read_manifest(gappy))
    st = ShardStream(urls, shards, StreamSpec(pairs=True, offset=2), batch_size=1, num_workers=workers,
                     shuffle=shuffle)
    got = sorted((a["meta"]["episode"], a["meta"]["frame"], b["meta"]["frame"]) for w in range(workers)
                 for a, b in st.worker_items(w, np.random.default_rng(0)))
    ep0 = [0, 1, 2, 4, 5, 6, 8, 9, 10, 11]
    assert got == [(0, f, f + 2) for f in ep0 if f + 2 in ep0] + [(1, f, f + 2) for f in range(7)]


def test_lateral_cameras_correct_steer_and_angle(three_camera_data):
    dm = ShardDataModule(str(three_camera_data), batch_size=90, num_workers=0,
                         cameras=["central", "left", "right"], shuffle_buffer=1)
    dm.setup()
    stream = dm.train_dataloader().stream
    stream.shuffle = False
    views = list(stream.worker_items(0, np.random.default_rng(0)))
    central, left, right = views[0], views[1], views[2]
    assert central["key"] == left["key"] == right["key"]
    corr = steer_correction(central["speed"])
    assert 0 < corr <= 0.3
    assert math.isclose(left["action"][0], max(-1, min(1, central["action"][0] + corr)), abs_tol=1e-6)
    assert math.isclose(right["action"][0], max(-1, min(1, central["action"][0] - corr)), abs_tol=1e-6)
    # a camera yawed right sees the route point further left: psi drops by its yaw
    assert math.isclose(left["relative_angle"], central["relative_angle"] + math.radians(30), abs_tol=1e-6)
    assert math.isclose(right["relative_angle"], central["relative_angle"] - math.radians(30), abs_tol=1e-6)
    assert right["meta"]["affordances"]["relative_angle"] == right["relative_angle"]
    assert math.isclose(right["meta"]["labels"]["lane_angle"],
                        central["meta"]["labels"]["lane_angle"] - math.radians(30), abs_tol=1e-6)
    assert central["meta"]["labels"]["lane_angle"] == central["meta"]["affordances"]["relative_angle"]
    assert not torch.equal(torch.as_tensor(left["image"]), torch.as_tensor(central["image"]))


def test_steer_correction_original_rule():
    assert steer_correction(0.0) == 0.3  # capped
    v = 10.0
    expected = 6 * math.atan(math.radians(30) * 6 / (v * 3.6 + 0.05)) / math.pi
    assert math.isclose(steer_correction(v), expected)


def test_assign_parts_balanced_and_disjoint():
    counts = [[50], [40], [40], [30], [20], [10], [10]]
    slots = assign_parts(counts, 3)
    assert sorted(p for s in slots for p in s) == [(i, 0) for i in range(len(counts))]
    loads = [sum(counts[i][j] for i, j in s) for s in slots]
    assert max(loads) - min(loads) <= 10
    # a shard's parts go to distinct slots
    split = assign_parts([[25, 25], [20, 20], [15, 14], [5, 5]], 2)
    assert all(len({i for i, _ in s}) == len(s) == 4 for s in split)
    assert [sum([[25, 25], [20, 20], [15, 14], [5, 5]][i][j] for i, j in s) for s in split] == [65, 64]


@pytest.mark.parametrize("world,workers", [(2, 1), (2, 2), (1, 2), (1, 3)])
@pytest.mark.parametrize("pairs", [False, True])
def test_ranks_and_workers_read_each_sample_once(three_camera_data, world, workers, pairs):
    manifest = read_manifest(three_camera_data)
    urls, shards = shard_urls(three_camera_data, manifest)
    spec = StreamSpec(pairs=pairs, offset=5, cameras=("central", "left"))
    seen, made = [], []
    for rank in range(world):
        for worker in range(workers):
            st = ShardStream(urls, shards, spec, batch_size=8, rank=rank, world_size=world, num_workers=workers)
            items = list(st.worker_items(worker, np.random.default_rng(rank)))
            made.append(len(items))
            seen += [(v[0]["key"], v[1]["key"], v[0]["url"]) if pairs else (v["key"], v["meta"]["labels"]["pose"]["x"])
                     for v in items]
    assert made == st.loads  # the counts each rank plans its batches with
    expected = 2 * (3 * (30 - 5) if pairs else 90)  # two cameras
    assert len(seen) == expected and len(set(seen)) == expected // 2


# ---- bad input: one line, naming the file and the key

def _copy(src, tmp_path):
    dst = tmp_path / "data"
    shutil.copytree(src, dst)
    return dst


def _first_error(folder, **kw):
    dm = ShardDataModule(str(folder), batch_size=4, num_workers=0, **kw)
    with pytest.raises(DatasetError) as info:
        _all_batches(dm)
    msg = str(info.value)
    assert "\n" not in msg
    return msg


def test_missing_folder(tmp_path):
    assert "does not exist" in _first_error(tmp_path / "nope")


def test_empty_folder(tmp_path):
    msg = _first_error(tmp_path)
    assert str(tmp_path) in msg and "no shards and no manifest.json" in msg


def test_truncated_tar_is_named(frames_data, tmp_path):
    data = _copy(frames_data, tmp_path)
    shard = data / "shard-000001.tar"
    shard.write_bytes(shard.read_bytes()[: shard.stat().st_size // 2 + 100])
    msg = _first_error(data, shuffle_buffer=1)
    assert str(shard) in msg and "truncated" in msg


def test_corrupt_tar_is_named(frames_data, tmp_path):
    data = _copy(frames_data, tmp_path)
    shard = data / "shard-000002.tar"
    raw = bytearray(shard.read_bytes())
    raw[5 * 512: 5 * 512 + 64] = b"\xff" * 64
    shard.write_bytes(bytes(raw))
    msg = _first_error(data)
    assert str(shard) in msg and "corrupt" in msg


def test_not_a_tar(frames_data, tmp_path):
    data = _copy(frames_data, tmp_path)
    (data / "shard-000000.tar").write_bytes(b"hello" * 1000)
    assert "shard-000000.tar: corrupt or truncated tar" in _first_error(data)


def test_writer_refuses_a_frame_without_contract_key(tmp_path):
    frames = episode(0, 4, np.random.default_rng(0))
    del frames[2]["meta"]["speed"]
    with pytest.raises(DatasetError, match="s.tar: sample 'e000000_f000002': meta.json lacks key 'speed'$"):
        write_shard(tmp_path / "s.tar", [frames])
    assert not list(tmp_path.iterdir())


def test_sample_without_contract_key(tmp_path):
    shard = write_shard(tmp_path / "shard-000000.tar", [episode(0, 12, np.random.default_rng(0))])
    write_manifest(tmp_path, [shard], fps=20, sensors=["central"], config={}, episodes=1)
    _rewrite_member(tmp_path / "shard-000000.tar", "e000000_f000003.meta.json",
                    lambda meta: {**meta, "affordances": {k: v for k, v in meta["affordances"].items()
                                                          if k != "red_light"}})
    msg = _first_error(tmp_path, shuffle_buffer=1)
    assert "shard-000000.tar" in msg and "e000000_f000003" in msg and "affordances.red_light" in msg


def _rewrite_member(path, name, change):
    with tarfile.open(path) as tar:
        members = [(m, tar.extractfile(m).read()) for m in tar.getmembers()]
    with tarfile.open(path, "w", format=tarfile.USTAR_FORMAT) as tar:
        for m, data in members:
            if m.name == name:
                data = json.dumps(change(json.loads(data))).encode()
                m.size = len(data)
            tar.addfile(m, io.BytesIO(data))


def test_a_camera_the_dataset_lacks_is_named(frames_data):
    msg = _first_error(frames_data, cameras=["central", "left"])
    assert msg.endswith("has no sensor 'left' (data.cameras asks for it); its sensors: central")


def test_skip_mode_counts_and_goes_on(frames_data, tmp_path):
    data = _copy(frames_data, tmp_path)
    shard = data / "shard-000001.tar"
    shard.write_bytes(shard.read_bytes()[:20000])
    dm = ShardDataModule(str(data), batch_size=4, num_workers=0, on_error="skip")
    dm.setup()
    loader = dm.train_dataloader()
    with pytest.warns(UserWarning, match="shard-000001.tar"):
        batches = list(loader)
    assert len(batches) > 0 and loader.stream.errors.skipped == 1
    keys = {k for b in batches for k in b["key"]}
    assert any(k.startswith("e000000") for k in keys)


def test_manifest_listing_a_missing_shard(frames_data, tmp_path):
    data = _copy(frames_data, tmp_path)
    (data / "shard-000003.tar").unlink()
    assert "shard-000003.tar: shard listed in manifest.json is missing" in _first_error(data)


def test_manifest_not_json(frames_data, tmp_path):
    data = _copy(frames_data, tmp_path)
    (data / "manifest.json").write_text("{oops")
    assert "manifest.json: not valid JSON" in _first_error(data)


def test_too_few_samples_for_a_batch(frames_data):
    with pytest.raises(DatasetError, match="give no full batch of 1000"):
        _all_batches(ShardDataModule(str(frames_data), batch_size=1000, num_workers=0))


def test_writer_is_deterministic(tmp_path):
    eps = [episode(0, 5, np.random.default_rng(1))]
    a = write_shard(tmp_path / "a.tar", eps)
    b = write_shard(tmp_path / "b.tar", eps)
    assert a["sha256"] == b["sha256"]
    assert not list(tmp_path.glob(".*.tmp"))
    with tarfile.open(tmp_path / "a.tar") as tar:
        names = tar.getnames()
    assert names[:2] == ["e000000_f000000.central.jpg", "e000000_f000000.meta.json"]
    meta = json.loads(tarfile.open(tmp_path / "a.tar").extractfile(names[1]).read())
    assert meta["affordances"].keys() == {"pedestrian_hazard", "vehicle_hazard", "red_light", "relative_angle"}
    assert isinstance(meta["labels"], dict)


def test_unwritable_folder_leaves_no_partial_shard(tmp_path):
    blocker = tmp_path / "not_a_folder"
    blocker.write_text("")  # root ignores permission bits; a file in the way stops anyone
    with pytest.raises(DatasetError, match="not_a_folder/s.tar: cannot write shard"):
        write_shard(blocker / "s.tar", [episode(0, 3, np.random.default_rng(0))])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["not_a_folder"]


def test_rounds_of_open_shards_still_read_each_sample_once(three_camera_data, monkeypatch):
    """A worker with more shards than it holds open reads them a round at a time."""
    import arl.data.pipeline as pipeline

    monkeypatch.setattr(pipeline, "OPEN_SHARDS", 1)
    urls, shards = shard_urls(three_camera_data, read_manifest(three_camera_data))
    for pairs in (False, True):
        st = ShardStream(urls, shards, StreamSpec(pairs=pairs), batch_size=4)
        items = list(st.worker_items(0, np.random.default_rng(0)))
        keys = [(v[0]["key"], v[1]["key"]) if pairs else v["key"] for v in items]
        assert len(keys) == len(set(keys)) == st.loads[0] == (75 if pairs else 90)
