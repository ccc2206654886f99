"""arl-probe: affordances from a frozen (linear) or fine-tuned pre-trained encoder.

Writes the contract's ``metrics.json`` and ``predictions.csv``, the affordance model
(for the driving agent), ``probe.json`` (what was probed: the row of the report) and
the composed config.
"""

from __future__ import annotations

import csv
import json
import logging
import math
from dataclasses import asdict
from pathlib import Path

import lightning as L
import torch
import yaml
from omegaconf import DictConfig, OmegaConf

from arl.config import ConfigError
from arl.data.datamodule import ShardDataModule
from arl.data.format import read_manifest
from arl.nn.load import encoder_spec, load_encoder
from arl.probe.features import cached_features
from arl.probe.augment import build_augment
from arl.probe.fit import (FineTuner, fit_linear, fit_statistics, predict_stream,
                           balance_weights)
from arl.probe.labels import read_labels_for_balance
from arl.probe.model import AffordanceModel, affordances_by_name
from arl.registry import registry
from arl.report.table import metric_values
from arl.schema.probe import Probe
from arl.schema.typed import typed
from arl.train.checkpoints import last_checkpoint
from arl.train.trainer import build_trainer, check_trainer_config, resume_checkpoint

log = logging.getLogger("arl.probe")



def describe_encoder(encoder_ckpt: str | Path) -> dict:
    """What pre-trained the encoder, from its run folder: the row name in the report."""
    run = Path(encoder_ckpt).parent
    info = {"encoder": encoder_spec(encoder_ckpt)["name"], "objective": "unknown", "policy": None}
    cfg_path = run / "config.yaml"
    if cfg_path.exists():
        cfg = yaml.safe_load(cfg_path.read_text()) or {}
        info["objective"] = (cfg.get("objective") or {}).get("name", "unknown")
        train = (cfg.get("data") or {}).get("train")
        if info["objective"] not in ("none", "imagenet") and train and Path(train, "manifest.json").exists():
            info["policy"] = read_manifest(train).get("config", {}).get("policy")
    info["label"] = info["objective"] + (" random" if info["policy"] == "random" else "")
    return info


def evaluate(affordances, outputs: dict, labels: dict) -> tuple[dict, dict]:
    preds = {a.name: a.predict(outputs[a.name]) for a in affordances}
    metrics = {a.name: a.metrics(labels[a.name], preds[a.name]) for a in affordances}
    for a in affordances:
        check_columns(a, metrics[a.name])
    return metrics, preds


def check_columns(affordance, metrics: dict) -> None:
    """Every number an affordance measures has a column in the report."""
    declared = {c.key for c in affordance.columns()}
    for path, value in metric_values(metrics).items():
        if path not in declared:
            reg = registry("affordances")
            who = reg.origin(affordance.name) if affordance.name in reg else f"affordance '{affordance.name}'"
            raise ConfigError(f"affordances: {who} returns metric '{path}' but declares no column for it "
                              f"(columns: {', '.join(sorted(declared)) or 'none'})")
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float))):
            raise ConfigError(f"affordances: metric '{path}' of affordance '{affordance.name}' is {value!r}, "
                              f"not a number or null")


def report_columns(affordances) -> list[dict]:
    """The report's columns of these affordances, as probe.json keeps them."""
    return [{**asdict(c), "key": f"{a.name}.{c.key}"} for a in affordances for c in a.columns()]


def write_predictions(path: Path, keys: list[str], affordances, labels: dict, preds: dict) -> None:
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["key"] + [c for a in affordances for c in (a.name, f"{a.name}_pred")])
        columns = [(labels[a.name].tolist(), preds[a.name].tolist()) for a in affordances]
        for i, key in enumerate(keys):
            w.writerow([key] + [_fmt(v[i]) for pair in columns for v in pair])


def _fmt(v):
    return f"{v:.6f}" if isinstance(v, float) else v


def _json_safe(obj):
    if isinstance(obj, dict):
        return {k: _json_safe(v) for k, v in obj.items()}
    return None if isinstance(obj, float) and math.isnan(obj) else obj


def device_of(cfg: DictConfig) -> str:
    """Where features and test predictions are computed: the trainer's GPU if it has one."""
    return "cuda" if cfg.trainer.accelerator in ("gpu", "cuda", "auto") and torch.cuda.is_available() else "cpu"


def check_config(cfg: DictConfig) -> DictConfig:
    """The config typed (arl.schema.probe); the fine-tuning trainer's keys Lightning's."""
    cfg = typed(cfg, Probe)
    check_trainer_config(cfg)
    return cfg


