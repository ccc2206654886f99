agent:
  name: affordances
  affordances: model
  model_ckpt: runs/experiments/supp_speed_control_cpu/probe/no_data_no_speed/seed0
  lateral:
    kp: 2.0
    ki: 0.0
    kd: 0.1
    i_limit: 1.0
  longitudinal:
    kp: 0.1
    ki: 0.05
    kd: 0.0
    i_limit: 2.0
  target_speed_kmh: 18.0
  overspeed_kmh: 2.0
  overspeed_brake: 0.3
  turn_speed_kmh: null
  turn_steer: 0.2
stage: drive
town: town01
traffic: empty
weather: train
weathers_per_route: one
lookahead_m: 5.0
sensor_params: null
affordances: model
model_ckpt: runs/experiments/supp_speed_control_cpu/probe/no_data_no_speed/seed0
routes: 25
route: null
max_route_m: 300
max_steps: null
repetitions: 1
seed: 0
workers: 1
video: false
progress: true
label: no data (no speed)
out_dir: runs/experiments/supp_speed_control_cpu/drive/no_data_no_speed/town01_train
