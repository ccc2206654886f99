"""`arl data check|stats|subset|merge|import-carla`: bad data is named, numbers are right."""

from __future__ import annotations

import io
import json
import math
import shutil
import tarfile
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from arl.cli.main import main
from arl.data.carla_import import import_carla
from arl.data.check import check_dataset
from arl.data.format import ANGLE_BINS, BINARY_AFFORDANCES, COMMANDS, DatasetError, read_manifest
from arl.data.merge import merge_datasets
from arl.data.stats import dataset_stats, table
from arl.data.subset import choose, make_subset, windows_of
from arl.data.synthetic import episode, make_dataset
from arl.data.writer import encode_jpeg, sha256_of, write_manifest, write_shard


def _cli(*args: str) -> int:
    try:
        main(list(args))
    except SystemExit as exc:
        return int(exc.code)
    return 0


def _metas(folder: Path) -> list[tuple[str, str, dict]]:
    """(shard, key, meta) read with the standard library, independent of arl's readers."""
    out = []
    for shard in read_manifest(folder)["shards"]:
        with tarfile.open(folder / shard["name"]) as tar:
            for m in tar.getmembers():
                if m.name.endswith(".meta.json"):
                    out.append((shard["name"], m.name.split(".")[0], json.load(tar.extractfile(m))))
    return out


def _rewrite(path: Path, edit) -> None:
    """Rewrite a shard member by member (``edit(name, data)`` -> (name, data) or None), and
    give the manifest the new sha256 so that only the intended damage remains."""
    with tarfile.open(path) as tar:
        members = [(m.name, tar.extractfile(m).read()) for m in tar.getmembers()]
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w", format=tarfile.USTAR_FORMAT) as tar:
        for name, data in members:
            new = edit(name, data)
            if new is not None:
                info = tarfile.TarInfo(new[0])
                info.size = len(new[1])
                tar.addfile(info, io.BytesIO(new[1]))
    path.write_bytes(buf.getvalue())
    manifest_path = path.parent / "manifest.json"
    manifest = json.loads(manifest_path.read_text())
    for shard in manifest["shards"]:
        if shard["name"] == path.name:
            shard["sha256"] = sha256_of(path)
    manifest_path.write_text(json.dumps(manifest))


def _edit_meta(key: str, change):
    def edit(name, data):
        if name != f"{key}.meta.json":
            return name, data
        meta = json.loads(data)
        change(meta)
        return name, json.dumps(meta).encode()
    return edit


def _edit_manifest(folder: Path, change) -> None:
    path = folder / "manifest.json"
    manifest = json.loads(path.read_text())
    change(manifest)
    path.write_text(json.dumps(manifest))


@pytest.fixture(scope="module")
def clean(tmp_path_factory) -> Path:
    """4 episodes x 20 frames, two per shard, central and left cameras."""
    out = tmp_path_factory.mktemp("clean")
    make_dataset(out, episodes=4, frames_per_episode=20, episodes_per_shard=2, cameras=("central", "left"))
    return out


@pytest.fixture
def damaged(clean, tmp_path) -> Path:
    return Path(shutil.copytree(clean, tmp_path / "damaged"))


def test_check_passes_a_clean_dataset(clean, capsys):
    assert check_dataset(clean) == []
    assert _cli("data", "check", str(clean)) == 0
    assert capsys.readouterr().out.strip() == "2 shards, 80 frames: ok"


def _truncate(folder):
    path = folder / "shard-000001.tar"
    path.write_bytes(path.read_bytes()[:5000])


def _drop_member(name):
    return lambda folder: _rewrite(folder / "shard-000000.tar",
                                   lambda n, d: None if n == name else (n, d))


def _meta_change(change):
    return lambda folder: _rewrite(folder / "shard-000000.tar", _edit_meta("e000001_f000003", change))


def _set(dotted, value):
    def change(meta):
        *path, last = dotted.split(".")
        for p in path:
            meta = meta[p]
        meta[last] = value
    return change


