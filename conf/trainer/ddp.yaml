# data-parallel on all local devices: GPUs with NCCL, or 2 CPU processes with gloo
accelerator: auto
devices: 2
strategy: ddp
precision: 32-true
max_steps: 100000
max_epochs: -1
log_every_n_steps: 50
num_sanity_val_steps: 0
enable_model_summary: false
