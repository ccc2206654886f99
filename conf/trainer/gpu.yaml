# one NVIDIA GPU: bf16 autocast (weights and the optimiser stay fp32) and cuDNN picking
# the fastest convolution kernels for the fixed 88x200 input (benchmark). The encoders
# and their inputs are channels-last, the loader pins its batches (data.pin_memory=auto);
# arl-train compile=true adds torch.compile, data.decode=device decodes JPEG on the GPU.
accelerator: gpu
devices: 1
strategy: auto
precision: bf16-mixed
benchmark: true
max_steps: 100000
max_epochs: -1
log_every_n_steps: 50
num_sanity_val_steps: 0
enable_model_summary: false