DAMAGES = {
    "truncated": (_truncate, "shard-000001.tar", "corrupt or truncated tar"),
    "wrong_sha": (lambda f: _edit_manifest(f, lambda m: m["shards"][0].update(sha256="0" * 64)),
                  "shard-000000.tar", "sha256 differs from manifest.json"),
    "missing_key": (_meta_change(lambda m: m["action"].pop("brake")),
                    "shard-000000.tar", "sample 'e000001_f000003': meta.json lacks key 'action.brake'"),
    "missing_camera": (_drop_member("e000000_f000005.left.jpg"),
                       "shard-000000.tar", "sample 'e000000_f000005': no left.jpg"),
    "steer_range": (_meta_change(_set("action.steer", 1.5)),
                    "shard-000000.tar", "sample 'e000001_f000003': action.steer = 1.5 is outside [-1, 1]"),
    "negative_speed": (_meta_change(_set("speed", -0.5)), "shard-000000.tar", "speed = -0.5 is outside [0, inf]"),
    "angle_range": (_meta_change(_set("affordances.relative_angle", 4.0)),
                    "shard-000000.tar", "affordances.relative_angle = 4.0 is outside"),
    "binary": (_meta_change(_set("affordances.red_light", 2)),
               "shard-000000.tar", "affordances.red_light = 2 is not 0 or 1"),
    "command": (_meta_change(_set("command", "reverse")), "shard-000000.tar", "command 'reverse' is not one of"),
    "time_order": (_meta_change(_set("frame", 1)), "shard-000000.tar",
                   "episode 1: frame 1 follows frame 2 (not in time order)"),
    "episode_type": (_meta_change(_set("episode", "one")), "shard-000000.tar", "episode is 'one', not an integer"),
    "not_in_manifest": (lambda f: shutil.copy(f / "shard-000000.tar", f / "extra.tar"),
                        "extra.tar", "shard is not listed in manifest.json"),
    "frame_count": (lambda f: _edit_manifest(f, lambda m: m["shards"][1].update(frames=41)),
                    "shard-000001.tar", "manifest.json says 41 frames, the shard has 40"),
    "total_frames": (lambda f: _edit_manifest(f, lambda m: m.update(frames=81)),
                     "manifest.json", "frames is 81, the shards hold 80"),
}


@pytest.mark.parametrize("damage", list(DAMAGES))
def test_check_names_each_problem(damaged, damage, capsys):
    """Each damage is reported against the file it is in, and nothing else is made up."""
    apply, file, phrase = DAMAGES[damage]
    apply(damaged)
    problems = check_dataset(damaged)
    ours = [p for p in problems if p.file == str(damaged / file) and phrase in p.problem]
    assert ours, problems
    assert len(problems) == (2 if damage == "truncated" else 1), problems  # truncated: sha256 too
    assert _cli("data", "check", str(damaged)) == 1
    assert f"{damaged / file}: " in capsys.readouterr().out


def test_check_finds_split_episodes_and_duplicate_keys(tmp_path):
    eps = [episode(e, 10, np.random.default_rng(e)) for e in range(2)]
    a, b = tmp_path / "a.tar", tmp_path / "b.tar"
    shards = [write_shard(a, [eps[0], eps[1][:5]]), write_shard(b, [eps[1][5:]])]
    write_manifest(tmp_path, shards, fps=20.0, sensors=["central"], config={}, episodes=2)
    assert [str(p) for p in check_dataset(tmp_path)] == [
        f"{b}: sample 'e000001_f000005': episode 1 is split across shards (also in {a})"]
    _rewrite(b, lambda n, d: (n.replace("e000001_f000005", "e000000_f000005"), d))
    assert any(p.file == str(b) and "'e000000_f000005': key is not unique" in p.problem
               for p in check_dataset(tmp_path))


def test_check_reports_an_unusable_manifest(tmp_path):
    (tmp_path / "manifest.json").write_text("{not json")
    [problem] = check_dataset(tmp_path)
    assert problem.file == str(tmp_path / "manifest.json") and "not valid JSON" in problem.problem


