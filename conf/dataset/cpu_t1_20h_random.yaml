# @package _global_
# paper_t1_20h_random at cpu scale: as cpu_t1_20h, driven by the random policy
defaults:
  - paper_t1_20h_random
episodes: 48
frames_per_episode: 1200
episodes_per_shard: 2
