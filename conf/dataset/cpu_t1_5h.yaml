# @package _global_
# paper_t1_5h at cpu scale: 12 episodes of 60 s (14400 frames), the same town, policy,
# traffic, weathers and cameras; the 50 h, 20 h and 5 h twins keep the paper's 10 : 4 : 1
defaults:
  - paper_t1_5h
episodes: 12
frames_per_episode: 1200
episodes_per_shard: 2
