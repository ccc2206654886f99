# the paper's scale: ResNet34 with ImageNet start for the baseline, 50 h of data,
# 100k iterations; needs a GPU (trainer=gpu) and the paper_* datasets
name: paper
prefix: paper_
encoder: resnet34
imagenet: true
trainer: gpu
pretrain_steps: 100000
pretrain_seeds: [0, 1, 2]  # the paper repeats encoder and affordance training over 3 seeds
probe_seeds: null          # null: the recipe's (probe.seeds)
lr_halve_at: 75000
batch_size: 120
cameras: [central, left, right]
loader_workers: 12    # of 16 cores (a worker loads ~1,500-2,000 images/s on a dev-box core); tools/gpu_check.sh measures 4, 8, 16
labels:
  one_percent: 0.01
  ten_percent: 0.1
  half_hour: 0.5h
  five_hours: 5h
probe_steps: {linear: 20000, finetune: 100000}
probe_batch_size: 120
finetune: {speed_loss: 0.0, speed_dropout: 0.0, augment: {name: none, gamma: 0.0}, balance: label}  # arl-probe's measures against the inertia problem: off, as the paper
routes: 25
max_route_m: null    # the whole route
repetitions: 3
weathers_per_route: all   # NoCrash: every route under every weather of the set
blocked_s: null          # arl-drive ends no episode early: cars stand until the time limit
