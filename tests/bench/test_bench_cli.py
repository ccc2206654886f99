"""`arl bench`: stdout holds the JSON lines and nothing else."""

import json
import subprocess
import sys

import pytest

from cli_helpers import run_cli

LEAKS = """
import json, os, subprocess, sys
from tqdm import tqdm
from arl.cli.bench import rows_out

with rows_out() as out:
    print("a print")
    os.write(1, b"written to fd 1\\n")
    subprocess.run([sys.executable, "-c", "print('a child process')"])
    for _ in tqdm(range(3), file=sys.stdout, desc="a bar on stdout"):
        pass
    print(json.dumps({"name": "row"}), file=out, flush=True)
print("after")
"""


def test_rows_out_sends_everything_else_to_stderr():
    proc = subprocess.run([sys.executable, "-c", LEAKS], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == '{"name": "row"}\nafter\n'  # stdout is stdout again after the block
    for leak in ("a print", "written to fd 1", "a child process", "a bar on stdout"):
        assert leak in proc.stderr


@pytest.mark.cli
@pytest.mark.slow  # 10-40 s of training on a shared 2-core machine
def test_bench_stdout_parses_as_json_lines():
    """arl bench train runs Lightning in-process, whose progress bar draws on stdout."""
    proc = run_cli("arl", "bench", "train", "--encoders", "tiny", "--steps", "2", "--repeats", "1")
    rows = [json.loads(line) for line in proc.stdout.splitlines()]
    assert [r["name"] for r in rows] == ["train_tiny_bc"] and rows[0]["images_per_s"] > 0
    assert "Epoch 0" in proc.stderr
