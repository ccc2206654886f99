"""arl-collect: deterministic, resumable, never a half-written shard under a final name."""

import json
import os
import signal
import subprocess
import time

import numpy as np
import pytest

from arl.data.datamodule import ShardDataModule
from arl.data.format import read_manifest

from cli_helpers import run_cli

pytestmark = pytest.mark.cli  # every test here runs console scripts

SMALL = ["episodes=3", "frames_per_episode=12", "cameras=[central]", "progress=false", "traffic=regular"]


def _metas(folder):
    from arl.data.scan import dataset_samples

    return dataset_samples(folder, read_manifest(folder))


def collect(out, *overrides, check=True):
    return run_cli("arl-collect", f"out_dir={out}", *SMALL, *overrides, check=check)


def shard_bytes(folder):
    return {p.name: p.read_bytes() for p in sorted(folder.glob("*.tar"))}


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("collect") / "ref"
    collect(out, "workers=1")
    return out


def test_writes_the_contract_folder(reference):
    manifest = read_manifest(reference)
    assert manifest["frames"] == sum(s["frames"] for s in manifest["shards"]) > 0
    assert manifest["episodes"] == 3 and len(manifest["shards"]) == 3
    assert manifest["sensors"] == ["central"] and manifest["fps"] == 20
    assert set(manifest["labels"]["positives"]) == {"pedestrian_hazard", "vehicle_hazard", "red_light"}
    assert manifest["config"]["policy"] == "expert" and manifest["version"] == 2
    meta = next(m for _, _, m in _metas(reference))
    assert {"lane_angle", "pose", "pedestrian_distance", "vehicle_distance", "light_state", "lane",
            "route_progress", "collision_kinds"} <= set(meta["labels"])
    assert not set(meta["labels"]) & set(meta["affordances"]) and "speed" not in meta["labels"]
    dm = ShardDataModule(str(reference), batch_size=4, num_workers=0, pairs=True, offset=2)
    dm.setup()
    batch = next(iter(dm.train_dataloader()))
    assert batch["t"]["image"].shape == (4, 3, 88, 200)


def test_same_bytes_whatever_the_worker_count(reference, tmp_path):
    out = tmp_path / "two"
    collect(out, "workers=2")
    assert shard_bytes(out) == shard_bytes(reference)
    assert json.loads((out / "manifest.json").read_text())["shards"] == read_manifest(reference)["shards"]


@pytest.mark.slow  # over 8 s (pytest --durations); .ci/run runs it
def test_killed_run_resumes_to_the_same_bytes(tmp_path):
    """Episodes long enough (about a second each) that the kill lands between shards: with
    the reference's 12 frames the whole run can end within one poll."""
    longer = ("workers=1", "frames_per_episode=200")
    reference = tmp_path / "reference"
    collect(reference, *longer)
    out = tmp_path / "killed"
    cmd = ["arl-collect", f"out_dir={out}", *SMALL, *longer]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 120
    while time.time() < deadline and not (out / "shard-000000.tar").exists():
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not (out / "manifest.json").exists()
    finals = {p.name for p in out.glob("*.tar")}
    assert "shard-000000.tar" in finals and len(finals) < 3
    collect(out, *longer)
    assert not list(out.glob(".*.tmp"))
    assert shard_bytes(out) == shard_bytes(reference)


def test_rerun_keeps_complete_shards(reference, tmp_path):
    out = tmp_path / "again"
    collect(out, "workers=1")
    first = {p.name: p.stat().st_mtime_ns for p in out.glob("*.tar")}
    (out / "manifest.json").unlink()
    (out / ".shard-000002.tar.tmp").write_bytes(b"partial")
    proc = collect(out, "workers=1")
    assert "already complete" in proc.stderr + proc.stdout
    assert {p.name: p.stat().st_mtime_ns for p in out.glob("*.tar")} == first
    assert not (out / ".shard-000002.tar.tmp").exists() and (out / "manifest.json").exists()


def test_other_config_into_the_same_folder_is_refused(reference, tmp_path):
    out = tmp_path / "mixed"
    collect(out, "workers=1", "episodes=1")
    proc = collect(out, "workers=1", "episodes=1", "seed=5", check=False)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines()[-1] == (f"error: {out}: was collected with seed=0, not 5; "
                                                    "use another out_dir, or the same config to resume")


