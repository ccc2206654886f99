"""The paper's four affordances, registered like any third-party one."""

from arl.probe.affordance import AngleAffordance, BinaryAffordance

pedestrian_hazard = BinaryAffordance(
    "pedestrian_hazard", description="Pedestrian hazard: a pedestrian in the ego lane closer than 10 m")
vehicle_hazard = BinaryAffordance(
    "vehicle_hazard", description="Vehicle hazard: a vehicle ahead in the ego lane closer than 10 m")
red_light = BinaryAffordance(
    "red_light", description="Red light: a red light for the ego lane, ahead on the right, within 10 m")
relative_angle = AngleAffordance(
    "relative_angle", loss_weight=2.0,
    description="Relative angle psi (rad) from the heading to the route point 5 m ahead, > 0 right; L1 with weight 2")
