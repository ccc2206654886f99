trainer:
  accelerator: cpu
  devices: 1
  strategy: auto
  precision: 32-true
  max_steps: 100000
  max_epochs: -1
  log_every_n_steps: 50
  num_sanity_val_steps: 0
  enable_model_summary: false
logger:
  csv:
    _target_: lightning.pytorch.loggers.CSVLogger
    save_dir: /work/main/runs/ab/probe_h1_near_photo_s1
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
stage: probe
encoder_ckpt: runs/pretrain/cpu_t1_50h_dd7d357e9a/bc/seed0/encoder.pt
mode: finetune
inputs: joint
affordances:
- pedestrian_hazard
- vehicle_hazard
- red_light
- relative_angle
data:
  train: /work/old/data/cpu_t1_50h_labelled_1h
  test: data/cpu_t2_test_1h
  num_workers: 1
  shuffle_buffer: 1000
  on_error: raise
steps: 2000
batch_size: 120
lr: 0.0002
lr_milestones:
- 75000
lr_gamma: 0.5
freeze_bn: false
speed_loss: 0.0
speed_dropout: 0.0
balance: standing_near
augment:
  name: photometric
  brightness: 0.4
  contrast: 0.4
  saturation: 0.4
  hue: 0.05
  gamma: 0.0
  noise: 0.0
feature_cache: /root/.cache/arl/features
label: null
progress: false
seed: 1
out_dir: runs/ab/probe_h1_near_photo_s1
