# CPU scale: the tiny encoder, the mini_* datasets, short schedules (2 CPU cores)
name: mini
prefix: mini_
encoder: tiny
imagenet: false       # the tiny encoder has no ImageNet weights: that row is left out
trainer: cpu
pretrain_steps: 300
pretrain_seeds: [0]   # one encoder per row; the recipe's probe seeds give the spread
probe_seeds: null     # null: the recipe's (probe.seeds)
lr_halve_at: 225      # at 3/4 of the schedule, as the paper's 75k of 100k
batch_size: 64
cameras: [central, left, right]
loader_workers: 1
labels:               # the labelled share of the pre-training data; the paper's 1 % of
  one_percent: 0.2    # 50 h is 36,000 frames, 1 % of a mini set would be 60
  ten_percent: 0.5
  half_hour: 0.2      # Table 4's 0.5 h and 5 h of labels, at mini scale
  five_hours: 0.5
probe_steps: {linear: 20000, finetune: 300}
probe_batch_size: 120
finetune: {speed_loss: 0.0, speed_dropout: 0.0, augment: {name: none, gamma: 0.0}, balance: label}  # arl-probe's measures against the inertia problem: off, as the paper
routes: 10
max_route_m: 300     # routes cut at about 300 m: a model-driven CPU episode is then about 10 s
repetitions: 1
weathers_per_route: one   # weathers cycle over the routes (quick); the paper scale drives every weather
blocked_s: null          # arl-drive ends no episode early: cars stand until the time limit
