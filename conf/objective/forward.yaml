name: forward
lr: 2.0e-4
lr_milestones: [75000]
lr_gamma: 0.5
action_weights: [0.5, 0.45, 0.05]
forward_weight: 0.5
stop_target_grad: true
