# 4-conv CNN with the paper encoder's interface: CPU tests and CPU-scale experiments
name: tiny
width: 16
out_dim: 512
measurement_dim: 128