def test_stats_equal_counts_by_hand(clean, tmp_path, capsys):
    metas = [m for _, _, m in _metas(clean)]
    stats = dataset_stats(clean)
    assert stats.frames == len(metas) == 80
    assert len(stats.episodes) == 4
    assert math.isclose(stats.hours, 80 / 20 / 3600)
    for k in BINARY_AFFORDANCES:
        n = sum(m["affordances"][k] for m in metas)
        assert stats.positives()[k] == (n, 100 * n / 80)
    assert dict(stats.labels.commands) == {c: sum(m["command"] == c for m in metas) for c in COMMANDS}
    for c in COMMANDS:
        angles = [m["affordances"]["relative_angle"] for m in metas if m["command"] == c]
        by_hand = [sum(a < ANGLE_BINS[0] for a in angles)]
        by_hand += [sum(lo <= a < hi for a in angles) for lo, hi in zip(ANGLE_BINS, ANGLE_BINS[1:])]
        by_hand += [sum(a >= ANGLE_BINS[-1] for a in angles)]
        assert stats.by_command[c].angle_counts.tolist() == by_hand
    assert stats.labels.to_json() == read_manifest(clean)["labels"]  # the writer agrees
    text = table(stats)
    assert "episodes  4" in text and "hours     0.001111" in text
    png = tmp_path / "stats.png"
    assert _cli("data", "stats", str(clean), "--png", str(png)) == 0
    assert "pedestrian_hazard" in capsys.readouterr().out
    with Image.open(png) as img:
        assert img.format == "PNG" and img.size[0] > 1000


def _ks_to_normal(x: np.ndarray, sigma: float) -> float:
    x = np.sort(x)
    cdf = 0.5 * (1 + np.vectorize(math.erf)(x / (sigma * math.sqrt(2))))
    n = len(x)
    return float(max((np.arange(1, n + 1) / n - cdf).max(), (cdf - np.arange(n) / n).max()))


@pytest.fixture(scope="module")
def skewed(tmp_path_factory) -> Path:
    """Half the episodes drive with a heading offset of +0.3 rad, as if the town had many
    right bends; the rest spread around 0."""
    out = tmp_path_factory.mktemp("skewed")
    offsets = [0.3] * 8 + list(np.linspace(-0.15, 0.15, 8))
    shards = []
    for s in range(4):
        eps = []
        for e in range(4 * s, 4 * s + 4):
            frames = episode(e, 100, np.random.default_rng(e))
            for fr in frames:
                fr["meta"]["affordances"]["relative_angle"] += offsets[(5 * e) % 16]
            eps.append(frames)
        shards.append(write_shard(out / f"shard-{s:06d}.tar", eps))
    write_manifest(out, shards, fps=20.0, sensors=["central"], config={"source": "skewed"}, episodes=16)
    return out


def test_subset_is_a_deterministic_clean_fraction(skewed, tmp_path):
    before = {p.name: sha256_of(p) for p in skewed.iterdir()}
    a = make_subset(skewed, tmp_path / "a", fraction=0.1, seed=1, window=10)
    b = make_subset(skewed, tmp_path / "b", fraction=0.1, seed=1, window=10)
    make_subset(skewed, tmp_path / "c", fraction=0.1, seed=2, window=10)
    assert 160 <= a["frames"] < 170 and a["sensors"] == ["central"]
    assert a["shards"] == b["shards"]
    assert [k for _, k, _ in _metas(tmp_path / "a")] != [k for _, k, _ in _metas(tmp_path / "c")]
    assert check_dataset(tmp_path / "a") == []
    assert a["config"]["source"] == str(skewed.resolve()) and a["config"]["fraction"] == 0.1
    assert a["config"]["seed"] == 1
    source = {k: m for _, k, m in _metas(skewed)}
    assert all(source[k] == m for _, k, m in _metas(tmp_path / "a"))  # meta unchanged
    assert {p.name: sha256_of(p) for p in skewed.iterdir()} == before


def test_subset_angle_is_closer_to_gaussian_than_random_windows(skewed, tmp_path):
    m = make_subset(skewed, tmp_path / "s", fraction=0.1, seed=0, window=10)
    sigma = m["config"]["sigma"]
    picked = np.array([meta["affordances"]["relative_angle"] for _, _, meta in _metas(tmp_path / "s")])
    windows = windows_of(skewed, read_manifest(skewed), 10)
    rng = np.random.default_rng(0)
    random_ks, random_mean = [], []
    for _ in range(10):
        idx = rng.choice(len(windows), size=16, replace=False)
        angles = np.concatenate([windows[i].angles for i in idx])
        random_ks.append(_ks_to_normal(angles, sigma))
        random_mean.append(abs(angles.mean()))
    assert _ks_to_normal(picked, sigma) < 0.5 * np.mean(random_ks)
    assert abs(picked.mean()) < 0.5 * np.mean(random_mean)


