# the default callbacks plus linear probes on a labelled set every N steps:
#   arl-train callbacks=probe callbacks.probe.data=LABELLED
defaults:
  - default
probe:
  _target_: arl.probe.callback.ProbeCallback
  data: ???
  every_n_steps: 1000
  steps: 500
  max_frames: 4000
