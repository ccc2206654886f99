# The scale between mini and paper that answers the paper's questions on 2 CPU cores:
# the cpu_* twins of the paper's datasets (sizes in the same proportions), pre-training
# until the training loss has plateaued, 3 pre-training seeds, each table aimed at 3
# hours of wall time (docs/results/README.md, "The cpu scale", says why each number, and
# its Table 1 section where the 3,000 steps fall short of both: forward, inverse and
# ego-motion still falling, Table 1 with the peers' rows about 4 h 20 min).
name: cpu
prefix: cpu_
encoder: tiny_grid   # better than tiny on every hazard, fully supervised (docs/results/encoder_sight.md)
imagenet: false       # the CPU encoder has no ImageNet weights: that row is left out
trainer: cpu
pretrain_steps: 3000
pretrain_seeds: [0, 1, 2]  # the spread over pre-training, which is what the tables compare
probe_seeds: [0]      # one probe per encoder: a linear probe on frozen features barely varies with its seed
lr_halve_at: 2250     # at 3/4 of the schedule, as the paper's 75k of 100k
batch_size: 64
cameras: [central, left, right]
loader_workers: 1
labels:               # labelled frames, the same for every table: 2,880 (0.04 h) is 1:50 of
  one_percent: 0.04h  # cpu_t1_50h (the paper's 1 % is 1:100); the driving tables' 72,000 (1 h)
  ten_percent: 1h     # are 1:2 of it (the paper's 10 % is 1:10): 0.2 h (1:10) drove BC to 40 % of
  half_hour: 0.04h    # town01 crossing 30 % of the red lights, 1 h to 68 % crossing none (docs/results/
  five_hours: 1h      # README.md, "What the stop heads see"); Table 4's 0.5 h and 5 h are these two
probe_steps: {linear: 20000, finetune: 2000}  # fine-tuning trains the whole encoder: 2,000 steps of 120
                      # (3.3 passes over the 1 h labels) are 10-20 min of one core; 4,000 took 39 min each
probe_batch_size: 120
finetune:             # arl-probe's measures against the inertia problem (conf/probe.yaml), for every fine-tuning
  speed_loss: 0.0
  speed_dropout: 0.0
  augment: {name: photometric, gamma: 0.5}  # the colour jitter and a tone curve: the heads read town02's darker
                      # road as a pedestrian (painted town01's grey, their false pedestrian stops fall from 76 to 14 %).
                      # Over two fine-tuning seeds BC drove town02 32 and 12 % against 0 and 0 % without, town01 60
                      # and 36 against 68 and 64 %: the new town bought with town01 routes; gamma 1.0 drove 0 and 36 %;
                      # the jitter alone 8 and 8 % (no pre-training: 32 and 20 % of town01, with gamma 0 and 12 %)
                      # (docs/results/README.md, "Which part of town02's look holds the car")
  balance: standing_near
                      # the frames weighed so that neither standing nor standing with a light ahead
                      # says anything of a label: standing_near drove BC better in town01 than balance=standing on all three
                      # data sets of docs/results/README.md, "Where the red-light label comes on" (52 / 40 / 44
                      # against 32 / 8 / 16 %); the paper's weighting is scale.finetune.balance=label
routes: 25
max_route_m: 300      # routes cut at about 300 m: a model-driven CPU episode is then 10-25 s (a car that never moves: about 50 s)
repetitions: 1
weathers_per_route: one   # weathers cycle over the routes (25 x 3 traffic levels per town), not 25 x 4 x 3
blocked_s: null          # arl-drive ends no episode early (a learned car may stand minutes, then arrive: docs/results/README.md)
