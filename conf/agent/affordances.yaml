# The paper's affordance controller. Gains tuned on ARL-Town with ground-truth
# affordances: python tools/tune_controller.py (docs/results/controller_tuning.md).
name: affordances
affordances: ${affordances}
model_ckpt: ${model_ckpt}
lateral: {kp: 2.0, ki: 0.0, kd: 0.1, i_limit: 1.0}      # on psi (rad), the angle to the route point 5 m ahead
longitudinal: {kp: 0.1, ki: 0.05, kd: 0.0, i_limit: 2.0} # on the speed error (km/h)
target_speed_kmh: 18.0  # the paper's 20 km/h cannot stop for a red light seen 10 m from its pole
overspeed_kmh: 2.0
overspeed_brake: 0.3
turn_speed_kmh: null    # or a lower target while |steer| > turn_steer (tuning: not needed)
turn_steer: 0.2
