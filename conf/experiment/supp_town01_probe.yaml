# @package _global_
# Supplementary: Table 1's linear probes tested in the training town (town01).
name: supp_town01_probe
title: "Supplementary: linear probes (1% labels), test in town01"
datasets: {expert: t1_50h, test: t1_test_1h}
pretrain:
  - {label: none, objective: none, data: expert}
  - {label: imagenet, objective: imagenet, data: expert}
  - {label: stdim, objective: stdim, data: expert}
  - {label: forward, objective: forward, data: expert}
  - {label: inverse, objective: inverse, data: expert}
  - {label: bc, objective: bc, data: expert}
labelled: {from: expert, labels: one_percent}
test: test
probe: {mode: linear, seeds: [0, 1, 2]}
