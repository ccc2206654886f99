# ACO (Zhang, Peng and Zhou, ECCV 2022): instance + action-conditioned InfoNCE
name: aco
lr: 2.0e-4                # arl's protocol (every objective: Adam 2e-4, halved at 3/4)
lr_milestones: [75000]
lr_gamma: 0.5
actions: expert           # or inverse_model: steer pseudo-labelled by an inverse run
inverse_run: null         # with inverse_model: the run folder of arl-train objective=inverse
temperature: 0.07         # ACO's release
steer_threshold: 0.08     # positives: |steer_i - steer_j| < this (steer in [-1, 1])
projection_dim: 128       # each of the instance and action embeddings
instance_weight: 1.0      # loss = instance + action, as ACO
action_weight: 1.0
augment:                  # per image; MoCo v2's colour set, no crop and no flip (as ACO)
  brightness: 0.4
  contrast: 0.4
  saturation: 0.4
  hue: 0.1
  jitter_p: 0.8
  grayscale_p: 0.2
  blur_p: 0.5
  blur_sigma: [0.1, 2.0]  # pixels
