# @package _global_
# paper_t2_test_1h at CPU scale: 20 episodes of 1 minute (24,000 frames), the same town,
# traffic, weathers and camera
defaults:
  - paper_t2_test_1h
frames_per_episode: 1200
