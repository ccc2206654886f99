# checkpoints/last.ckpt of the run folder, the one a rerun resumes from: saved every N
# steps, every M minutes and on SIGTERM (null turns a trigger off); arl/train/checkpoints.py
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