def run(cfg: DictConfig, run_dir: Path) -> dict:
    cfg = check_config(cfg)
    for key in ("train", "test"):  # a folder that is no dataset: its one line, before anything is written
        read_manifest(cfg.data[key])
    # a fine-tuning cut short resumes (resume=never refuses the folder), judged before config.yaml is written
    ckpt = resume_checkpoint(cfg, run_dir) if cfg.mode == "finetune" else None
    inputs = cfg.inputs
    affordances = affordances_by_name(cfg.affordances)
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "config.yaml").write_text(OmegaConf.to_yaml(cfg, resolve=True))
    L.seed_everything(cfg.seed, workers=True, verbose=False)
    encoder = load_encoder(cfg.encoder_ckpt)
    model = AffordanceModel(encoder, encoder_spec(cfg.encoder_ckpt), affordances, cfg.mode, inputs)
    optim = {"lr": cfg.lr, "lr_milestones": list(cfg.lr_milestones), "lr_gamma": cfg.lr_gamma}
    data = cfg.data
    if cfg.mode == "linear":
        kw = {"num_workers": data.num_workers, "progress": bool(cfg.progress), "device": device_of(cfg),
              "inputs": inputs}
        train = cached_features(encoder, cfg.encoder_ckpt, data.train, affordances, cfg.feature_cache, **kw)
        test = cached_features(encoder, cfg.encoder_ckpt, data.test, affordances, cfg.feature_cache, **kw)
        fit_linear(model, train, steps=cfg.steps, batch_size=cfg.batch_size, seed=cfg.seed,
                   log_path=run_dir / "train_log.csv", progress=bool(cfg.progress), **optim)
        with torch.no_grad():
            outputs = model.eval().forward_features(test["z"])
        labels, keys = test["labels"], test["keys"]
        n_train = len(train["z"])
    else:
        near = cfg.balance == "standing_near"
        train_labels, standing, near_flags = read_labels_for_balance(data.train, affordances, near=near)
        n_train = len(next(iter(train_labels.values())))
        balance = (balance_weights(affordances, train_labels, standing, near_flags)
                   if cfg.balance in ("standing", "standing_near") else None)
        tuner = FineTuner(model, fit_statistics(affordances, train_labels), freeze_bn=bool(cfg.freeze_bn),
                          speed_loss=cfg.speed_loss, speed_dropout=cfg.speed_dropout,
                          augment=build_augment(cfg.augment), seed=cfg.seed, balance=balance,
                          balance_near=near, **optim)
        dm = ShardDataModule(data.train, batch_size=cfg.batch_size, num_workers=data.num_workers,
                             shuffle_buffer=data.shuffle_buffer, on_error=data.on_error, seed=cfg.seed)
        trainer = build_trainer(cfg, run_dir, max_steps=cfg.steps)
        if ckpt:
            log.info("resuming from %s", ckpt)
        trainer.fit(tuner, datamodule=dm, ckpt_path=ckpt, weights_only=True)
        # the end state, not the last periodic save: a rerun of the same command resumes
        # at the last step and only evaluates
        trainer.save_checkpoint(last_checkpoint(run_dir), weights_only=False)
        test_dm = ShardDataModule(data.test, batch_size=cfg.batch_size, num_workers=0, shuffle_buffer=0)
        stream = test_dm.stream(data.test, shuffle=False, drop_last=False)
        outputs, labels, keys = predict_stream(model, torch.utils.data.DataLoader(stream, batch_size=None),
                                               device_of(cfg))
    metrics, preds = evaluate(affordances, outputs, labels)
    (run_dir / "metrics.json").write_text(json.dumps(_json_safe(metrics), indent=1))
    write_predictions(run_dir / "predictions.csv", keys, affordances, labels, preds)
    model.save(run_dir)
    about = {**describe_encoder(cfg.encoder_ckpt), "mode": cfg.mode, "inputs": inputs, "seed": cfg.seed,
             "encoder_ckpt": str(cfg.encoder_ckpt), "train": str(data.train), "test": str(data.test),
             "train_frames": n_train, "test_frames": len(keys), "columns": report_columns(affordances)}
    if cfg.label:
        about["label"] = cfg.label
    (run_dir / "probe.json").write_text(json.dumps(about, indent=1))
    log.info("%s: %s", run_dir, json.dumps(_json_safe(metrics)))
    return metrics
