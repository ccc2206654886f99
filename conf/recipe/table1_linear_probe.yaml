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
# the claims arl findings tests on this table's runs (docs/results/findings.md; arl.schema.experiment.Claim)
claims:
  - key: a
    claim: "BC, inverse and forward pre-training beat no pre-training and ST-DIM on ψ in the new town"
    quote: "the action-based pre-training is mostly beneficial to help on reliably estimating the vehicle's relative angle with respect to the road ... ST-DIM ... results on very poorly relative angle estimations"
    source: "Table 1 (linear probes, test in town02)"
    note: "ψ: the mean MAE (degrees) of the left, straight and right regimes of each run."
    compare:
      - {rows: [forward, inverse, bc], against: [none, stdim], metrics: [relative_angle.regimes]}
  - key: b
    claim: "BC and inverse are best on vehicle hazard and red light"
    quote: "the action-based pre-training (Forward/Inverse/BC) outperforms all the other reported pre-training strategies"
    source: "Table 1 (linear probes, test in town02)"
    compare:
      - {rows: [bc, inverse], against: [none, stdim, forward], metrics: [vehicle_hazard.f1, red_light.f1],
         order: [metrics, rows, against]}
  - key: g  # on probes here and on driving in Table 3; left off the page where no peer row was run
    claim: "The later peers (ACO, PPGeo-style ego-motion) beat BC and inverse"
    quote: "ACO and PPGeo each report beating earlier pre-training on their own benchmarks"
    source: "Table 1 and Table 3 with the arl-peers rows (contrib/arl-peers)"
    compare:
      - {rows: [aco, ego_motion], optional: [aco, ego_motion], against: [bc, inverse],
         metrics: [vehicle_hazard.f1, red_light.f1, relative_angle.regimes]}
      # success pooled over each condition's traffic levels, and red lights crossed of those passed
      - {recipe: table3_driving, rows: [aco, ego_motion], optional: [aco, ego_motion], against: [bc, inverse],
         metrics: [success, red_light]}
