# @package _global_
# Table 1: linear probes on encoders pre-trained on 50 h of expert driving in town01,
# 1 % labels, tested in town02, 3 seeds.
name: table1_linear_probe
title: "Table 1: linear probes (1% labels), test in town02"
datasets: {expert: t1_50h, test: t2_test_1h}
pretrain:
  - {label: none, objective: none, dataset: expert}
  - {label: imagenet, objective: imagenet, dataset: expert}
  - {label: stdim, objective: stdim, dataset: expert}
  - {label: forward, objective: forward, dataset: expert}
  - {label: inverse, objective: inverse, dataset: expert}
  - {label: bc, objective: bc, dataset: expert}
  # the later peers (contrib/arl-peers, #17): left out where that package is not installed
  - {label: aco, objective: aco, dataset: expert, package: arl-peers}
  - {label: ego_motion, objective: ego_motion, dataset: expert, package: arl-peers}
labelled: {from: expert, labels: one_percent}
test: test
probe: {mode: linear, seeds: [0, 1, 2], inputs: [joint, image]}   # image: the image-only control
