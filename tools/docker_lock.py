"""Writes the Docker images' lock files: every distribution each image installs, at one
version and with the sha256 of the file pip picks, from pip's own resolver.

    python tools/docker_lock.py             # keeps the locked versions that still resolve
    python tools/docker_lock.py --upgrade   # the newest versions pyproject.toml allows

The hashes are those of the files pip picks for the images' platform, CPython 3.11 on
x86-64 Linux with glibc 2.36 (Debian bookworm, their base image), so it refuses to run
elsewhere; docker/README.md runs it in the base image itself. It resolves against PyPI
alone, whatever this machine's pip configuration says (mirrors, caps). It writes:

- ``docker/requirements-build.txt``: setuptools, wheel and hatchling, which build arl and
  the locks' one sdist (antlr4-python3-runtime); both images install it first;
- ``docker/requirements-cpu.txt``, ``docker/requirements-cuda.txt``: the rest of each
  image (``.[dev,cluster]`` and ``.[wandb,cluster]``), the CUDA one with PyPI's torch,
  whose wheels carry CUDA 12;
- ``docker/requirements-torch-cpu.txt``: the CPU builds of the same torch and
  torchvision, from PyTorch's CPU index, with their hashes when that index answers.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCKER = ROOT / "docker"
BUILD = ("setuptools", "wheel", "hatchling")
IMAGES = {"cpu": ".[dev,cluster]", "cuda": ".[wandb,cluster]"}
TORCH = ("torch", "torchvision")
CPU_INDEX = "https://download.pytorch.org/whl/cpu"
CUDA_ONLY = re.compile(r"^(nvidia-.*|triton)$")  # what PyPI's torch needs beyond the CPU build's needs
PLATFORM = ((3, 11), "x86_64", "2.36")


def canonical(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def lock_file(name: str) -> Path:
    return DOCKER / f"requirements-{name}.txt"


def locked_versions() -> dict[str, str]:
    """``name==version`` of every lock file there is (their hashes aside)."""
    pins = {}
    for path in DOCKER.glob("requirements-*.txt"):
        for match in re.finditer(r"^([A-Za-z0-9_.-]+)==([^\s\\;+]+)", path.read_text(), re.M):
            pins[canonical(match[1])] = match[2]
    return pins


def pip(*args: str) -> list[str]:
    cert = ["--cert", os.environ["PIP_CERT"]] if os.environ.get("PIP_CERT") else []
    return [sys.executable, "-m", "pip", "install", "--isolated", "--disable-pip-version-check", *cert, *args]


def resolve(requirements: list[str], pins: dict[str, str], index: str = "https://pypi.org/simple",
            no_deps: bool = False, quiet: bool = False) -> list[dict]:
    """pip's report of what ``pip install requirements`` would install here, from scratch."""
    with tempfile.TemporaryDirectory() as tmp:
        constraints, report = Path(tmp) / "constraints.txt", Path(tmp) / "report.json"
        constraints.write_text("".join(f"{n}=={v}\n" for n, v in sorted(pins.items()) if n != "arl"))
        command = pip("--dry-run", "--ignore-installed", "--quiet", "--index-url", index, "--report", str(report),
                      "-c", str(constraints), *(["--no-deps"] if no_deps else []), *requirements)
        subprocess.run(command, check=True, cwd=ROOT, capture_output=quiet)
        return json.loads(report.read_text())["install"]


def requirement_graph(items: list[dict]) -> dict[str, set[str]]:
    """What each item requires here: markers evaluated with the extras asked of it, by the
    command (a root's ``requested_extras``) or by the items that require it (``fsspec[http]``)."""
    try:
        from packaging.requirements import Requirement
    except ImportError:  # the base image has no packaging but pip's own copy
        from pip._vendor.packaging.requirements import Requirement

    requires = {canonical(i["metadata"]["name"]): [Requirement(t) for t in i["metadata"].get("requires_dist") or []]
                for i in items}
    extras = {canonical(i["metadata"]["name"]): set(i.get("requested_extras") or []) for i in items}
    graph: dict[str, set[str]] = {}
    while True:
        before = {name: set(e) for name, e in extras.items()}
        for name, reqs in requires.items():
            asked = extras.get(name) or set()
            graph[name] = set()
            for req in reqs:
                if req.marker is None or any(req.marker.evaluate({"extra": e}) for e in asked | {""}):
                    child = canonical(req.name)
                    graph[name].add(child)
                    extras.setdefault(child, set()).update(req.extras)
        if extras == before:
            return graph


