agent:
  name: affordances
  affordances: ground_truth
  model_ckpt: null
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
town:
- town01
- town02
traffic:
- empty
- regular
- dense
weather:
- train
- new
weathers_per_route: all
lookahead_m: 5.0
sensor_params: null
affordances: ground_truth
model_ckpt: null
routes: 25
route: null
max_route_m: null
max_steps: null
blocked_s: null
repetitions: 1
seed: 0
workers: 1
batch: 8
video: false
progress: false
label: null
out_dir: runs/drive/gt_full
