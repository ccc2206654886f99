# @package _global_
# Supplementary: driving end to end with the BC network itself (CILRS-style) against
# driving from affordances on the BC-pre-trained, fine-tuned encoder.
name: supp_bc_driving_vs_pretraining
title: "Supplementary: BC driving against BC pre-training, driving success (%)"
datasets: {expert: t1_50h, test: t1_test_1h}
pretrain:
  - {label: bc, objective: bc, dataset: expert}
labelled: {from: expert, labels: ten_percent}
test: test
probe: {mode: finetune, seeds: [0], encoder_seeds: first}   # the paper drives one encoder per row
drive:
  traffic: [empty, regular, dense]
  conditions: [{town: town01, weather: train}, {town: town02, weather: new}]
  end_to_end: [bc]
