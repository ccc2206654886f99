"""User errors end a command with one line, not a traceback."""

from __future__ import annotations

import contextlib
import sys

from arl.config import ConfigError
from arl.data.format import DatasetError
from arl.registry import PluginError

USER_ERRORS = (ConfigError, DatasetError, PluginError, FileNotFoundError)


@contextlib.contextmanager
def friendly_errors():
    try:
        yield
    except USER_ERRORS as exc:
        print(f"error: {exc}", file=sys.stderr)
        raise SystemExit(2) from None
