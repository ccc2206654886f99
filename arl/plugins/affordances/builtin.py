"""The paper's four affordances, registered like any third-party one (the affordance
agent's controller reads them by these names)."""

from arl.probe.affordance import AngleAffordance, BinaryAffordance

pedestrian_hazard = BinaryAffordance(
    "pedestrian_hazard", title="hp", near_key="labels.pedestrian_distance",
    description="Pedestrian hazard: a pedestrian in the ego lane closer than 10 m")
vehicle_hazard = BinaryAffordance(
    "vehicle_hazard", title="hv", near_key="labels.vehicle_distance",
    description="Vehicle hazard: a vehicle ahead in the ego lane closer than 10 m")
red_light = BinaryAffordance(
    "red_light", title="hr", near_key="labels.light_distance",
    description="Red light: a red light for the ego lane, ahead on the right, within 10 m")
# the paper's tables name their one angle by regime alone ("MAE° left")
relative_angle = AngleAffordance(
    "relative_angle", loss_weight=2.0, title="",
    description="Relative angle psi (rad) from the heading to the route point 5 m ahead, > 0 right; L1 with weight 2")
