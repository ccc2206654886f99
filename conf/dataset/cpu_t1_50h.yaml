# @package _global_
# paper_t1_50h at cpu scale: 120 episodes of 60 s (144000 frames), the same town, policy,
# traffic, weathers and cameras; the 50 h, 20 h and 5 h twins keep the paper's 10 : 4 : 1
defaults:
  - paper_t1_50h
episodes: 120
frames_per_episode: 1200
episodes_per_shard: 2