@pytest.mark.slow  # over 8 s (pytest --durations); .ci/run runs it
def test_a_bad_value_does_not_poison_the_folder(tmp_path):
    """traffic=jammed and jpeg_quality=500 once failed in the workers, after the folder was
    marked with them, and the fixed command was then refused."""
    out = tmp_path / "data"
    for bad, line in (("traffic=jammed", "traffic: town town01 has no traffic 'jammed'; "
                                         "its presets: empty, regular, dense"),
                      ("jpeg_quality=500", "jpeg_quality: must be a whole number in 1..100, not 500")):
        proc = collect(out, "workers=1", "episodes=1", bad, check=False)
        assert proc.returncode == 2 and proc.stderr.strip().splitlines()[-1] == f"error: {line}"
        assert not (out / ".collect.json").exists()
    collect(out, "workers=1", "episodes=1")
    assert read_manifest(out)["episodes"] == 1


def test_unwritable_folder_is_one_line(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    proc = collect(blocker / "data", "episodes=1", check=False)
    assert proc.returncode == 2
    assert proc.stderr.strip() == f"error: out_dir={blocker / 'data'}: {blocker} is not a folder"


@pytest.mark.parametrize("override,needle", [("weather=foggy", "unknown weather 'foggy'"),
                                             ("policy=drunk", "policy: 'drunk' is not one of expert, random"),
                                             ("cameras=[left]", "central camera is required"),
                                             ("episods=3", "episods"),
                                             ("cameras=[central,sonar]", "cameras: unknown sensor 'sonar'; sensors: "),
                                             ("traffic=rush", "traffic: town town01 has no traffic 'rush'; "
                                                              "its presets: empty, regular, dense"),
                                             ("sensor_params={left:{fov_deg:90}}",
                                              "sensor_params.left: 'left' is not collected; cameras: central"),
                                             ("lookahead_m=0", "lookahead_m: the look-ahead distance of psi must be "
                                                               "> 0 metres, not 0")])
def test_bad_config(tmp_path, override, needle):
    proc = collect(tmp_path / "x", override, check=False)
    assert proc.returncode != 0 and needle in proc.stderr


def test_sensor_parameters_reach_the_data_and_the_loader(tmp_path):
    """A camera turned by sensor_params: the manifest keeps its spec, the loader its yaw."""
    import math

    out = tmp_path / "yawed"
    collect(out, "episodes=1", "workers=1", "cameras=[central,left]", "sensor_params={left:{yaw_deg:-15}}")
    specs = read_manifest(out)["sensor_specs"]
    assert specs["left"] == {"shape": [88, 200, 3], "dtype": "uint8", "yaw_deg": -15.0, "params": {"yaw_deg": -15}}
    assert specs["central"]["yaw_deg"] == 0.0
    assert run_cli("arl", "data", "check", str(out)).returncode == 0
    dm = ShardDataModule(str(out), batch_size=2, num_workers=0, cameras=["central", "left"], shuffle_buffer=1)
    dm.setup()
    stream = dm.train_dataloader().stream
    central, left = list(stream.worker_items(0, np.random.default_rng(0)))[:2]  # one frame's views in a row
    assert left["camera"] == "left" and central["key"] == left["key"]
    assert math.isclose(left["relative_angle"], central["relative_angle"] + math.radians(15), abs_tol=1e-6)


@pytest.mark.slow  # over 8 s (pytest --durations); .ci/run runs it
def test_parts_on_the_joblib_launcher(reference, tmp_path):
    """A cluster run is a multirun over parts; each part is a complete dataset folder."""
    out = tmp_path / "parts"
    run_cli("arl-collect", "-m", "hydra/launcher=joblib", "hydra.launcher.n_jobs=2", "part=0,1", "parts=2",
            f"out_dir={out}", *SMALL, "workers=1")
    parts = sorted(p for p in out.iterdir() if (p / "manifest.json").exists())
    assert len(parts) == 2
    names = {name: data for p in parts for name, data in shard_bytes(p).items()}
    assert names == shard_bytes(reference)  # together, exactly the single-run shards
