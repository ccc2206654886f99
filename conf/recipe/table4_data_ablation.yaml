# @package _global_
# Table 4: BC pre-training on 0, 5, 20 and 50 h of expert data, fine-tuned with 0.5 h and
# with 5 h of labels, driving in both towns. Rows as in the paper: grouped by the labels
# ("half hour labels, 20 h data"); at mini scale the sets are the mini twins of these.
name: table4_data_ablation
title: "Table 4: pre-training data (BC) against labelled data, driving success (%)"
datasets: {h5: t1_5h, h20: t1_20h, h50: t1_50h, test: t1_test_1h}
pretrain:
  - {label: no data, objective: none, dataset: h50}
  - {label: 5 h data, objective: bc, dataset: h5}
  - {label: 20 h data, objective: bc, dataset: h20}
  - {label: 50 h data, objective: bc, dataset: h50}
labelled: {from: h50, labels: [half_hour, five_hours]}
test: test
probe: {mode: finetune, seeds: [0], encoder_seeds: all}   # every pre-training seed drives: the rows
# compare methods over their seeds, not one model each (the paper drove one encoder per row)
drive:
  traffic: [empty, regular, dense]
  # the paper's Training Town and New Town (town02 under the training weathers, as NoCrash's
  # new town beside which the paper sets CILRS), then new town and new weather at once
  conditions: [{town: town01, weather: train}, {town: town02, weather: train}, {town: town02, weather: new}]
  # a row Table 3 runs with the same commands (same encoders, labels and fine-tuning) is
  # Table 3's, run once (arl.experiment.borrow): the five hours labels on no data and on 50 h
  borrows: [table3_driving]
# the claims arl findings tests on this table's runs (docs/results/findings.md; arl.schema.experiment.Claim)
claims:
  - key: e
    claim: "More pre-training data drives better, most in the new town"
    quote: "We observe a clear correlation between performance improvement and the quantity of action-based supervised data"
    source: "Table 4 (BC pre-training data against labelled data)"
    # per labelled set and condition, one trend in success over the pretrain rows above, from
    # the least data to the most: the claim is a correlation with the amount, which one test
    # over all amounts asks directly; a condition not driven yet is missing, not absent
    compare:
      - {trend: true, metrics: [success], conditions: recipe}
