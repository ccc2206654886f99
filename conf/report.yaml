# arl-report: the paper's tables from run folders. runs=FOLDER (searched for runs)
# or runs=[A,B,...]; probe runs give Tables 1/2, driving runs Tables 3/4.
defaults:
  - hydra: default
  - _self_

stage: report
runs: ???
kind: auto        # auto | probe | drive | loss (the pre-training loss curves of arl-train runs)
labels: []        # driving tables: a row name per entry of runs ('' keeps the run's own label),
                  # to show another table's runs under this table's row names
title: ""
name: table       # writes <name>.md, <name>.tex, <name>.csv
progress: true    # a bar over the runs read (on stderr, when it is a terminal)
out_dir: runs/${stage}/${now:%Y-%m-%d_%H-%M-%S}