def test_subset_by_hours_and_bad_requests(skewed, tmp_path):
    m = make_subset(skewed, tmp_path / "h", hours=100 / 20 / 3600, seed=0, window=25)
    assert 100 <= m["frames"] < 125
    with pytest.raises(DatasetError, match=r"fraction must be in \(0, 1\], not 2.0$"):
        make_subset(skewed, tmp_path / "x", fraction=2.0)
    with pytest.raises(DatasetError, match="a subset of 36000 frames is impossible from"):
        make_subset(skewed, tmp_path / "x", hours=0.5)
    with pytest.raises(DatasetError, match="not empty"):
        make_subset(skewed, tmp_path / "h", fraction=0.1)
    assert _cli("data", "subset", str(skewed), "--fraction", "0.1", "--out", str(skewed)) == 2


def _part(folder: Path, episodes: range, fps: float = 20.0) -> Path:
    folder.mkdir(parents=True)
    eps = [episode(e, 12, np.random.default_rng(e)) for e in episodes]
    shards = [write_shard(folder / "shard-000000.tar", eps)]
    write_manifest(folder, shards, fps=fps, sensors=["central"], config={"part": folder.name}, episodes=len(eps))
    return folder


def test_merge_links_parts_into_one_checked_dataset(tmp_path):
    parts = [_part(tmp_path / "runs" / "0", range(0, 2)), _part(tmp_path / "runs" / "1", range(2, 5))]
    before = {p: sha256_of(p) for part in parts for p in part.iterdir()}
    m = merge_datasets(parts, tmp_path / "merged")
    assert m["frames"] == 60 and m["episodes"] == 5
    assert [s["name"] for s in m["shards"]] == ["part000-shard-000000.tar", "part001-shard-000000.tar"]
    assert check_dataset(tmp_path / "merged") == []
    assert m["labels"]["positives"] == {
        k: sum(read_manifest(p)["labels"]["positives"][k] for p in parts) for k in BINARY_AFFORDANCES}
    assert [p["config"] for p in m["config"]["merged_from"]] == [{"part": "0"}, {"part": "1"}]
    assert _cli("data", "merge", str(tmp_path / "runs"), "--out", str(tmp_path / "from_parent"), "--copy") == 0
    assert read_manifest(tmp_path / "from_parent")["shards"] == m["shards"]
    assert {p: sha256_of(p) for p in before} == before


def test_merge_refuses_duplicates_and_mismatched_parts(tmp_path):
    a = _part(tmp_path / "a", range(0, 2))
    b = _part(tmp_path / "b", range(1, 3))
    with pytest.raises(DatasetError, match=r"shard-000000.tar: sample key 'e000001_f000000' is also in"):
        merge_datasets([a, b], tmp_path / "out")
    c = _part(tmp_path / "c", range(5, 6), fps=10.0)
    with pytest.raises(DatasetError, match=r"c/manifest.json: fps 10.0 differs from 20.0"):
        merge_datasets([a, c], tmp_path / "out")
    (tmp_path / "x").mkdir()
    with pytest.raises(DatasetError, match=r"^.*/x/\.\./a: the same folder as .*/a, given twice$"):
        merge_datasets([a, tmp_path / "x" / ".." / "a"], tmp_path / "out")
    assert not (tmp_path / "out").exists()


def _carla_source(root: Path, episodes: int = 2, frames: int = 3) -> Path:
    """The ARL/coiltraine layout: a central 800x600 view (red above row 65, blue from row
    460, green between) and 200x88 lateral views."""
    big = np.zeros((600, 800, 3), np.uint8)
    big[:65] = (255, 0, 0)
    big[65:460] = (0, 255, 0)
    big[460:] = (0, 0, 255)
    small = np.full((88, 200, 3), 128, np.uint8)
    for e in range(episodes):
        folder = root / f"episode_{e:05d}"
        folder.mkdir(parents=True)
        for f in range(frames):
            m = {"steer": -0.1 * f, "throttle": 0.5, "brake": 0.0, "directions": 3.0 + e,
                 "forward_speed": 4.0 + f, "relative_angle": 0.02 * f, "is_pedestrian_hazard": False,
                 "is_vehicle_hazard": f == 1, "is_red_tl_hazard": 0}
            (folder / f"measurements_{f:06d}.json").write_text(json.dumps(m))
            Image.fromarray(big).save(folder / f"rgb_central{f:06d}.png")
            for cam in ("left", "right"):
                Image.fromarray(small).save(folder / f"rgb_{cam}{f:06d}.png")
    return root


