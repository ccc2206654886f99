# The default callbacks plus a short closed-loop benchmark every N steps (models that
# drive: objective=bc). callbacks=driving callbacks.driving.every_n_steps=2000
defaults:
  - default
  - _self_
driving:
  _target_: arl.drive.callback.DrivingEvalCallback
  every_n_steps: 5000
  routes: 3
  town: town01
  traffic: regular
  weather: train
  max_route_m: 150.0
  max_steps: null
  seed: 0
