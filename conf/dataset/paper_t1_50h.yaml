# @package _global_
# 50 h of expert driving in town01, training weathers balanced: the pre-training set of Table 1
town: town01
policy: expert
episodes: 3600
frames_per_episode: 1000
weather: train
cameras: [central, left, right]
traffic: dense            # as the original data sets (100 vehicles, 300 walkers there)
episodes_per_shard: 4
