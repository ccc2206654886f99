# @package _global_
# paper_t1_5h at CPU scale: 600 frames, the same town, policy, weathers and cameras
defaults:
  - paper_t1_5h
episodes: 3
frames_per_episode: 200
episodes_per_shard: 2
