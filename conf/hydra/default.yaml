# @package hydra
run:
  dir: ${out_dir}
sweep:
  dir: ${out_dir}
  subdir: ${hydra.job.num}
job:
  chdir: false
  name: ${stage}     # names the run's log file (train.log, probe.log, ...)
