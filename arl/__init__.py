"""arl: action-based representation learning for autonomous driving."""

__version__ = "0.1.0"

import os as _os

# Torch's CPU threads spin while they wait for each other. On a machine whose cores are
# also busy with anything else (a loader worker, another job), a spinning thread whose
# partner is descheduled wastes its slice: 2 threads then train the tiny encoder 6x
# slower than 1 (66 against 406 images/s, measured on the 2-core development machine).
# Sleeping waits cost little when the cores are idle. Set before torch starts OpenMP;
# a value the user exports wins.
_os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from arl.sim.envs import register_envs as _register_envs; _register_envs()  # noqa: E702  gym ids arl/Town01-v0, ...
