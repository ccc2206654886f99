# arl-probe: learn the affordances from a small labelled set on a pre-trained encoder.
# mode=linear: the encoder frozen, features cached, one linear layer per affordance;
# mode=finetune: the encoder and a 512->512->256->M MLP per affordance trained together.
defaults:
  - trainer: cpu        # used by mode=finetune
  - logger: csv
  - callbacks: default
  - hydra: default
  - _self_
  - experiment: null  # an override file of conf/experiment/, e.g. experiment=paper_finetune

stage: probe
encoder_ckpt: ???       # RUN/encoder.pt of arl-train (encoder.yaml beside it)
mode: linear
inputs: joint           # joint: the heads see z of image, speed and command (the paper);
                        # image: the encoder's image features alone (a control for what speed gives away)
                        # no_speed: z with the speed held at 0 (image and command; a control for stops learnt from speed)
                        # classes_on_image: the class heads (hazards, red light) see the image features alone,
                        # relative_angle z (finetune only; a stop head can read neither speed nor command)
affordances: [pedestrian_hazard, vehicle_hazard, red_light, relative_angle]
data:
  train: ???            # the labelled subset (arl data subset ...)
  test: ???
  num_workers: 2
  shuffle_buffer: 1000
  on_error: raise
steps: 20000            # the paper: 20k iterations with 1% labels, 100k with 10%
batch_size: 120
lr: 2.0e-4
lr_milestones: [75000]
lr_gamma: 0.5
freeze_bn: false        # finetune: keep the encoder's batch-norm statistics as they came
resume: auto            # finetune: auto resumes a run cut short from out_dir's checkpoints/last.ckpt, to the bit;
                        # never: refuse a folder that holds one
# against the inertia problem (a fine-tuned head that reads the car's speed, not the picture,
# stops when standing and never starts); finetune only, all off by default (the paper):
speed_loss: 0.0         # weight of CILRS's image-only speed branch (image features -> speed, L1 in m/s)
speed_dropout: 0.0      # probability per training frame that the heads see the speed held at 0 (inputs=joint)
balance: label          # label: each class affordance's classes weighted by their frequency;
                        # standing: by (standing, class) cell, so the weighted labels say nothing of the speed;
                        # standing_near: by (standing, its object in range, class) cell (a light ahead within
                        # 20 m, whatever its colour), so that not even "standing at a light" says red
augment:                # photometric jitter of the training frames, one draw per frame, from the seed
  name: none            # none | photometric
  brightness: 0.4       # factors drawn from [1 - s, 1 + s]
  contrast: 0.4
  saturation: 0.4
  hue: 0.05             # a shift drawn from [-hue, hue] of the colour circle (at most 0.5)
  gamma: 0.0            # a tone curve x^g, g log-uniform in [1 / (1 + gamma), 1 + gamma] (at most 3)
  noise: 0.0            # std of Gaussian pixel noise, in [0, 1] pixel units
feature_cache: ${oc.env:ARL_CACHE_DIR,${oc.env:HOME,/tmp}/.cache/arl}/features   # null: no cache
label: null             # the report's row name; default: the encoder's pre-training objective
progress: true
seed: 0
out_dir: runs/${stage}/${now:%Y-%m-%d_%H-%M-%S}
