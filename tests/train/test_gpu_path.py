"""The GPU code path, kept working on CPUs: trainer=gpu composing, bf16 autocast through the
objectives, channels-last into the encoders, JPEG bytes decoded where the model runs,
persistent workers, the auto loader settings, torch.compile's option."""

import csv
import io
import math
import shutil
import tarfile
from pathlib import Path

import lightning as L
import pytest
import torch

from arl.config import ConfigError, build_plugin, to_kwargs
from arl.data import datamodule
from arl.data.datamodule import ShardDataModule, auto_workers
from arl.data.format import DatasetError
from arl.data.jpeg import decode_batch
from arl.nn.compile import compile_encoder, compile_mode
from arl.registry import registry

from cli_helpers import run_cli
from arl.testing.compose import compose_stage, stage_config

ENCODERS = registry("encoders").names()


def test_gpu_trainer_config_composes_for_training_and_probing(tmp_path):
    from arl.probe.run import check_config as check_probe
    from arl.train.run import check_config

    cfg = stage_config("train", tmp_path, "trainer=gpu", "encoder=resnet34", "data.train=DATA", "compile=true")
    check_config(cfg)  # every key is one that something reads
    t = to_kwargs(cfg.trainer)
    assert (t["accelerator"], t["precision"], t["benchmark"]) == ("gpu", "bf16-mixed", True)
    assert (cfg.data.num_workers, cfg.data.pin_memory, cfg.data.decode) == ("auto", "auto", "workers")
    assert compile_mode(cfg.compile) == "default"
    paper = compose_stage("reproduce", "scale=paper").scale
    assert paper.trainer == "gpu" and paper.encoder == "resnet34" and paper.batch_size == 120
    probe = stage_config("probe", tmp_path, f"trainer={paper.trainer}", "encoder_ckpt=x", "data.train=a", "data.test=b")
    assert check_probe(probe).trainer.precision == "bf16-mixed"


def _metrics(run_dir: Path) -> list[float]:
    with open(run_dir / "logs" / "version_0" / "metrics.csv") as fh:
        return [float(r["train/loss"]) for r in csv.DictReader(fh) if r.get("train/loss")]


@pytest.mark.cli
@pytest.mark.parametrize("objective,decode", [("bc", "workers"), ("inverse", "device")])
@pytest.mark.slow  # over 8 s (pytest --durations); .ci/run runs it
def test_arl_train_in_bf16_on_cpu(frames_data, tmp_path, objective, decode):
    out = tmp_path / "run"
    run_cli("arl-train", f"data.train={frames_data}", f"out_dir={out}", "debug=default", "data.batch_size=8",
            f"objective={objective}", "trainer.precision=bf16-mixed", f"data.decode={decode}", "trainer.max_steps=3")
    losses = _metrics(out)
    assert len(losses) == 3 and all(math.isfinite(x) for x in losses)
    assert torch.load(out / "checkpoints" / "last.ckpt", weights_only=True)["global_step"] == 3


class FirstConv(L.Callback):
    """Records what the encoder's first convolution receives and returns."""

    def __init__(self):
        self.seen = []

    def on_fit_start(self, trainer, pl_module):
        conv = next(m for m in pl_module.encoder.modules() if isinstance(m, torch.nn.Conv2d))
        self.weight_channels_last = conv.weight.is_contiguous(memory_format=torch.channels_last)
        conv.register_forward_hook(lambda m, args, out: self.seen.append(
            (args[0].is_contiguous(memory_format=torch.channels_last), args[0].dtype, out.dtype)))


@pytest.mark.parametrize("decode", ["workers", "device"])
@pytest.mark.parametrize("encoder", ENCODERS)
def test_encoders_get_channels_last_inputs_under_bf16(frames_data, tmp_path, encoder, decode):
    torch.manual_seed(0)
    objective = build_plugin("objectives", {"name": "bc"}, build_plugin("encoders", {"name": encoder}))
    probe = FirstConv()
    trainer = L.Trainer(accelerator="cpu", precision="bf16-mixed", max_steps=2, logger=False, callbacks=[probe],
                        enable_checkpointing=False, enable_progress_bar=False, enable_model_summary=False,
                        default_root_dir=str(tmp_path))
    trainer.fit(objective, datamodule=ShardDataModule(str(frames_data), batch_size=2, shuffle_buffer=4,
                                                      decode=decode))
    assert probe.weight_channels_last
    assert probe.seen and all(cl for cl, _, _ in probe.seen), "an input reached the encoder not channels-last"
    assert {out for _, _, out in probe.seen} == {torch.bfloat16}


