"""Every command and output shown in README.md and docs/*.md (not docs/results/) is run or
checked here, so an example cannot drift from the code (issue #37). Each fenced block is
marked by an HTML comment on the line before it (docs/contributing.md, "The docs test"):

- ``<!-- doc: run -->``: run for real; a ``console`` block's ``$ `` commands in a scratch
  folder, each one's output compared with the lines below it (``...`` matches anything); a
  ``pycon`` block as a doctest.
- ``<!-- doc: check -->``: each command checked without running it: an ``arl-<stage>``'s
  overrides composed with the real config and put through the stage's own checks (nothing
  written), an ``arl`` subcommand parsed by its parser, ``pip``/``pytest`` arguments held to
  pyproject.toml, scripts checked for existing.
- ``<!-- doc: output [slow] COMMAND -->``: COMMAND is run and the block's lines are found in
  its output, in order; ``slow`` ones only with ``-m slow``.
- ``<!-- doc: text -->`` (a diagram, a layout), ``<!-- doc: code -->`` (example source:
  parsed), ``<!-- doc: file -->`` (a file of plugins.md's example package) and ``<!-- doc: example -->``
  (commands with that package installed): tests/plugins/test_outside_packages.py writes the
  package out, installs it and runs those commands (at small sizes).
"""

from __future__ import annotations

import contextlib
import doctest
import io
import os
import re
import shlex
import subprocess
import tomllib
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
#: docs/architecture.md is kept by another page owner and not yet marked
UNMARKED_PAGES = {"architecture.md"}
PAGES = [ROOT / "README.md"] + sorted(p for p in (ROOT / "docs").glob("*.md") if p.name not in UNMARKED_PAGES)
KINDS = ("run", "check", "output", "text", "code", "file", "example")
#: console script -> the stage config it composes (conf/<stage>.yaml)
STAGE_OF_SCRIPT = {"arl-collect": "collect", "arl-train": "train", "arl-probe": "probe", "arl-drive": "drive",
                   "arl-report": "report", "arl-experiment": "reproduce"}


@dataclass
class Block:
    page: Path
    line: int          # of the opening fence, 1-based
    lang: str
    kind: str
    arg: str           # what follows the kind in the marker
    text: str

    @property
    def id(self) -> str:
        return f"{self.page.relative_to(ROOT)}:{self.line}"


def blocks(page: Path) -> list[Block]:
    """The fenced blocks of ``page`` with the marker before each (kind '' where none)."""
    lines = page.read_text().split("\n")
    found, i = [], 0
    while i < len(lines):
        m = re.match(r"^```(\S*)", lines[i])
        if not m:
            i += 1
            continue
        start, lang = i, m.group(1)
        j = i + 1
        while j < len(lines) and lines[j] != "```":
            j += 1
        marker = re.match(r"^<!-- doc: (\w+) ?(.*?) ?-->$", lines[start - 1]) if start else None
        found.append(Block(page, start + 1, lang, marker.group(1) if marker else "", marker.group(2) if marker else "",
                           "\n".join(lines[start + 1:j])))
        i = j + 1
    return found


ALL = [b for page in PAGES for b in blocks(page)]


def of_kind(*kinds: str) -> list:
    return [pytest.param(b, id=b.id) for b in ALL if b.kind in kinds]


def test_every_block_is_marked():
    unmarked = [f"{b.id} ({b.lang or 'no language'})" for b in ALL if b.kind not in KINDS]
    assert not unmarked, f"fenced blocks without a <!-- doc: KIND --> marker ({', '.join(KINDS)}): {unmarked}"


def test_no_indented_code_blocks():
    """An indented block cannot carry a marker: the pages use fences only."""
    for page in PAGES:
        inside, prev = False, ""
        for n, line in enumerate(page.read_text().split("\n"), 1):
            if line.startswith("```"):
                inside = not inside
            elif (not inside and line.startswith("    ") and not prev.strip()
                  and not line.lstrip().startswith(("-", "|"))):
                pytest.fail(f"{page.relative_to(ROOT)}:{n}: an indented code block; fence it and mark it")
            prev = line


