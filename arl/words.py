"""The words every layer of arl shares: commands, action keys, affordances, weathers,
traffic levels, probe inputs and the other names and ranges more than one layer uses.

The simulator, the dataset format, the encoder, the stage schemas and the reports all name
a navigation command or a weather; each name is written here once, so that no layer keeps
a copy of it or imports a higher layer to learn it. This module is the bottom of the
import order (docs/architecture.md): plain tuples and numbers, importing nothing.

The values are those the datasets, the configs and the committed results were made with:
changing one changes them.
"""

#: the navigation commands, in the order of the encoder's one-hot and the env's index
COMMANDS = ("follow", "left", "right", "straight")
#: an action's columns, in the order of the action space, the datasets and the heads
ACTION_KEYS = ("steer", "throttle", "brake")
#: the paper's binary affordances (the hazards and the red light), then all four with psi
BINARY_AFFORDANCES = ("pedestrian_hazard", "vehicle_hazard", "red_light")
AFFORDANCES = BINARY_AFFORDANCES + ("relative_angle",)

#: the weathers: four to train in, two new ones; ``weather=`` also takes a set's name
TRAIN_WEATHERS = ("clear_noon", "wet_noon", "hard_rain_noon", "clear_sunset")
NEW_WEATHERS = ("wet_sunset", "soft_rain_sunset")
WEATHERS = TRAIN_WEATHERS + NEW_WEATHERS
WEATHER_SETS = {"train": TRAIN_WEATHERS, "new": NEW_WEATHERS, "all": WEATHERS}

#: the traffic levels of the paper's tables, in their order: the built-in towns' presets
#: (a town plugin may bring others; collection and the benchmark take any by name)
TRAFFIC = ("empty", "regular", "dense")

#: the simulator's step (20 fps)
FRAME_S = 0.05
#: who drives while a dataset is collected
POLICIES = ("expert", "random")
#: the expert's human-like behaviours and their ranges (arl.sim.ego.Expert); 0 turns one off
HUMAN_OPTIONS = {"reaction_s": (0, 5), "start_delay_s": (0, 30), "steer_noise": (0, 1), "steer_noise_peak": (0, 1),
                 "stop_short_m": (0, 5), "light_decel": (0, 8)}

#: where a loader decodes the JPEGs (arl.data.jpeg), and what it does with a bad sample
DECODE = ("workers", "device")
ON_ERROR = ("raise", "skip")

#: what a probe's heads see (``arl-probe inputs=``), how it trains, how it augments
INPUTS = ("joint", "image", "no_speed", "classes_on_image")
PROBE_MODES = ("linear", "finetune")
AUGMENTS = ("none", "photometric")
#: how fine-tuning weighs a class affordance's frames: by label, by (standing, label) cell, or by
#: (standing, its object in range, label) cell (arl.probe.fit.balance_weights)
BALANCES = ("label", "standing", "standing_near")

#: the benchmark's routes per town, and whether each route drives every weather or one
ROUTES_PER_TOWN = 25
WEATHERS_PER_ROUTE = ("all", "one")
