# arl-collect: drive ARL-Town and write a dataset folder (shards + manifest.json).
# The run folder is the dataset folder: out_dir=DATA. Re-running the same command
# resumes. On a cluster: -m part=0,1,2,3 parts=4 hydra/launcher=submitit_slurm, then
# `arl data merge`.
defaults:
  - hydra: default
  - _self_
  - dataset: null

stage: collect
town: town01
traffic: regular          # empty | regular | dense | a town plugin's own preset
weather: train            # train | new | all | a weather name | a list of names
policy: expert            # expert | random
episodes: 8
frames_per_episode: 400   # at 20 fps; an episode that ends earlier (goal, collision) is shorter
cameras: [central, left, right]   # arl.sensors plugins (central is required), e.g. [central, rear]
sensor_params: null       # camera name -> its parameters, e.g. {central: {fov_deg: 90}} (docs/sensors.md)
episodes_per_shard: 1
route_min_m: 300.0        # start and goal at least this far apart along the route
jaywalk_rate: 0.01        # per walker and second, crossings away from crosswalks (CARLA 0.9.7
                          # walkers do): pedestrian hazards are rare, and a data set needs some
lookahead_m: 5.0          # psi aims at the route point this far ahead (the original's next waypoint)
expert:                   # the expert's human-like behaviours (arl.sim.ego.Expert); 0 turns one off
  reaction_s: 1.5         # mean delay (log-normal) before it moves when what it stood for ends, 0..5 s
  start_delay_s: 8.0      # mean delay (uniform, 0 to twice this) before it pulls out at an episode's start,
                          # 0..30 s: with the reaction delay, >= 25 % of standing frames have the way clear
  steer_noise: 0.0        # share of its driving time with a steering spike added (CIL's noise), 0..1;
                          # `action` is what the car executed, labels.expert_action the expert's own
  steer_noise_peak: 0.3   # the spikes' peak, in steer units, 0..1
  stop_short_m: 2.5       # at a light it stops for, it stops short of the line by up to this (uniform per
                          # light), 0..5 m: a learned car, which stops where it first sees red, must have seen
                          # green and red lights from there
  light_decel: 6.0        # m/s^2 it brakes at for a light (0: its gentle 2.5, which has it at walking pace
                          # before the red-light label comes on), 0..8
jpeg_quality: 90
workers: 2
seed: 0
part: 0                   # this job collects shards s with s % parts == part
parts: 1
progress: true
out_dir: data/${town}_${policy}_${traffic}_s${seed}