def test_readme_is_a_front_page():
    readme = (ROOT / "README.md").read_text()
    assert len(readme.splitlines()) <= 160
    assert "![" in readme and "docs/contact_sheet_small.png" in readme
    # .ci/run runs the README's test command
    ci = (ROOT / ".ci" / "run").read_text()
    install = re.search(r"^(pip install -e '\.\[dev\]'.*?) && pytest$", readme, re.M)
    assert install and f"\n{install.group(1)}\n" in ci and "\npytest\n" in ci


def test_links_resolve():
    for page in PAGES:
        for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", page.read_text()):
            if not re.match(r"[a-z]+://", target):
                assert (page.parent / target).exists(), f"{page.relative_to(ROOT)}: link to {target} which is not there"


def test_words_table_is_written_once():
    tables = [p for p in PAGES if re.search(r"^## Words$", p.read_text(), re.M)]
    assert [p.name for p in tables] == ["index.md"]


# -- code ---------------------------------------------------------------------------------

@pytest.mark.parametrize("block", of_kind("code", "file"))
def test_code_parses(block):
    if block.kind == "file":
        assert block.text.startswith("# file: "), "a file block starts with '# file: <path>'"
    if block.lang == "python":
        compile(block.text, block.id, "exec")
    elif block.lang == "toml":
        tomllib.loads(block.text)
    elif block.lang == "yaml":
        yaml.safe_load(block.text)
    else:
        pytest.fail(f"{block.id}: a code block of {block.lang!r}: python, toml or yaml")


@pytest.mark.parametrize("block", of_kind("example"))
def test_example_package_commands(block):
    """The example package's commands, which tests/plugins/test_outside_packages.py runs:
    each of its stage commands is there."""
    assert block.page.name == "plugins.md"
    kit = (ROOT / "tests" / "plugins" / "test_outside_packages.py").read_text()
    for words in commands(block.text):
        if words[0] in STAGE_OF_SCRIPT:
            assert f'run_cli("{words[0]}", ' in kit, f"{words[0]} is not run by test_outside_packages.py"


# -- check: commands that are valid without being run ----------------------------------------

def commands(text: str) -> list[list[str]]:
    """The commands of a shell block: one per line (``&&`` splits), comments dropped."""
    out = []
    for line in text.splitlines():
        words = shlex.split(line, comments=True)
        while words:
            cut = words.index("&&") if "&&" in words else len(words)
            out.append(words[:cut])
            words = words[cut + 1:]
    return out


def _pyproject(path: Path) -> dict:
    return tomllib.loads((path / "pyproject.toml").read_text())


def check_pip(args: list[str]) -> None:
    assert args[0] == "install", args
    project = _pyproject(ROOT)
    deps = {re.match(r"[\w-]+", d).group(0) for d in project["project"]["dependencies"]}
    i = 1
    while i < len(args):
        a = args[i]
        if a == "-e":
            m = re.fullmatch(r"([^\[]+)(?:\[(.*)\])?", args[i + 1])
            folder = ROOT / m.group(1)
            assert (folder / "pyproject.toml").exists(), f"pip install -e {args[i + 1]}: no package there"
            extras = _pyproject(folder)["project"].get("optional-dependencies", {})
            for extra in filter(None, (m.group(2) or "").split(",")):
                assert extra in extras, f"no extra [{extra}] in {folder}/pyproject.toml"
            i += 2
        elif a in ("--index-url", "--extra-index-url"):
            assert re.match(r"https://", args[i + 1]), a
            i += 2
        else:
            assert not a.startswith("-") and a in deps, f"pip install {a}: not one of arl's dependencies"
            i += 1


