"""The layers of docs/architecture.md: no module of arl imports a higher layer than its
own, and every stage's config is checked against its schema without importing torch.

``LAYERS`` is the one statement of the layer order (the doc points here): bottom first,
each entry a layer of arl's top-level modules and packages. A module may import its own
package and the packages of lower layers only; imports inside functions count as well
as those at module level."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ARL = Path(__file__).resolve().parent.parent / "arl"

#: bottom first: a package may import only its own and those of the layers below it
LAYERS = (
    ("words",),  # the shared vocabulary: commands, action keys, weathers, traffic, ...
    ("atomic", "compiled", "progress", "registry"),  # files written whole, numba kernels, progress bars, registries
    ("config",),  # config folders, building plugins strictly, type hints as config values
    ("schema",),  # the stage schemas, checked without torch
    ("sim",),  # ARL-Town
    ("data",),  # the dataset format, its readers and writers
    ("nn",),  # encoders, losses
    ("objectives",),  # what every pre-training objective shares
    ("collect", "train"),  # the stages, in the order they import each other
    ("report",),  # reads run folders as files; probe's affordances name its columns
    ("probe",),
    ("drive",),
    ("experiment",),  # runs the stages and reads the report
    ("plugins",),  # the built-in plugins, on top of the stages they plug into
    ("bench", "testing"),  # benchmarks, the plugin contract tests
    ("cli",),  # the console scripts
    ("api", "arl"),  # what a plugin author imports; arl/__init__.py (registers the gym ids)
)
RANK = {name: rank for rank, layer in enumerate(LAYERS) for name in layer}

#: upward imports allowed for now, each as (file, module) with the issue that removes it;
#: one listed here that is gone fails too, so that the list only shrinks. Empty since
#: issue 36 took out the last two (arl/report/findings.py imported arl.drive.report and
#: arl.experiment.stages).
KNOWN_UPWARD: set[tuple[str, str]] = set()


def package_of(module: str) -> str:
    """'arl.sim.world' -> 'sim'; 'arl' -> 'arl' (the package's own __init__)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "arl"


def module_name(path: Path) -> tuple[str, list[str]]:
    """(the module's dotted name, the package a relative import starts from)."""
    parts = list(path.relative_to(ARL.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
        return ".".join(parts), parts
    return ".".join(parts), parts[:-1]


def arl_imports(path: Path):
    """(line, imported module, inside a function) of every import of arl in ``path``."""
    tree = ast.parse(path.read_text(), str(path))
    _, package = module_name(path)
    in_function = {id(n) for f in ast.walk(tree) if isinstance(f, (ast.FunctionDef, ast.AsyncFunctionDef))
                   for n in ast.walk(f) if isinstance(n, (ast.Import, ast.ImportFrom))}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = ".".join(package[:len(package) - node.level + 1])
                names = [f"{base}.{node.module}"] if node.module else [f"{base}.{a.name}" for a in node.names]
            elif node.module == "arl":
                names = [f"arl.{a.name}" for a in node.names]
            else:
                names = [node.module]
        else:
            continue
        for name in names:
            if name == "arl" or name.startswith("arl."):
                yield node.lineno, name, id(node) in in_function


def edges():
    """(file, line, from package, to package, imported module, inside a function), between packages."""
    for path in sorted(ARL.rglob("*.py")):
        source = package_of(module_name(path)[0])
        for line, name, local in arl_imports(path):
            target = package_of(name)
            if target != source:
                yield path.relative_to(ARL.parent).as_posix(), line, source, target, name, local


def test_every_package_has_a_layer():
    packages = {package_of(module_name(p)[0]) for p in ARL.rglob("*.py")}
    assert not packages - set(RANK), f"add these to LAYERS (and docs/architecture.md): {sorted(packages - set(RANK))}"
    assert not set(RANK) - packages, f"LAYERS names packages arl no longer has: {sorted(set(RANK) - packages)}"


def test_no_import_points_up():
    """A package imports only lower layers (the same layer neither: collect and train,
    bench and testing, api and arl stay independent of each other)."""
    upward, known = [], set()
    for file, line, source, target, name, _ in edges():
        if RANK[target] >= RANK[source]:
            if (file, name) in KNOWN_UPWARD:
                known.add((file, name))
            else:
                upward.append(f"{file}:{line}: {source} imports {name} ({target} is not below {source})")
    assert not upward, "imports that point up the layers of docs/architecture.md:\n" + "\n".join(upward)
    assert known == KNOWN_UPWARD, f"gone, take them out of KNOWN_UPWARD: {sorted(KNOWN_UPWARD - known)}"


def test_the_words_import_nothing():
    tree = ast.parse((ARL / "words.py").read_text())
    assert not [n for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom))]


#: what each stage's config needs from the command line to be complete
GIVEN = {"train": ["data.train=DATA"], "report": ["runs=RUNS"],
         "probe": ["encoder_ckpt=RUN/encoder.pt", "data.train=LABELLED", "data.test=TEST"]}
#: stage -> (its config in conf/, its schema)
SCHEMAS = {"collect": ("collect", "arl.schema.collect:Collect"), "train": ("train", "arl.schema.train:Train"),
           "probe": ("probe", "arl.schema.probe:Probe"), "drive": ("drive", "arl.schema.drive:Drive"),
           "report": ("report", "arl.schema.report:Report"),
           "experiment": ("reproduce", "arl.schema.experiment:Experiment")}
CHECK = """
import importlib, sys
from arl.schema.typed import typed
from arl.testing.compose import stage_config
module, name = {schema!r}.split(":")
typed(stage_config({config!r}, {run!r}, *{given!r}), getattr(importlib.import_module(module), name))
heavy = sorted(m for m in ("torch", "lightning", "torchvision", "highway_env", "pygame") if m in sys.modules)
print(" ".join(heavy) or "light")
"""


@pytest.mark.parametrize("stage", sorted(SCHEMAS))
def test_a_stage_config_is_checked_without_torch(stage, tmp_path):
    """The stage's config composed as its console script composes it, and typed by its schema."""
    config, schema = SCHEMAS[stage]
    code = CHECK.format(schema=schema, config=config, given=GIVEN.get(stage, []), run=str(tmp_path / "run"))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["light"], f"checking {stage}'s config imported {out.stdout.strip()}"