def test_import_carla_crops_and_maps_measurements(tmp_path):
    src = _carla_source(tmp_path / "src")
    m, skipped = import_carla(src, tmp_path / "out", town="town01", episodes_per_shard=2)
    assert skipped == 0 and m["frames"] == 6 and m["episodes"] == 2 and len(m["shards"]) == 1
    assert m["sensors"] == ["central", "left", "right"]
    assert check_dataset(tmp_path / "out") == []
    metas = {k: meta for _, k, meta in _metas(tmp_path / "out")}
    meta = metas["e000001_f000001"]
    assert meta["command"] == "right" and metas["e000000_f000000"]["command"] == "left"
    assert meta["speed"] == 5.0 and meta["action"] == {"steer": -0.1, "throttle": 0.5, "brake": 0.0}
    assert meta["affordances"] == {"pedestrian_hazard": 0, "vehicle_hazard": 1, "red_light": 0,
                                   "relative_angle": 0.02}  # the original's sign is arl's
    assert (meta["town"], meta["weather"], meta["policy"]) == ("town01", "unknown", "expert")
    with tarfile.open(tmp_path / "out" / "shard-000000.tar") as tar:
        img = np.asarray(Image.open(tar.extractfile("e000000_f000000.central.jpg")))
    assert img.shape == (88, 200, 3)
    assert (img[..., 1] > 200).all() and (img[..., [0, 2]] < 60).all()  # only the kept rows remain


def test_import_carla_names_a_bad_file_or_skips_it(tmp_path, capsys):
    src = _carla_source(tmp_path / "src")
    bad = src / "episode_00001" / "measurements_000001.json"
    m = json.loads(bad.read_text())
    del m["steer"]
    bad.write_text(json.dumps(m))
    before = {p: p.read_bytes() for p in src.rglob("*") if p.is_file()}
    with pytest.raises(DatasetError, match=rf"^{bad}: missing key 'steer'$"):
        import_carla(src, tmp_path / "strict")
    assert _cli("data", "import-carla", str(src), "--out", str(tmp_path / "cli")) == 2
    assert capsys.readouterr().err.strip() == f"error: {bad}: missing key 'steer'"
    assert _cli("data", "import-carla", str(src), "--out", str(tmp_path / "cli_skip"), "--skip-bad") == 0
    out, err = capsys.readouterr()
    assert err.strip() == f"warning: skipped: {bad}: missing key 'steer'" and "(1 bad frames skipped)" in out
    with pytest.warns(UserWarning, match="measurements_000001.json"):
        m, skipped = import_carla(src, tmp_path / "lenient", skip_bad=True)
    assert skipped == 1 and m["frames"] == 5 and m["config"]["skipped_frames"] == 1
    assert check_dataset(tmp_path / "lenient") == []
    assert {p: p.read_bytes() for p in src.rglob("*") if p.is_file()} == before
    bad.write_text("{broken")
    with pytest.raises(DatasetError, match=rf"^{bad}: not valid JSON"):
        import_carla(src, tmp_path / "broken")
    missing = src / "episode_00000" / "measurements_000002.json"
    missing.unlink()
    with pytest.raises(DatasetError, match=rf"^{missing}: measurement file is missing$"):
        import_carla(src, tmp_path / "missing")
    with pytest.warns(UserWarning):
        assert import_carla(src, tmp_path / "missing_lenient", skip_bad=True)[1] == 2


@pytest.fixture(scope="module")
def known(tmp_path_factory):
    """10 episodes x 20 frames with labels set by hand: pedestrian positives in episodes
    0-2 (5 frames each), vehicle positives in every episode (3 frames each), no red
    light; psi left (-0.2) on frames 0-3, right (0.3) on frames 4-5, straight otherwise."""
    out = tmp_path_factory.mktemp("known")
    eps = []
    for e in range(10):
        frames = episode(e, 20, np.random.default_rng(e))
        for f, fr in enumerate(frames):
            fr["meta"]["affordances"] = {"pedestrian_hazard": int(e < 3 and f < 5), "vehicle_hazard": int(f >= 17),
                                         "red_light": 0, "relative_angle": -0.2 if f < 4 else 0.3 if f < 6 else 0.05}
        eps.append(frames)
    shards = [write_shard(out / f"shard-{s:06d}.tar", eps[s * 5:(s + 1) * 5]) for s in range(2)]
    write_manifest(out, shards, fps=20.0, sensors=["central"], config={"source": "test"}, episodes=10)
    return out


