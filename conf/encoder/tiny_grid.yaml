# tiny whose last map is averaged over a 2 x 4 grid (1024 image features), not globally:
# the features keep where things are (the cpu scale's encoder; docs/results/README.md)
name: tiny
width: 16
out_dim: 512
measurement_dim: 128
grid: [2, 4]
