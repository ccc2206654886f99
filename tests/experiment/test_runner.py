"""arl-experiment's runner: stage logs, failures with their last lines, estimates, status."""

import io
import json
import os
import sys

import pytest
from omegaconf import OmegaConf

from arl.config import ConfigError
from arl.experiment.estimate import Estimates, Size, duration, preset_frames, stage_records, stage_size
from arl.experiment.runner import Output, Runner, log_name
from arl.experiment.status import RUNNING, Lock, live_invocation, report
from arl.experiment.summary import Summary

CFG = OmegaConf.create({"name": "t", "scale": {"name": "mini"}})


def _py(code: str) -> list[str]:
    return [sys.executable, "-c", code]


def test_summary_keeps_the_stages_of_an_interrupted_invocation(tmp_path):
    """Each finished stage is in summary.json at once: a run that dies later keeps it."""
    path = tmp_path / "summary.json"
    for attempt in range(2):
        runner = Runner(tmp_path)
        runner(f"ok {attempt}", _py("pass"))
        runner(f"broken {attempt}", _py("raise SystemExit(3)"))
        runner(f"never {attempt}", _py("pass"))
        with pytest.raises(ConfigError, match=f"stage broken {attempt} failed"):
            runner.run(Summary(path, CFG, tmp_path / "report"))
    summary = json.loads(path.read_text())
    assert [i["stages"] for i in summary["invocations"]] == [["ok 0"], ["ok 1"]]
    assert not any(i["finished"] for i in summary["invocations"])
    assert set(summary["stage_seconds"]) == {"ok 0", "ok 1"}
    assert summary["seconds"] == pytest.approx(sum(i["seconds"] for i in summary["invocations"]))
    assert not (tmp_path / RUNNING).exists()  # the lock goes with the invocation


def test_a_stage_log_holds_its_whole_output_and_a_failure_its_last_lines(tmp_path, caplog):
    code = ("import sys\n"
            "for i in range(30): print(f'line {i}')\n"
            "for p in range(5): sys.stderr.write(f'\\rbar {p}%'); sys.stderr.flush()\n"
            "sys.stderr.write('\\n'); print('error: the shard is bad', file=sys.stderr)\n"
            "print('hint: look at it'); raise SystemExit(4)")
    runner = Runner(tmp_path)
    runner("fine one", _py("print('hello from fine')"))
    runner("probe ten labels, bc", _py(code))
    with pytest.raises(ConfigError) as err:
        runner.run(Summary(tmp_path / "summary.json", CFG, tmp_path / "report"))
    log = tmp_path / "logs" / "probe_ten_labels_bc.log"
    assert str(err.value) == f"stage probe ten labels, bc failed (4): the shard is bad  [log: {log}]"
    text = log.read_text()
    assert f"\n$ {runner.stages[1].line}\n" in text  # the command, as it ran
    assert all(f"line {i}\n" in text for i in range(30)) and "bar 4%" in text and "\r" not in text
    assert "hello from fine" in (tmp_path / "logs" / "fine_one.log").read_text()
    failure = next(r.getMessage() for r in caplog.records if r.levelname == "ERROR")
    shown = failure.splitlines()[1:]
    assert len(shown) == 20 and shown[-1].strip() == "hint: look at it" and "line 29" in failure
    assert "line 10" not in failure  # only the last lines
    assert "[1/2] fine one" in (tmp_path / "commands.log").read_text()


def test_output_keeps_a_redrawn_line_once_and_shows_the_latest():
    fh = io.StringIO()
    out = Output(fh)
    out.feed(b"[2026-12-15 02:02:08,155][arl.probe][INFO] - features of x\n\rEpoch 0:  10%\rEpoch 0:  2")
    out.feed(b"0%\x1b[A")
    assert out.latest == "Epoch 0:  20%"
    out.feed(b"\rEpoch 0: 100%\n")
    out.close()
    lines = fh.getvalue().splitlines()
    assert lines == ["[2026-12-15 02:02:08,155][arl.probe][INFO] - features of x", "Epoch 0:  10%", "Epoch 0: 100%"]


def test_log_names_are_file_safe():
    assert log_name("drive bc end_to_end town02 new") == "drive_bc_end_to_end_town02_new.log"
    assert log_name("probe ten labels, Behaviour/Cloning") == "probe_ten_labels_Behaviour_Cloning.log"


