# @package _global_
# The whole pipeline in minutes on a laptop CPU: collect in ARL-Town, pre-train with
# behaviour cloning, linear probes against no pre-training, test in the new town.
name: quickstart
title: "Quick start: linear probes after BC and after no pre-training, test in town02"
datasets: {expert: t1_20h, test: t2_test_1h}
pretrain:
  - {label: none, objective: none, dataset: expert}
  - {label: bc, objective: bc, dataset: expert}
labelled: {from: expert, labels: one_percent}
test: test
probe: {mode: linear, seeds: [0], inputs: [joint]}
scale:
  pretrain_steps: 300
  lr_halve_at: 225
  probe_steps: {linear: 5000, finetune: 300}
