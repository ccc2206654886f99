# @package _global_
# a few steps, every step logged, no loader workers: for trying a config quickly
trainer:
  max_steps: 10
  log_every_n_steps: 1
data:
  num_workers: 0
  batch_size: 8
  shuffle_buffer: 16
callbacks:
  checkpoint:
    every_n_train_steps: 5
  progress:
    refresh_rate: 1
