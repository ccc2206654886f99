"""User errors end a command with one line, not a traceback."""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
from pathlib import Path

from arl.atomic import WriteError
from arl.config import ConfigError
from arl.data.format import DatasetError
from arl.drive.agent import AgentError
from arl.registry import PluginError

USER_ERRORS = (ConfigError, DatasetError, PluginError, FileNotFoundError, WriteError, AgentError)


def one_line(exc: BaseException) -> str:
    """The message of a user error, an OSError's as 'PATH: reason'; one raised in a
    DataLoader worker comes back with the worker's traceback in it (torch's ``Caught ...
    in DataLoader worker``), whose last line is the message itself."""
    if isinstance(exc, OSError) and exc.filename and exc.strerror:  # not '[Errno 2] No such file ...'
        return f"{exc.filename}: {exc.strerror.lower()}"
    text = str(exc)
    if text.startswith("Caught ") and "\nOriginal Traceback" in text:
        last = text.rstrip().splitlines()[-1]
        return last.split(": ", 1)[1] if ": " in last else last
    return text


@contextlib.contextmanager
def friendly_errors(on_error=None):
    """A user error ends the command with its one line and exit status 2, after
    ``on_error()`` where given."""
    try:
        yield
    except USER_ERRORS as exc:
        if on_error is not None:
            on_error()
        print(f"error: {one_line(exc)}", file=sys.stderr)
        raise SystemExit(2) from None


def check_run_folder(folder: str) -> Path:
    """Stop with one line when the run folder ``folder`` (``out_dir``, as given or by
    default) cannot be created: Hydra makes it before any stage code runs and reports a
    failure there as a traceback. Returns the nearest folder that exists already: what
    Hydra makes below it is the run's, to take away again if a user error stops it."""
    path = Path(folder).expanduser().absolute()
    probe = path
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    if not probe.is_dir():
        print(f"error: out_dir={path}: {probe} is not a folder", file=sys.stderr)
        raise SystemExit(2)
    if not os.access(probe, os.W_OK | os.X_OK):
        print(f"error: out_dir={path}: {probe} is not writable", file=sys.stderr)
        raise SystemExit(2)
    return probe


class OneLineParser(argparse.ArgumentParser):
    """A command line argparse refuses is one line, as arl's other user errors, rather
    than the usage (two dozen lines for ``arl bench``) and the error."""

    def error(self, message: str):
        commands = [a for a in self._actions if isinstance(a, argparse._SubParsersAction)]
        if commands and message.startswith("the following arguments are required"):  # a bare "arl" or "arl data"
            message = f"needs a command: {', '.join(commands[0].choices)}"
        print(f"error: {self.prog}: {message} (--help shows the usage)", file=sys.stderr)
        raise SystemExit(2)


def count(minimum: int):
    """An argparse type: a whole number >= ``minimum`` (``--frames 0`` was a matplotlib
    traceback, ``arl data synth --episodes 0`` an empty dataset)."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = None
        if value is None or value < minimum:
            raise argparse.ArgumentTypeError(f"must be a whole number >= {minimum}, not {text!r}")
        return value

    return parse
