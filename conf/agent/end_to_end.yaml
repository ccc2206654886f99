# The CILRS-style baseline: a behaviour-cloning network drives directly.
name: end_to_end
model_ckpt: ${model_ckpt}
threads: 1
