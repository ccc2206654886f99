# @package _global_
# paper_t1_test_1h at CPU scale: 20 episodes of 1 minute (24,000 frames; a few minutes to
# collect on 2 cores), the same town, traffic, weathers and camera; it still holds hundreds
# of positives of every binary affordance and of frames in each psi regime
defaults:
  - paper_t1_test_1h
frames_per_episode: 1200
