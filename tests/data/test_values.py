"""One set of value rules for the writer, the loader, the data tools and arl data check
(arl.data.values): every break is one line naming the file, the sample, the key and the value."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from arl.cli.main import main
from arl.data.check import check_dataset
from arl.data.datamodule import ShardDataModule
from arl.data.format import DatasetError
from arl.data.stats import dataset_stats
from arl.data.synthetic import episode, make_dataset
from arl.data.values import label_problem, read_meta, value_problem, value_problems
from arl.data.writer import write_shard

from shard_helpers import with_meta

KEY = "e000001_f000003"


@pytest.fixture(scope="module")
def clean(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("clean")
    make_dataset(out, episodes=2, frames_per_episode=10, episodes_per_shard=2)
    return out


def _damaged(clean: Path, tmp_path: Path, text) -> tuple[Path, Path]:
    return with_meta(clean, tmp_path / "data", "shard-000000.tar", KEY, text)


def _set(dotted: str, value):
    def text(meta):
        *path, last = dotted.split(".")
        target = meta
        for p in path:
            target = target[p]
        target[last] = value
        return json.dumps(meta)  # NaN and Infinity come out as the bare words Python writes
    return text


CASES = {
    "steer_7": (_set("action.steer", 7), "action.steer = 7 is outside [-1, 1]"),
    "speed_string": (_set("speed", "fast"), "speed is 'fast', not a number"),
    "hazard_2": (_set("affordances.vehicle_hazard", 2), "affordances.vehicle_hazard = 2 is not 0 or 1"),
    "speed_nan": (_set("speed", math.nan),
                  "meta.json: speed is NaN, which JSON does not allow (numbers must be finite)"),
    "label_inf": (_set("labels.vehicle_distance", -math.inf),
                  "meta.json: labels.vehicle_distance is -Infinity, which JSON does not allow"),
    "action_number": (_set("action", 3), "action is 3, not an object"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_a_bad_value_is_one_line_for_loader_tools_and_check(clean, tmp_path, case, capsys):
    text, phrase = CASES[case]
    data, shard = _damaged(clean, tmp_path, text)
    where = f"{shard}: sample '{KEY}': "
    dm = ShardDataModule(str(data), batch_size=4, num_workers=0)
    dm.setup()
    with pytest.raises(DatasetError) as info:
        list(dm.train_dataloader())
    assert str(info.value).startswith(where + phrase)
    with pytest.raises(DatasetError) as info:
        dataset_stats(data)
    assert str(info.value).startswith(where + phrase)
    problems = check_dataset(data)
    assert [str(p) for p in problems] == [str(p) for p in problems if str(p).startswith(where + phrase)] != []
    try:
        main(["data", "check", str(data)])
    except SystemExit as exc:
        assert exc.code == 1
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(where + phrase)


def test_skip_mode_leaves_the_bad_sample_out(clean, tmp_path):
    data, shard = _damaged(clean, tmp_path, _set("action.steer", 7))
    dm = ShardDataModule(str(data), batch_size=1, num_workers=0, on_error="skip")
    dm.setup()
    loader = dm.train_dataloader()
    with pytest.warns(UserWarning, match=f"sample '{KEY}': action.steer = 7"):
        keys = [k for b in loader for k in b["key"]]
    assert KEY not in keys and len(keys) == 19 and loader.stream.errors.skipped == 1


@pytest.mark.parametrize("change,phrase", [
    (lambda m: m.update(speed=math.nan), "speed is NaN, not a finite number"),
    (lambda m: m["labels"].update(vehicle_distance=math.inf),
     "labels.vehicle_distance is Infinity, not a finite number"),
    (lambda m: m["action"].update(steer=7.0), "action.steer = 7.0 is outside [-1, 1]"),
    (lambda m: m.update(command="reverse"), "command 'reverse' is not one of follow, left, right, straight"),
])
def test_the_writer_refuses_what_the_readers_would(tmp_path, change, phrase):
    frames = episode(0, 4, np.random.default_rng(0))
    change(frames[2]["meta"])
    with pytest.raises(DatasetError, match=rf"s.tar: sample .e000000_f000002.: {re.escape(phrase)}$"):
        write_shard(tmp_path / "s.tar", [frames])
    assert not list(tmp_path.iterdir())


def test_the_quick_check_agrees_with_the_full_list():
    """value_problem's shortcut passes exactly what value_problems finds clean."""
    meta = json.loads(json.dumps(episode(0, 2, np.random.default_rng(0))[1]["meta"]))
    assert value_problem(meta) is None and value_problems(meta) == []
    assert read_meta(json.dumps(meta).encode(), "w") == meta
    for key, bad in (("speed", True), ("speed", -0.1), ("time_s", math.inf), ("episode", 1.0), ("frame", -1),
                     ("collision", 0), ("labels", []), ("command", ["left"])):
        broken = {**meta, key: bad}
        assert value_problem(broken) == value_problems(broken)[0]
    for key, bad in (("steer", "0"), ("throttle", 1.5), ("brake", None)):
        assert value_problem({**meta, "action": {**meta["action"], key: bad}}).startswith(f"action.{key}")
    assert label_problem("binary", "x", True) is None and label_problem("binary", "x", 0.5) == "x = 0.5 is not 0 or 1"
    assert label_problem("regression", "y", math.nan) == "y = nan is not a finite number"
    assert label_problem("regression", "y", False) == "y = False is not a finite number"
