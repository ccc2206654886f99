"""An experiment's ``summary.json``: the time and size of every stage over all its invocations."""

from __future__ import annotations

import json
import shlex
import sys
import time
from pathlib import Path

from arl.atomic import write_bytes


class Summary:
    """The experiment's ``summary.json``, rewritten after every stage: a resumed run keeps
    the stage times of the invocations before it, an interrupted one those it finished,
    so ``seconds`` is the whole experiment's time however often it was started. The
    stages' sizes (``stage_sizes``: kind and units) let later runs estimate theirs."""

    def __init__(self, path: Path, cfg, report: Path):
        old = json.loads(path.read_text()) if path.exists() else {}
        if old.get("scale") not in (None, cfg.scale.name):  # another scale in the same folder: start over
            old = {}
        self.path, self.t0 = path, time.perf_counter()
        self.invocation = {"started": time.strftime("%Y-%m-%dT%H:%M:%S"), "seconds": 0.0, "stages": [],
                           "finished": False,
                           "command": " ".join(shlex.quote(a) for a in ["arl-experiment", *sys.argv[1:]])}
        self.data = {"experiment": cfg.name, "scale": cfg.scale.name, "seconds": 0.0,
                     "stage_seconds": dict(old.get("stage_seconds", {})),
                     "stage_sizes": dict(old.get("stage_sizes", {})), "report": str(report),
                     "invocations": [*old.get("invocations", []), self.invocation]}

    def stage_done(self, stage: str, seconds: float, size=None) -> None:
        stages = self.data["stage_seconds"]
        stages[stage] = stages.get(stage, 0.0) + seconds
        if size is not None:  # an estimate.Size
            self.data["stage_sizes"][stage] = {"kind": size.kind, "units": size.units}
        self.invocation["stages"].append(stage)
        self.write()

    def write(self, finished: bool = False) -> dict:
        self.invocation["seconds"] = time.perf_counter() - self.t0
        self.invocation["finished"] = finished
        self.data["seconds"] = sum(i["seconds"] for i in self.data["invocations"])
        write_bytes(self.path, json.dumps(self.data, indent=1).encode(), what="the experiment's summary")
        return self.data
