"""arl-train's run() in-process: what it changes in the process is undone when it ends."""

import logging

from arl.train.logs import LIGHTNING_LOGGERS
from arl.train.run import run

from arl.testing.compose import stage_config


def test_a_run_leaves_lightnings_log_handlers_as_they_were(frames_data, tmp_path):
    loggers = [logging.getLogger(name) for name in LIGHTNING_LOGGERS]
    propagate = loggers[1].propagate
    mine = logging.NullHandler()  # a set-up of the process's own, which the run must keep
    loggers[0].addHandler(mine)
    loggers[1].propagate = False
    before = [(list(lg.handlers), lg.propagate) for lg in loggers]
    try:
        cfg = stage_config("train", tmp_path / "run", f"data.train={frames_data}", "debug=default",
                           "trainer.max_steps=2", "callbacks.progress.refresh_rate=0")
        result = run(cfg, tmp_path / "run")
        assert result["steps"] == 2 and (tmp_path / "run" / "encoder.pt").exists()
        assert [(list(lg.handlers), lg.propagate) for lg in loggers] == before
    finally:
        loggers[0].removeHandler(mine)
        loggers[1].propagate = propagate
