# @package _global_
# minutes on a laptop CPU: BC on the tiny encoder
defaults:
  - override /encoder: tiny
  - override /objective: bc
trainer:
  max_steps: 300
  log_every_n_steps: 10
data:
  batch_size: 64
  num_workers: 1
callbacks:
  checkpoint:
    every_n_train_steps: 100
