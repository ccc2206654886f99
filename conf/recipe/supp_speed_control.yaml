# @package _global_
# Supplementary (not in the paper): Table 4's half hour labels rows "no data" and "50 h
# data" fine-tuned with the speed hidden from the heads (probe inputs no_speed), driven in
# town01. With the speed in z, the pre-trained car predicts a hazard on every standing
# frame and never leaves its spawn point (docs/results/README.md, Table 4): does it drive
# once it cannot read its own speed, and does BC pre-training then help? Town01 only:
# no Table 4 row arrives in town02.
name: supp_speed_control
title: "Supplementary: half hour labels with the speed hidden from the heads, driving success (%)"
datasets: {h50: t1_50h, test: t1_test_1h}
pretrain:
  - {label: no data, objective: none, dataset: h50}
  - {label: 50 h data, objective: bc, dataset: h50}
labelled: {from: h50, labels: half_hour}
test: test
probe: {mode: finetune, seeds: [0], encoder_seeds: first, inputs: [no_speed]}
drive:
  traffic: [empty, regular, dense]
  conditions: [{town: town01, weather: train}]
