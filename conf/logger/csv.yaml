csv:
  _target_: lightning.pytorch.loggers.CSVLogger
  save_dir: ${hydra:runtime.output_dir}
  name: logs
  version: null   # logs/version_N: a resumed run adds a version, never overwrites one
