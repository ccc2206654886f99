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
probe: {mode: finetune, seeds: [0], encoder_seeds: all}   # every pre-training seed drives: the rows
# compare methods over their seeds, not one model each (the paper drove one encoder per row)
drive:
  traffic: [empty, regular, dense]
  # the paper's Training Town and New Town (town02 under the training weathers, as NoCrash's
  # new town beside which the paper sets CILRS), then new town and new weather at once
  conditions: [{town: town01, weather: train}, {town: town02, weather: train}, {town: town02, weather: new}]
  # a row Table 3 runs with the same commands (same encoders, labels and fine-tuning) is
  # Table 3's, run once (arl.experiment.borrow): the BC row
  borrows: [table3_driving]
  end_to_end: [bc]
# the claims arl findings tests on this table's runs (docs/results/findings.md; arl.schema.experiment.Claim)
claims:
  - key: d
    claim: "BC pre-training with affordances drives better than BC end to end, above all at red lights"
    quote: "our model (BC pre-training) is able to greatly outperform the end-to-end driving results (BC driving). This difference is expressive [...] on red traffic lights"
    source: "Supplementary: BC driving against BC pre-training"
    compare:
      - {rows: [bc], against: [bc end_to_end], metrics: [success], per: cell}  # each (condition, traffic) cell
      - {rows: [bc], against: [bc end_to_end], metrics: [red_light]}  # pooled over each condition's traffic
