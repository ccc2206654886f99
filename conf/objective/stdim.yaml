name: stdim
lr: 2.0e-4
lr_milestones: [75000]
lr_gamma: 0.5
stage: null   # local features from this encoder stage; null = the last
