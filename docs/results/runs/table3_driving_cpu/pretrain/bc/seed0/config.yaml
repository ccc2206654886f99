encoder:
  name: tiny
  width: 16
  out_dim: 512
  measurement_dim: 128
  grid:
  - 2
  - 4
objective:
  name: bc
  lr: 0.0002
  lr_milestones:
  - 2250
  lr_gamma: 0.5
  action_weights:
  - 0.5
  - 0.45
  - 0.05
  speed_weight: 0.05
  dropout: 0.5
data:
  train: data/cpu_t1_50h
  batch_size: 64
  num_workers: 1
  offset: 5
  cameras:
  - central
  - left
  - right
  shuffle_buffer: 1000
  on_error: raise
  pin_memory: auto
  decode: workers
trainer:
  accelerator: cpu
  devices: 1
  strategy: auto
  precision: 32-true
  max_steps: 3000
  max_epochs: -1
  log_every_n_steps: 50
  num_sanity_val_steps: 0
  enable_model_summary: false
logger:
  csv:
    _target_: lightning.pytorch.loggers.CSVLogger
    save_dir: /work/main/runs/pretrain/cpu_t1_50h_dd7d357e9a/bc/seed0
    name: logs
    version: null
callbacks:
  checkpoint:
    _target_: arl.train.checkpoints.LastCheckpoint
    every_n_train_steps: 1000
    every_n_minutes: 10
  progress:
    _target_: lightning.pytorch.callbacks.TQDMProgressBar
    refresh_rate: 10
  lr_monitor:
    _target_: lightning.pytorch.callbacks.LearningRateMonitor
    logging_interval: step
stage: train
seed: 0
out_dir: runs/pretrain/cpu_t1_50h_dd7d357e9a
resume: auto
compile: false
