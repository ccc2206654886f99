name: bc
lr: 2.0e-4
lr_milestones: [75000]
lr_gamma: 0.5
action_weights: [0.5, 0.45, 0.05]   # steer, throttle, brake
speed_weight: 0.05
dropout: 0.5
