# @package _global_
# Table 2: the same objectives pre-trained on 20 h of expert against 20 h of random
# driving; linear probes with 1 % labels of the expert data, tested in town02.
name: table2_random_vs_expert
title: "Table 2: expert against random pre-training data (20 h), linear probes, test in town02"
datasets: {expert: t1_20h, random: t1_20h_random, test: t2_test_1h}
pretrain:
  - {label: none, objective: none, dataset: expert}
  - {label: stdim, objective: stdim, dataset: expert}
  - {label: stdim random, objective: stdim, dataset: random}
  - {label: forward, objective: forward, dataset: expert}
  - {label: forward random, objective: forward, dataset: random}
  - {label: inverse, objective: inverse, dataset: expert}
  - {label: inverse random, objective: inverse, dataset: random}
labelled: {from: expert, labels: one_percent}
test: test
probe: {mode: linear, seeds: [0, 1, 2], inputs: [joint, image]}   # image: the image-only control
# the claims arl findings tests on this table's runs (docs/results/findings.md; arl.schema.experiment.Claim)
claims:
  - key: c
    claim: "Expert data beats random data for inverse and forward"
    quote: "there is a lot more benefit for representation learning obtained from the expert action information than from random action"
    source: "Table 2 (20 h of expert against 20 h of random driving)"
    compare:
      - {rows: [inverse, forward], against: ["{row} random"],
         metrics: [pedestrian_hazard.f1, vehicle_hazard.f1, red_light.f1, relative_angle.regimes]}
