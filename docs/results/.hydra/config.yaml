task: report
runs: runs/drive/gt_full
kind: auto
title: ''
name: ground_truth_benchmark
out_dir: docs/results
