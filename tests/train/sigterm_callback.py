"""A callback that sends its own process SIGTERM at a given step: a pre-emption that
lands mid-training at a known point (a test module, imported by Hydra from PYTHONPATH)."""

import os
import signal

import lightning as L


class SigtermAt(L.Callback):
    def __init__(self, step: int):
        self.step = step

    def on_train_batch_end(self, trainer, pl_module, outputs, batch, batch_idx):
        if trainer.global_step == self.step:
            os.kill(os.getpid(), signal.SIGTERM)
