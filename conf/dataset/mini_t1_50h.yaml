# @package _global_
# paper_t1_50h at CPU scale: 6,000 frames (5 min of driving), the same town, policy, weathers and cameras
defaults:
  - paper_t1_50h
episodes: 24
frames_per_episode: 250
episodes_per_shard: 2