@pytest.mark.parametrize("pairs", [False, True])
def test_jpeg_bytes_decode_to_the_workers_pixels(three_camera_data, pairs):
    cams = ["central", "left", "right"]

    def batches(decode):
        dm = ShardDataModule(str(three_camera_data), batch_size=6, pairs=pairs, cameras=cams, shuffle_buffer=20,
                             decode=decode)
        dm.setup()
        return list(dm.train_dataloader())

    pixels, raw = batches("workers"), batches("device")
    assert len(pixels) == len(raw) > 0
    assert "image" not in (raw[0]["t"] if pairs else raw[0]) and "jpeg" in (raw[0]["t"] if pairs else raw[0])
    for a, b in zip(pixels, raw):
        b = decode_batch(b, "cpu")
        for view in (("t", "tk") if pairs else (None,)):
            va, vb = (a[view], b[view]) if view else (a, b)
            assert va["key"] == vb["key"]
            assert vb["image"].dtype == torch.uint8 and vb["image"].shape == va["image"].shape
            assert torch.equal(va["image"], vb["image"])
            assert torch.equal(va["action"], vb["action"])


def _damage_jpeg(data_dir: Path, shard: str, member: str) -> None:
    """Keeps the JPEG's header (so the workers' check passes) and ruins its data."""
    path = data_dir / shard
    with tarfile.open(path) as tar:
        members = [(m, tar.extractfile(m).read()) for m in tar.getmembers()]
    with tarfile.open(path, "w", format=tarfile.USTAR_FORMAT) as tar:
        for m, data in members:
            if m.name == member:
                data = data[:len(data) // 2]
                m.size = len(data)
            tar.addfile(m, io.BytesIO(data))


def test_a_damaged_jpeg_is_named_or_skipped_on_the_device(frames_data, tmp_path):
    data = tmp_path / "data"
    shutil.copytree(frames_data, data)
    _damage_jpeg(data, "shard-000001.tar", "e000001_f000007.central.jpg")

    def all_keys(on_error):
        dm = ShardDataModule(str(data), batch_size=8, shuffle_buffer=1, decode="device", on_error=on_error)
        dm.setup()
        return [k for b in dm.train_dataloader() for k in decode_batch(b, "cpu", on_error)["key"]]

    with pytest.raises(DatasetError,
                       match=r"shard-000001.tar: sample 'e000001_f000007': an image is not a readable JPEG"):
        all_keys("raise")
    with pytest.warns(UserWarning, match="e000001_f000007"):
        keys = all_keys("skip")
    assert "e000001_f000007" not in keys and len(keys) == 159


def test_persistent_workers_see_each_epoch(frames_data):
    """Epoch e of a loader whose workers persist is epoch e of a fresh loader."""
    def loader(epoch=0):
        dm = ShardDataModule(str(frames_data), batch_size=10, num_workers=2, shuffle_buffer=30)
        dm.setup()
        it = dm.train_dataloader()
        it.load_state_dict({"epoch": epoch})
        return dm, it

    dm, persistent = loader()
    epochs = [[k for b in persistent for k in b["key"]] for _ in range(3)]
    assert persistent._loader is not None and persistent._loader.persistent_workers
    dm.teardown("fit")  # the workers go when fitting ends
    assert persistent._loader is None
    assert epochs[0] != epochs[1] != epochs[2] and sorted(epochs[0]) == sorted(epochs[2])
    for e in (1, 2):
        assert [k for b in loader(e)[1] for k in b["key"]] == epochs[e]


def test_auto_loader_settings(frames_data, monkeypatch):
    assert auto_workers(on_gpu=False) == datamodule.AUTO_WORKERS_CPU
    monkeypatch.setattr(datamodule.os, "sched_getaffinity", lambda pid: set(range(16)), raising=False)
    assert auto_workers(on_gpu=True) == 12 and auto_workers(on_gpu=True, ranks=2) == 7
    monkeypatch.setattr(datamodule.os, "sched_getaffinity", lambda pid: {0}, raising=False)
    assert auto_workers(on_gpu=True) == 1
    dm = ShardDataModule(str(frames_data), num_workers="auto", pin_memory="auto")
    assert dm.num_workers == auto_workers(torch.cuda.is_available())  # no trainer yet: by what this machine has
    assert dm.pin_memory == torch.cuda.is_available()
    for kw, needle in (({"num_workers": "many"}, "data.num_workers"), ({"pin_memory": "yes"}, "data.pin_memory"),
                       ({"decode": "gpu"}, "data.decode must be one of workers, device, not 'gpu'")):
        with pytest.raises(DatasetError, match=needle):
            ShardDataModule(str(frames_data), **kw)


def test_compile_option_wraps_the_trunk_and_leaves_the_weights():
    assert [compile_mode(v) for v in (False, None, True, "max-autotune")] == [None, None, "default", "max-autotune"]
    with pytest.raises(ConfigError, match="compile: 'fast' is not one of false, true, default"):
        compile_mode("fast")
    encoder = build_plugin("encoders", {"name": "tiny"})
    keys = list(encoder.state_dict())
    compile_encoder(encoder, "default")
    first = encoder.feature_maps
    compile_encoder(encoder, "default")  # once only
    assert encoder.feature_maps is first and "feature_maps" in encoder.__dict__
    assert list(encoder.state_dict()) == keys


@pytest.mark.cli
def test_mistyped_compile_is_one_line(frames_data, tmp_path):
    proc = run_cli("arl-train", f"data.train={frames_data}", f"out_dir={tmp_path / 'run'}", "debug=default",
                   "compile=fast", check=False)
    assert proc.returncode == 2 and proc.stderr.strip().splitlines()[-1].startswith("error: compile: 'fast'")


@pytest.mark.slow
@pytest.mark.cli
def test_arl_train_compiled_on_cpu(frames_data, tmp_path):
    out = tmp_path / "run"
    # inductor's kernel cache in /tmp is shared by every process on the machine: a truncated
    # entry left there by another run fails this one ("file too short"), so it gets its own
    inductor = {"TORCHINDUCTOR_CACHE_DIR": str(tmp_path / "inductor"), "TORCHINDUCTOR_COMPILE_THREADS": "1"}
    run_cli("arl-train", f"data.train={frames_data}", f"out_dir={out}", "debug=default", "data.batch_size=8",
            "compile=true", "trainer.max_steps=3", env=inductor)
    losses = _metrics(out)
    assert len(losses) == 3 and all(math.isfinite(x) for x in losses)
    state = torch.load(out / "encoder.pt", weights_only=True)
    build_plugin("encoders", {"name": "tiny"}).load_state_dict(state)  # the export is unchanged by compiling


@pytest.mark.slow
@pytest.mark.cli
def test_ddp_gloo_bf16_pairs_jpeg_bytes_across_epochs(frames_data, tmp_path):
    """Two gloo ranks with a loader worker each, bf16, pairs decoded from JPEG bytes, and
    more steps than an epoch has: the persistent workers carry both ranks into epoch 2
    with equal batch counts (a rank short of batches would hang the other)."""
    out = tmp_path / "ddp"
    proc = run_cli("arl-train", f"data.train={frames_data}", f"out_dir={out}", "trainer=ddp", "trainer.accelerator=cpu",
                   "trainer.precision=bf16-mixed", "objective=inverse", "data.decode=device", "data.num_workers=1",
                   "data.batch_size=8", "data.shuffle_buffer=16", "trainer.max_steps=12", "trainer.log_every_n_steps=1")
    assert "distributed_backend=gloo" in proc.stdout + proc.stderr
    ckpt = torch.load(out / "checkpoints" / "last.ckpt", weights_only=True)
    assert ckpt["global_step"] == 12 and ckpt["loops"]["fit_loop"]["epoch_progress"]["current"]["completed"] >= 1
    losses = _metrics(out)
    assert len(losses) == 12 and all(math.isfinite(x) for x in losses)
