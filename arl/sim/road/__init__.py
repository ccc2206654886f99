from arl.sim.road.builder import *  # noqa: F401,F403
