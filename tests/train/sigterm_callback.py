"""A callback that sends SIGTERM at a given step: a pre-emption that lands mid-training at
a known point (a test module, imported by Hydra from PYTHONPATH). ``group``: to the whole
process group, loader workers included, as SLURM and terminals send it."""

import os
import signal

import lightning as L


class SigtermAt(L.Callback):
    def __init__(self, step: int, group: bool = False):
        self.step, self.group = step, group

    def on_train_batch_end(self, trainer, pl_module, outputs, batch, batch_idx):
        if trainer.global_step == self.step:
            if self.group:
                os.killpg(os.getpgrp(), signal.SIGTERM)
            else:
                os.kill(os.getpid(), signal.SIGTERM)