def check_pytest(args: list[str]) -> None:
    markers = {m.split(":")[0] for m in _pyproject(ROOT)["tool"]["pytest"]["ini_options"]["markers"]}
    i = 0
    while i < len(args):
        a = args[i]
        if a == "-m":
            names = set(re.findall(r"\w+", args[i + 1])) - {"not", "and", "or"}
            assert names <= markers, f"pytest -m {args[i + 1]}: unregistered markers {names - markers}"
            i += 2
        elif a == "--pyargs":
            import importlib.util

            assert importlib.util.find_spec(args[i + 1]), f"pytest --pyargs {args[i + 1]}: no such package"
            i += 2
        elif a.startswith("--arl-select="):
            i += 1
        else:
            assert (ROOT / a).exists(), f"pytest {a}: no such path"
            i += 1


def check_stage_command(script: str, args: list[str], tmp_path: Path) -> None:
    """The overrides composed with the real config and put through the stage's checks; a
    sweep (``-m``) is checked for each value of each swept key."""
    import arl.cli.app  # noqa: F401  (arl's handling of misspelt keys, as under the console script)
    from hydra.core.override_parser.overrides_parser import OverridesParser

    from arl.testing.compose import check_stage, stage_config

    stage = STAGE_OF_SCRIPT[script]
    overrides = [a for a in args if a != "-m" and not a.startswith(("hydra/", "hydra."))]
    parsed = OverridesParser.create().parse_overrides(overrides)
    variants = [[]]
    for n, o in enumerate(parsed):
        if o.is_sweep_override():
            values = list(o.sweep_string_iterator())
            variants = [v + [f"{o.get_key_element()}={values[0]}"] for v in variants] + \
                       [variants[0] + [f"{o.get_key_element()}={x}"] for x in values[1:]]
        else:
            variants = [v + [overrides[n]] for v in variants]
    for variant in variants:
        check_stage(stage, stage_config(stage, tmp_path / "run", *variant))
    assert not (tmp_path / "run").exists(), "a check wrote a run folder"


def check_command(words: list[str], tmp_path: Path) -> None:
    program, args = words[0], words[1:]
    if program in STAGE_OF_SCRIPT:
        check_stage_command(program, args, tmp_path)
    elif program == "arl":
        from arl.cli.main import parser

        with contextlib.redirect_stderr(io.StringIO()) as err:
            try:
                parser().parse_args(args)
            except SystemExit as exc:
                pytest.fail(f"arl {' '.join(args)}: {err.getvalue().strip()} ({exc})")
    elif program == "pip":
        check_pip(args)
    elif program == "pytest":
        check_pytest(args)
    elif program == "python" and args[:1] != ["-m"]:
        assert (ROOT / args[0]).is_file(), f"python {args[0]}: no such script"
    elif program in ("bash",) or program.startswith(("tools/", ".ci/")):
        script = ROOT / (args[0] if program == "bash" else program)
        assert script.is_file() and (program == "bash" or os.access(script, os.X_OK)), f"{script}: no such script"
    elif re.fullmatch(r"python3\.\d+", program):
        lowest = re.search(r">=\s*3\.(\d+)", _pyproject(ROOT)["project"]["requires-python"]).group(1)
        assert int(program.split(".")[1]) >= int(lowest), f"{program} is below requires-python"
        assert args[:2] == ["-m", "venv"], args
    elif program in (".", "source"):
        assert args == [".venv/bin/activate"], args
    elif program == "ruff":
        assert args == ["check", "."] and "ruff" in _pyproject(ROOT)["tool"]
    else:
        pytest.fail(f"a {program} command: the docs test knows no check for it")