def test_stats_count_positives_their_episodes_and_psi_regimes(known, capsys):
    stats = dataset_stats(known)
    assert {k: stats.labels.positives[k] for k in BINARY_AFFORDANCES} == {
        "pedestrian_hazard": 15, "vehicle_hazard": 30, "red_light": 0}
    assert {k: len(v) for k, v in stats.positive_episodes.items()} == {
        "pedestrian_hazard": 3, "vehicle_hazard": 10, "red_light": 0}
    assert dict(stats.regimes) == {"left": 40, "straight": 140, "right": 20}
    assert _cli("data", "stats", str(known)) == 0
    out = capsys.readouterr().out
    assert "pedestrian_hazard           15    7.50         3" in out
    assert "left                        40   20.00        10" in out and "right                       20" in out


def test_check_thresholds_name_every_shortfall(known, capsys):
    assert _cli("data", "check", str(known), "--min-positives", "20", "--min-positive-episodes", "4",
                "--min-regime-frames", "30") == 1
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines == [f"{known}: pedestrian_hazard: 15 positives, fewer than --min-positives 20",
                     f"{known}: pedestrian_hazard: positives in 3 episodes, fewer than --min-positive-episodes 4",
                     f"{known}: red_light: 0 positives, fewer than --min-positives 20",
                     f"{known}: red_light: positives in 0 episodes, fewer than --min-positive-episodes 4",
                     f"{known}: relative_angle right: 20 frames, fewer than --min-regime-frames 30"]
    assert _cli("data", "check", str(known), "--min-positives", "0", "--min-regime-frames", "20") == 0
    assert capsys.readouterr().out.strip().endswith("200 frames: ok")


def test_a_dataset_of_an_older_format_version_is_one_line_to_collect_again(clean, tmp_path, capsys):
    old = tmp_path / "old"
    shutil.copytree(clean, old)
    manifest = json.loads((old / "manifest.json").read_text())
    (old / "manifest.json").write_text(json.dumps({**manifest, "version": 1}))
    with pytest.raises(DatasetError, match=rf"^{old}: dataset format version 1 is older .* collect it again$"):
        read_manifest(old)
    assert _cli("data", "stats", str(old)) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: {old}: dataset format version 1")
    assert "collect it again" in err[0]


@pytest.fixture(scope="module")
def hazards(tmp_path_factory) -> Path:
    """100 episodes x 60 frames with hazards placed by hand: pedestrian positives on frames
    17-36 of episodes 0-9 (200, 3.3 %), vehicle on frames 5-19 of episodes 20-25 (90,
    1.5 %), red light on frames 25-54 of episodes 40-59 (600, 10 %); psi as synthesised,
    with a heading offset of +0.2 rad in a third of the episodes (many right bends)."""
    out = tmp_path_factory.mktemp("hazards")
    spans = {"pedestrian_hazard": (range(0, 10), range(17, 37)), "vehicle_hazard": (range(20, 26), range(5, 20)),
             "red_light": (range(40, 60), range(25, 55))}
    eps, jpeg = [], encode_jpeg(np.zeros((88, 200, 3), np.uint8))  # one image for all: the labels matter here
    for e in range(100):
        frames = episode(e, 60, np.random.default_rng(e), cameras=())
        for f, fr in enumerate(frames):
            fr["jpegs"] = {"central": jpeg}
            fr["meta"]["affordances"]["relative_angle"] += 0.2 * (e % 3 == 0)
            for k, (episodes, on) in spans.items():
                fr["meta"]["affordances"][k] = int(e in episodes and f in on)
        eps.append(frames)
    shards = [write_shard(out / f"shard-{s:06d}.tar", eps[4 * s:4 * s + 4]) for s in range(25)]
    write_manifest(out, shards, fps=20.0, sensors=["central"], config={"source": "hazards"}, episodes=100)
    return out


def _positives(folder: Path) -> dict[str, int]:
    return {k: sum(m["affordances"][k] for _, _, m in _metas(folder)) for k in BINARY_AFFORDANCES}


SHARE = {"pedestrian_hazard": 200 / 6000, "vehicle_hazard": 90 / 6000, "red_light": 600 / 6000}


