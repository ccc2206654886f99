# @package _global_
# Table 3: encoders fine-tuned with 10 % labels drive with the affordance controller in
# the NoCrash-style benchmark: training town, new town (both under the training weathers, the
# paper's columns) and new town under the new weathers.
name: table3_driving
title: "Table 3: driving success (%) after fine-tuning with 10% labels"
datasets: {expert: t1_50h, test: t1_test_1h}
pretrain:
  - {label: none, objective: none, dataset: expert}
  - {label: imagenet, objective: imagenet, dataset: expert}
  - {label: stdim, objective: stdim, dataset: expert}
  - {label: forward, objective: forward, dataset: expert}
  - {label: inverse, objective: inverse, dataset: expert}
  - {label: bc, objective: bc, dataset: expert}
  # the later peers (contrib/arl-peers, #17): left out where that package is not installed, and
  # driven from the first pre-training seed only (finding g pairs them with BC and inverse on
  # that seed): three seeds of theirs would add a third to the table's time
  - {label: aco, objective: aco, dataset: expert, package: arl-peers, encoder_seeds: first}
  - {label: ego_motion, objective: ego_motion, dataset: expert, package: arl-peers, encoder_seeds: first}
labelled: {from: expert, labels: ten_percent}
test: test
probe: {mode: finetune, seeds: [0], encoder_seeds: all}   # every pre-training seed drives: the rows
# compare methods over their seeds, not one model each (the paper drove one encoder per row)
drive:
  traffic: [empty, regular, dense]
  # the paper's Training Town and New Town (town02 under the training weathers, as NoCrash's
  # new town beside which the paper sets CILRS), then new town and new weather at once
  conditions: [{town: town01, weather: train}, {town: town02, weather: train}, {town: town02, weather: new}]
# the claims arl findings tests on this table's runs (docs/results/findings.md; arl.schema.experiment.Claim)
claims:
  - key: f  # the controller every driving table drives with, tested on the ground-truth run (--ground-truth)
    claim: "Ground-truth affordances with the PID drive town01 dense without failure"
    quote: "tune with ground-truth affordances until Town 1 dense traffic drives without a failure (the paper's rule for its controller)"
    source: "the ground-truth benchmark"
    all_succeed: {town: town01, traffic: dense}
  - key: h
    claim: "Inverse and BC drive best, above all in the new town"
    quote: "we see that Inverse model and BC are the best representation learning strategies to pre-train the encoder, specially in new town. Both models also clearly outperform the constrastive-based baseline (ST-DIM) in new town"
    source: "Table 3 (driving after fine-tuning with 10 % labels)"
    compare:
      # success pooled over each condition's traffic levels; ImageNet only where the scale has
      # that row (the cpu encoder has no ImageNet weights, so the scale leaves it out)
      - {rows: [bc, inverse], against: [none, imagenet, stdim, forward], optional: [imagenet], metrics: [success],
         order: [conditions, rows, against]}
