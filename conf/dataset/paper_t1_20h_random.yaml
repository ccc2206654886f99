# @package _global_
# 20 h of random-policy driving in town01 (Table 2's random side)
town: town01
policy: random
episodes: 1440
frames_per_episode: 1000
weather: train
cameras: [central, left, right]
traffic: dense            # as the expert sets (the release holds no config of its random-policy set)
episodes_per_shard: 4