@pytest.mark.parametrize("oversample", [1.0, 3.0])
def test_subset_keeps_the_positives_of_every_affordance(hazards, tmp_path, oversample):
    """10 %: each affordance's positives within half a window (5 frames) of their share
    of the source times ``oversample``, the manifest saying which; psi about as near a
    Gaussian as the subsets of psi alone, and nearer than random windows."""
    m = make_subset(hazards, tmp_path / "s", fraction=0.1, seed=0, window=10, oversample=oversample)
    got = _positives(tmp_path / "s")
    target = {k: round(oversample * SHARE[k] * 600) for k in BINARY_AFFORDANCES}
    assert all(abs(got[k] - target[k]) <= 5 for k in BINARY_AFFORDANCES), (got, target)
    assert m["labels"]["positives"] == got and 600 <= m["frames"] < 610
    assert m["config"]["positives"] == {
        "stratified": "in proportion" if oversample == 1 else "oversampled", "oversample": oversample,
        "target": target, "source_share": SHARE}
    sigma = m["config"]["sigma"]
    picked = np.array([meta["affordances"]["relative_angle"] for _, _, meta in _metas(tmp_path / "s")])
    windows = windows_of(hazards, read_manifest(hazards), 10)
    psi_alone = np.concatenate([w.angles for w in choose(windows, 600, sigma, seed=0)])
    rng = np.random.default_rng(0)
    random_ks = [_ks_to_normal(np.concatenate([windows[i].angles for i in rng.choice(len(windows), 60, replace=False)]),
                               sigma) for _ in range(10)]
    assert _ks_to_normal(picked, sigma) < min(_ks_to_normal(psi_alone, sigma) + 0.03, 0.5 * np.mean(random_ks))


def test_a_one_percent_subset_holds_positives_of_every_affordance(hazards, tmp_path, capsys):
    """60 frames: two pedestrian positives, one vehicle and six red-light ones in
    proportion; a window of positives is ten frames, so each lands within one window
    of its target, and none is left without positives."""
    assert _cli("data", "subset", str(hazards), "--fraction", "0.01", "--window", "10",
                "--out", str(tmp_path / "s")) == 0
    got = _positives(tmp_path / "s")
    assert all(0 < got[k] <= round(SHARE[k] * 60) + 10 for k in BINARY_AFFORDANCES), got
    config = json.loads((tmp_path / "s" / "manifest.json").read_text())["config"]
    assert config["positives"]["stratified"] == "in proportion"
    assert _cli("data", "subset", str(hazards), "--fraction", "0.01", "--oversample", "0",
                "--out", str(tmp_path / "bad")) == 2
    assert "oversample must be a factor above 0" in capsys.readouterr().err
    for size, line in ((["--fraction", "-1"], "fraction must be in (0, 1], not -1.0"),
                       (["--hours", "0"], "hours must be above 0, not 0.0")):
        assert _cli("data", "subset", str(hazards), *size, "--out", str(tmp_path / "bad")) == 2
        assert capsys.readouterr().err == f"error: {hazards}: {line}\n"
    assert not (tmp_path / "bad").exists()


@pytest.mark.parametrize("tool", ["check", "stats", "subset", "merge", "import-carla"])
def test_data_tools_show_a_progress_bar_on_stderr_when_asked(clean, tmp_path, capsys, tool):
    """--progress shows the bar, on stderr (stdout keeps the result); --no-progress, or
    no terminal (as here), none."""
    src = str(_carla_source(tmp_path / "carla")) if tool == "import-carla" else str(clean)
    args = {"check": [], "stats": [], "subset": ["--fraction", "0.5"], "merge": [], "import-carla": []}[tool]
    runs = []
    for flag in ("--progress", "--no-progress", None):
        out = ["--out", str(tmp_path / f"out{len(runs)}")] if tool in ("subset", "merge", "import-carla") else []
        assert _cli("data", tool, src, *args, *out, *([flag] if flag else [])) == 0
        runs.append(capsys.readouterr())
    unit = "episode" if tool == "import-carla" else "frame"
    assert f"{unit}/s]" in runs[0].err and "%|" in runs[0].err
    assert "%|" not in runs[0].out and runs[0].out == runs[1].out.replace("out1", "out0")
    assert runs[1].err == runs[2].err == ""
