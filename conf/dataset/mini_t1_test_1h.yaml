# @package _global_
# paper_t1_test_1h at CPU scale: 1,200 frames, the same town, policy, weathers and cameras
defaults:
  - paper_t1_test_1h
episodes: 6
frames_per_episode: 200
episodes_per_shard: 2
