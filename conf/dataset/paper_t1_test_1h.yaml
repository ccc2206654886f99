# @package _global_
# The 1 h test set in the training town, built as the original's (dataset_dynamic_Town01_1Hour_valid):
# 20 expert episodes of 3 minutes in the four training weathers, in dense traffic (the original:
# 100 vehicles and 300 walkers; town01's dense preset is NoCrash's 100 and 400). An episode whose
# route ends early is continued on a new route (a new episode number), so the set holds more
# episodes than 20.
town: town01
policy: expert
episodes: 20
frames_per_episode: 3600
weather: train
cameras: [central]
traffic: dense
episodes_per_shard: 1
