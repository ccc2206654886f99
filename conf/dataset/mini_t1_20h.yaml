# @package _global_
# paper_t1_20h at CPU scale: 2,400 frames, the same town, policy, weathers and cameras
defaults:
  - paper_t1_20h
episodes: 10
frames_per_episode: 240
episodes_per_shard: 2
