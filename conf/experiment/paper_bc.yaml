# @package _global_
# Behaviour-cloning pre-training at the paper's scale: ResNet34 on one GPU, batch 120,
# 100k iterations with the learning rate halved at 75k, the three cameras (the lateral
# views' steering corrected). An override file for arl-train:
#   arl-train experiment=paper_bc data.train=data/paper_t1_50h
defaults:
  - override /objective: bc
  - override /encoder: resnet34
  - override /trainer: gpu

data:
  batch_size: 120
  cameras: [central, left, right]
trainer:
  max_steps: 100000
objective:
  lr_milestones: [75000]
