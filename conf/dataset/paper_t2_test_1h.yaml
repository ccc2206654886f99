# @package _global_
# 1 h test set in the new town, all six weathers
town: town02
policy: expert
episodes: 72
frames_per_episode: 1000
weather: all
cameras: [central]
traffic: regular
episodes_per_shard: 4
