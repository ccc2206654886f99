"""The package installs beside arl in a fresh environment and registers both objectives."""

import os
import site
import subprocess
import sys
from pathlib import Path

import pytest

from peers_cli import run

PACKAGE = Path(__file__).resolve().parents[1]
ARL = PACKAGE.parents[1]


@pytest.mark.slow  # over 8 s (pytest --durations); .ci/run runs it
def test_installs_in_a_fresh_venv(tmp_path):
    """``pip install`` of arl and of this package; ``arl plugins`` then lists both
    objectives from this distribution, and Hydra finds their configs."""
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)], check=True)
    bin_dir = venv / "bin"
    # the packages of the environment running the tests (torch, the build backend) are the new
    # one's base, as where they are installed system-wide: run from a venv, --system-site-packages
    # alone reaches past it to the bare interpreter's
    purelib = run(str(bin_dir / "python"), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])").stdout
    Path(purelib.strip(), "tests_base_env.pth").write_text("\n".join(site.getsitepackages()) + "\n")
    for source in (ARL, PACKAGE):
        # a plain (not editable) install: hatchling builds it from the dev extra's copy, where
        # an editable one would also need the 'editables' package, which nothing installs
        run(str(bin_dir / "python"), "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation",
            str(source))
    env = {**os.environ, "PATH": f"{bin_dir}{os.pathsep}{os.environ['PATH']}", "VIRTUAL_ENV": str(venv)}
    env.pop("PYTHONPATH", None)
    listing = run(str(bin_dir / "arl"), "plugins", "objectives", env=env).stdout
    rows = {line.split()[0]: line for line in listing.splitlines()[1:] if line.strip()}
    assert "[arl-peers]" in rows["aco"] and "[arl-peers]" in rows["ego_motion"] and "[arl]" in rows["bc"]
    assert "BROKEN" not in listing
    cfg = run(str(bin_dir / "arl-train"), "objective=ego_motion", "data.train=unused", "--cfg", "job", env=env).stdout
    assert "name: ego_motion" in cfg and "yaw_weight: 10.0" in cfg