@pytest.mark.parametrize("block", of_kind("check"))
def test_check_commands(block, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for words in commands(block.text):
        check_command(words, tmp_path)


# -- run: commands and snippets run for real ------------------------------------------------

def matches(expected: str, actual: str) -> bool:
    """``expected``'s lines against ``actual``'s: a line ``...`` matches any lines, and
    ``...`` inside a line any characters; trailing blanks are ignored."""
    pattern = []
    for line in expected.rstrip("\n").split("\n"):
        if line.strip() == "...":
            pattern.append(r"(?:.*\n)*?")
        else:
            pattern.append(".*?".join(map(re.escape, line.rstrip().split("..."))) + r"[ \t]*\n")
    text = "\n".join(x.rstrip() for x in actual.rstrip("\n").split("\n")) + "\n"
    return re.fullmatch("".join(pattern), text) is not None


def console_steps(text: str) -> list[tuple[str, str]]:
    """(command, expected output) of each ``$ `` line of a console block."""
    steps = []
    for line in text.split("\n"):
        if line.startswith("$ "):
            steps.append([line[2:], []])
        else:
            steps[-1][1].append(line)
    return [(c, "\n".join(out)) for c, out in steps]


def run_shell(command: str, cwd: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "SDL_VIDEODRIVER": "offscreen", "WANDB_MODE": "offline"}
    return subprocess.run(command, shell=True, cwd=cwd, env=env, capture_output=True, text=True, timeout=600)


@pytest.mark.cli
@pytest.mark.parametrize("block", of_kind("run"))
def test_run_snippets(block, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    if block.lang == "pycon":
        test = doctest.DocTestParser().get_doctest(block.text, {}, block.id, str(block.page), block.line)
        runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
        out = io.StringIO()
        runner.run(test, out=out.write)
        assert runner.failures == 0, out.getvalue()
    elif block.lang == "console":
        for command, expected in console_steps(block.text):
            proc = run_shell(command, tmp_path)
            actual = proc.stdout + proc.stderr
            assert matches(expected, actual), f"{block.id}: `{command}` printed:\n{actual}\nthe page shows:\n{expected}"
    else:
        pytest.fail(f"{block.id}: a run block is console or pycon, not {block.lang!r}")


FLAGS = ("slow", "table")


def output_marker(block: Block) -> tuple[set, str]:
    """The flags (``slow``, ``table``) and the command of an output marker."""
    words = block.arg.split(" ")
    flags = set()
    while words and words[0] in FLAGS:
        flags.add(words.pop(0))
    return flags, " ".join(words)


def output_blocks(slow: bool) -> list:
    return [pytest.param(b, id=b.id) for b in ALL if b.kind == "output" and ("slow" in output_marker(b)[0]) == slow]


def line_pattern(want: str, table: bool) -> re.Pattern:
    """A shown line as a pattern: ``...`` matches anything; with ``table``, a table row's
    cells after the first match any values (the columns and row labels are checked, not
    numbers that vary from machine to machine)."""
    if table and want.startswith("| ") and not set(want) <= set("|-"):
        cells = [c.strip() for c in want.strip("|").split("|")]
        if not cells[0].startswith("pre-training"):
            return re.compile(r"^\| " + re.escape(cells[0]) + r" \|" + r"[^|]*\|" * (len(cells) - 1) + "$")
    return re.compile(".*?".join(map(re.escape, want.rstrip().split("..."))))


def check_output(block: Block, cwd: Path) -> None:
    flags, command = output_marker(block)
    proc = run_shell(command, cwd)
    assert proc.returncode == 0, f"{command} failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    lines = (proc.stdout + proc.stderr).split("\n")
    at = 0
    for want in filter(None, block.text.split("\n")):
        if want.strip() == "...":
            continue
        rx = line_pattern(want, "table" in flags)
        while at < len(lines) and not rx.search(lines[at]):
            at += 1
        assert at < len(lines), f"{block.id}: `{want}` is not in the output of {command} (in order):\n" + \
            "\n".join(lines[-60:])
        at += 1


@pytest.mark.cli
@pytest.mark.parametrize("block", output_blocks(slow=False))
def test_outputs(block, tmp_path):
    check_output(block, tmp_path)


@pytest.mark.cli
@pytest.mark.slow
@pytest.mark.parametrize("block", output_blocks(slow=True))
def test_slow_outputs(block, tmp_path):
    check_output(block, tmp_path)
