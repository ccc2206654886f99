# arl-experiment: one of the paper's experiments end to end (collect, pre-train, probe or
# drive, report), resumable, from a recipe (conf/recipe/). E.g.
# arl-experiment recipe=table1_linear_probe scale=mini
defaults:
  - hydra: default
  - scale: mini
  - _self_
  - recipe: table1_linear_probe

stage: experiment
name: ???
title: ""
datasets: {}          # key -> dataset preset (conf/dataset/<scale.prefix><preset>.yaml)
pretrain: []          # rows: {label, objective, dataset: a datasets key}
labelled: null        # {from: a datasets key, labels: a key of scale.labels}
test: null            # a datasets key
probe: null           # {mode: linear|finetune, seeds: [...], inputs: [joint, image], encoder_seeds: all|first}
drive: null           # {traffic: [...], conditions: [{town, weather}], end_to_end: [...]}
report:
  dir: ${out_dir}/report
out_dir: runs/experiments/${name}_${scale.name}
hydra:                # a sweep (-m recipe=a,b) runs each experiment in its own out_dir, as alone;
  sweep:              # the sweep's record (multirun.yaml) goes to sweep.dir
    dir: runs/multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${arl.abspath:${out_dir}}
dataset_dir: data     # the folder of the dataset folders, shared between experiments
pretrain_dir: runs/pretrain  # and so are encoders: same data and training arguments, same folder
launcher: basic       # or joblib, submitit_slurm, ... (hydra/launcher of the sweeps)
workers: 2            # collection and driving worker processes
dry_run: false        # log the stage commands without running them
status: false         # print what is done, running and left in out_dir, and start nothing
