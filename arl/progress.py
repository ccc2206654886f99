"""Progress bars of the commands that take a while (the data tools, arl-report,
attention maps): tqdm on stderr, so that stdout keeps the command's result (a table,
JSON lines), and shown only on a terminal unless asked for: ``enabled=True`` shows it
anyway (arl-experiment reads a stage's bar from a pipe), ``False`` never.
"""

from __future__ import annotations

import sys


def bar(iterable=None, *, total=None, desc: str | None = None, unit: str = "it", enabled: bool | None = None,
        **kw):
    from tqdm import tqdm  # lazy: the bottom layer imports no third-party module until a bar is drawn

    return tqdm(iterable, total=total, desc=desc, unit=unit, file=sys.stderr, dynamic_ncols=True,
                disable=None if enabled is None else not enabled, **kw)