def test_stage_sizes_come_from_their_commands():
    assert preset_frames("mini_t1_20h") == 2400  # 10 episodes x 240 frames, over paper_t1_20h's defaults
    assert stage_size("collect mini_t1_20h", ["arl-collect", "dataset=mini_t1_20h"]) == Size("collect", 2400)
    assert stage_size("subset one_percent", ["arl", "data", "subset", "data/mini_t1_20h", "--fraction", "0.2"]) \
        == Size("subset", 2400)
    train = ["arl-train", "-m", "objective=none,bc,inverse", "seed=0,1", "trainer.max_steps=300", "data.batch_size=64"]
    assert stage_size("pretrain expert", train) == Size("pretrain", 3 * 2 * 300 * 64)
    assert stage_size("probe bc", ["arl-probe", "-m", "seed=0,1,2", "mode=finetune", "steps=300"]) \
        == Size("probe finetune", 900)
    drive = ["arl-drive", "-m", "traffic=empty,regular,dense", "weather=new", "routes=10", "repetitions=1"]
    assert stage_size("drive bc town02 new", drive) == Size("drive", 3 * 10 * 2)
    assert stage_size("drive bc town02 new", [*drive, "weathers_per_route=one"]) == Size("drive", 3 * 10)


def test_estimates_use_the_same_stage_then_its_kind_then_defaults(tmp_path):
    sibling = tmp_path / "table1_mini"
    sibling.mkdir()
    (sibling / "summary.json").write_text(json.dumps({
        "scale": "mini", "stage_seconds": {"collect mini_t1_50h": 70.0, "pretrain expert": 410.0},
        "stage_sizes": {"collect mini_t1_50h": {"kind": "collect", "units": 6000},
                        "pretrain expert": {"kind": "pretrain", "units": 100000}}}))
    (tmp_path / "other_paper").mkdir()
    (tmp_path / "other_paper" / "summary.json").write_text(json.dumps(
        {"scale": "paper", "stage_seconds": {"collect mini_t1_50h": 1.0}}))
    est = Estimates(stage_records(tmp_path / "quickstart_mini", "mini"))
    assert est.seconds("collect mini_t1_50h", Size("collect", 6000)) == 70.0  # the same stage ran
    assert est.seconds("collect mini_t1_20h", Size("collect", 2400)) == pytest.approx(10 + 2400 * 60 / 6000)
    assert est.seconds("pretrain other", Size("pretrain", 50000)) == pytest.approx(10 + 200)
    assert est.seconds("drive x", Size("drive", 30)) == pytest.approx(10 + 30 * 6.0)  # nothing ran: the default
    est.add("drive x", Size("drive", 30), 100.0)
    assert est.seconds("drive y", Size("drive", 60)) == pytest.approx(10 + 60 * 90 / 30)


def test_duration_reads_as_a_person_would():
    assert [duration(s) for s in (4.4, 185, 7620)] == ["4 s", "3 min 05 s", "2 h 07 min"]


def test_status_names_done_running_and_left(tmp_path):
    runner = Runner(tmp_path)
    runner("collect mini_t1_20h", _py("pass"))
    runner.run(Summary(tmp_path / "summary.json", CFG, tmp_path / "report"))
    left = Runner(tmp_path)
    left("pretrain expert", ["arl-train", "-m", "objective=bc", "trainer.max_steps=300", "data.batch_size=64"])
    left("report", ["arl-report"])
    text = report("t", tmp_path, "mini", left.stages)
    assert "running: nothing" in text
    assert "done: 1 stages" in text and "collect mini_t1_20h" in text
    assert "left: 2 stages" in text and "pretrain expert" in text
    with Lock(tmp_path) as lock:
        lock.stage(1, 2, "pretrain expert", tmp_path / "logs" / "pretrain_expert.log")
        assert live_invocation(tmp_path)["pid"] == os.getpid()
        text = report("t", tmp_path, "mini", left.stages)
        assert f"running: pid {os.getpid()}" in text and "stage 1/2 pretrain expert" in text
        assert "pretrain expert" in text.splitlines()[-2] and text.splitlines()[-2].endswith("(running)")
        with pytest.raises(ConfigError, match="another arl-experiment .* runs in this folder"):
            Lock(tmp_path).__enter__()
    assert live_invocation(tmp_path) is None


def test_a_lock_of_a_dead_invocation_does_not_count(tmp_path):
    import socket
    import subprocess

    proc = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    (tmp_path / RUNNING).write_text(json.dumps({"pid": int(proc.stdout), "host": socket.gethostname()}))
    assert live_invocation(tmp_path) is None
    with Lock(tmp_path):
        pass
