task: report
runs: runs/drive/gt_full
kind: auto
title: 'Ground-truth affordances: the controller alone, 25 routes per town'
name: ground_truth_benchmark
out_dir: docs/results
