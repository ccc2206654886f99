# @package _global_
# Fine-tuning an encoder on the affordances at the paper's scale: 100k iterations of
# batch 120 on one GPU, the rate halved at 75k (the paper fine-tunes with 10 % labels).
# An override file for arl-probe:
#   arl-probe experiment=paper_finetune encoder_ckpt=RUN/encoder.pt data.train=LABELLED data.test=TEST
defaults:
  - override /trainer: gpu

mode: finetune
steps: 100000
batch_size: 120
lr_milestones: [75000]
data:
  num_workers: 8
