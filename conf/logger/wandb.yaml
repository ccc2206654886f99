# CSV as always, plus Weights & Biases: offline unless logger.wandb.offline=false
defaults:
  - csv
wandb:
  _target_: lightning.pytorch.loggers.WandbLogger
  project: arl
  save_dir: ${hydra:runtime.output_dir}
  offline: true
