"""One log stream while a run trains.

Lightning adds its own console handler; under Hydra, whose root handlers also print and
write the run's log file, every line would appear twice. For the run, Lightning's loggers
hand their records to the root logger only; afterwards they are as they were, so that
a process that trains (a test, a notebook) keeps its own logging set-up.
"""

from __future__ import annotations

import contextlib
import logging
from typing import Iterator

LIGHTNING_LOGGERS = ("lightning", "lightning.pytorch", "lightning.fabric")


@contextlib.contextmanager
def one_log_stream() -> Iterator[None]:
    loggers = [logging.getLogger(name) for name in LIGHTNING_LOGGERS]
    saved = [(list(lg.handlers), lg.propagate) for lg in loggers]
    for lg in loggers:
        for handler in list(lg.handlers):
            lg.removeHandler(handler)
        lg.propagate = True
    try:
        yield
    finally:
        for lg, (handlers, propagate) in zip(loggers, saved):
            for handler in list(lg.handlers):
                lg.removeHandler(handler)
            for handler in handlers:
                lg.addHandler(handler)
            lg.propagate = propagate
