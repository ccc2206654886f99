# @package _global_
# 5 h of expert driving in town01 (Table 4's smallest pre-training set)
town: town01
policy: expert
episodes: 360
frames_per_episode: 1000
weather: train
cameras: [central, left, right]
traffic: dense            # as the original data sets (100 vehicles, 300 walkers there)
episodes_per_shard: 4
