# @package _global_
# 20 h of random-policy driving in town01 (Table 2's random side)
town: town01
policy: random
episodes: 1440
frames_per_episode: 1000
weather: train
cameras: [central, left, right]
traffic: regular
episodes_per_shard: 4