def render(items: list[dict], keep: set[str], via: dict[str, set[str]], header: str) -> str:
    lines = [f"# {line}".rstrip() for line in header.strip().splitlines()]
    for item in sorted(items, key=lambda i: canonical(i["metadata"]["name"])):
        name = canonical(item["metadata"]["name"])
        if name not in keep:
            continue
        hashes = (item["download_info"].get("archive_info") or {}).get("hashes", {})
        line = f"{name}=={item['metadata']['version']}"
        if "sha256" in hashes:
            line += f" \\\n    --hash=sha256:{hashes['sha256']}"
        lines.append(line)
        parents = sorted(via.get(name, ())) or ["(asked for)"]
        lines.append(f"    # via {', '.join(parents)}")
    return "\n".join(lines) + "\n"


def parents_of(items: list[dict], roots: dict[str, str]) -> dict[str, set[str]]:
    via: dict[str, set[str]] = {}
    for parent, children in requirement_graph(items).items():
        for child in children:
            via.setdefault(child, set()).add(parent)
    for name, who in roots.items():
        via.setdefault(name, set()).add(who)
    return via


def check_platform() -> None:
    version, machine, glibc = PLATFORM
    here = (sys.version_info[:2], platform.machine(), platform.libc_ver()[1])
    if sys.platform != "linux" or here != (version, machine, glibc):
        sys.exit(f"error: the images run CPython {version[0]}.{version[1]} on {machine} Linux with glibc {glibc}, "
                 f"this is {sys.platform} {here}: pip would pick other files; run this in the base image "
                 f"(docker/README.md)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--upgrade", action="store_true", help="ignore the locked versions")
    args = parser.parse_args()
    check_platform()
    pins = {} if args.upgrade else locked_versions()

    build = resolve(list(BUILD), pins)
    build_names = {canonical(i["metadata"]["name"]) for i in build}
    pins.update({canonical(i["metadata"]["name"]): i["metadata"]["version"] for i in build})
    build_parents = parents_of(build, {n: "the image build" for n in BUILD})
    lock_file("build").write_text(render(build, build_names, build_parents, f"""
{lock_file('build').relative_to(ROOT)}: written by tools/docker_lock.py, do not edit.
What builds arl and the one sdist of the locks; both Dockerfiles install it first, with
pip install --no-deps --require-hashes.
"""))

    for image, target in IMAGES.items():
        items = resolve([*TORCH, target, *BUILD], pins)
        versions = {canonical(i["metadata"]["name"]): i["metadata"]["version"] for i in items}
        pins.update(versions)
        names = set(versions) - build_names
        how = "PyPI's torch, whose wheels carry CUDA 12"
        if image == "cpu":
            names -= {n for n in names if CUDA_ONLY.match(n)} | set(TORCH)
            how = f"torch and torchvision from {lock_file('torch-cpu').name}"
        names.discard("arl")
        roots = {name: f"docker/Dockerfile.{image}" for name in TORCH}
        lock_file(image).write_text(render(items, names, parents_of(items, roots), f"""
{lock_file(image).relative_to(ROOT)}: written by tools/docker_lock.py, do not edit.
Everything docker/Dockerfile.{image} installs besides {lock_file('build').name}:
arl{target[1:]}, {how};
for CPython 3.11 on x86-64 Linux, with pip install --no-deps --require-hashes.
"""))
        if image == "cpu":
            write_torch_cpu({n: versions[n] for n in TORCH})


def write_torch_cpu(versions: dict[str, str]) -> None:
    """The CPU builds of the locked torch and torchvision, hashed if PyTorch's index answers."""
    wanted = [f"{n}=={v}+cpu" for n, v in versions.items()]
    try:
        items = resolve([*wanted, "--timeout", "20", "--retries", "1"], {}, index=CPU_INDEX, no_deps=True, quiet=True)
    except subprocess.CalledProcessError:
        print(f"warning: {CPU_INDEX} did not answer: {lock_file('torch-cpu').name} pins versions without hashes",
              file=sys.stderr)
        items = [{"metadata": {"name": w.split("==")[0], "version": w.split("==")[1]}, "download_info": {}}
                 for w in wanted]
    lock_file("torch-cpu").write_text(render(items, set(versions), {n: {"the CPU image"} for n in versions}, f"""
{lock_file('torch-cpu').relative_to(ROOT)}: written by tools/docker_lock.py, do not edit.
The CPU builds of torch and torchvision (PyPI's carry CUDA, several GB), installed by
docker/Dockerfile.cpu from {CPU_INDEX}
with --no-deps (their dependencies are in requirements-cpu.txt). A line without a hash:
that index did not answer where this file was written.
"""))


if __name__ == "__main__":
    main()
