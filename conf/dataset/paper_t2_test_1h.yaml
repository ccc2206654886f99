# @package _global_
# The 1 h test set in the new town, built as the original's (dataset_dynamic_Town02_1Hour_valid):
# 20 expert episodes of 3 minutes in the four training weathers, in dense traffic (the original:
# 80 vehicles and 300 walkers; town02's dense preset is NoCrash's 70 and 300)
defaults:
  - paper_t1_test_1h
town: town02
