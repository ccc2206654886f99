"""`arl summary`: one HTML page of an experiment folder, checked in a real headless
browser (chromium): its tables are in the rendered DOM and its pictures loaded."""

from __future__ import annotations

import re
import shutil
import subprocess

import pytest
from PIL import Image

from arl.cli.main import main
from arl.report.summary import contents, markdown_html, write
from arl.report.table import Column, Row, to_markdown

BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable", "chrome")


def _experiment(root):
    """An experiment folder as arl-experiment lays it out, with what the stages draw:
    a report table and its loss curves, an attention sheet, two drive runs' clips."""
    exp = root / "quickstart_mini"
    (exp / "report").mkdir(parents=True)
    rows = [Row("No pre-training", {"f1": [0.38]}), Row("Behaviour Cloning", {"f1": [0.48]})]
    (exp / "report" / "quickstart_mini.md").write_text(
        to_markdown(rows, [Column("f1", "hp", "F1", True, 100.0, 0)], "Quick start"))
    (exp / "report" / "report.log").write_text("not a table")
    Image.new("RGB", (64, 32), "white").save(exp / "report" / "quickstart_mini_loss.png")
    Image.new("RGB", (48, 48), "gray").save(exp / "attention.png")
    for run in ("bc", "none"):
        videos = exp / "drive" / run / "town01_train" / "videos"
        videos.mkdir(parents=True)
        frames = [Image.new("RGB", (40, 20), c) for c in ("red", "blue")]
        for k in range(2):  # the first clip of each run folder is shown
            frames[0].save(videos / f"town01_empty_train_r0{k}_k0_success.gif", save_all=True,
                           append_images=frames[1:], duration=100, loop=0)
    return exp


def test_the_page_links_every_table_and_picture_relatively(tmp_path):
    exp = _experiment(tmp_path)
    found = contents(exp)
    assert [p.name for p in found["tables"]] == ["quickstart_mini.md"]
    assert [p.name for p in found["loss"]] == ["quickstart_mini_loss.png"]
    assert [p.name for p in found["attention"]] == ["attention.png"]
    assert len(found["clips"]) == 2 and not found["figures"]
    page = write(exp).read_text()
    for src in ("report/quickstart_mini_loss.png", "attention.png",
                "drive/bc/town01_train/videos/town01_empty_train_r00_k0_success.gif"):
        assert f'src="{src}"' in page
    assert str(tmp_path) not in page  # relative links: the folder can move
    assert "<td><strong>48</strong></td>" in page and 'class="legend"' in page


def test_markdown_tables_become_html_tables():
    html = markdown_html("**T**\n\n| a | b ↑ |\n|---|---|\n| x & y | <u>1</u> |\n\nLegend: `runs`: 1")
    assert "<p><strong>T</strong></p>" in html and "<th>b ↑</th>" in html
    assert "<td>x &amp; y</td><td><u>1</u></td>" in html
    assert '<p class="legend">Legend: <code>runs</code>: 1</p>' in html


def test_the_command_writes_the_page(tmp_path, capsys):
    exp = _experiment(tmp_path)
    main(["summary", str(exp)])
    assert (exp / "summary.html").exists() and "wrote" in capsys.readouterr().out


def _browser() -> str | None:
    return next((b for b in map(shutil.which, BROWSERS) if b), None)


def rendered(page, tmp_path) -> str:
    """The DOM after load, as a headless chromium renders it (its scripts run)."""
    browser = _browser()
    proc = subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                           f"--user-data-dir={tmp_path / 'profile'}", "--virtual-time-budget=10000",
                           "--dump-dom", page.resolve().as_uri()],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return proc.stdout


@pytest.mark.skipif(_browser() is None, reason="no headless browser installed (chromium: apt-get install chromium; "
                                               ".ci/run installs it)")
def test_the_page_renders_in_a_headless_browser_with_its_tables_and_pictures(tmp_path):
    exp = _experiment(tmp_path)
    dom = rendered(write(exp), tmp_path)
    assert dom.count("<table>") == 1 and "<td>Behaviour Cloning</td>" in dom and "Legend: " in dom
    loaded = re.search(r'id="images-loaded" data-loaded="(\d+)" data-total="(\d+)"', dom)
    assert loaded and loaded.groups() == ("4", "4"), loaded and loaded.group(0)  # loss, attention, 2 clips
    # the count is the browser's: a picture that is gone does not load
    (exp / "attention.png").unlink()
    loaded = re.search(r'data-loaded="(\d+)" data-total="(\d+)"', rendered(exp / "summary.html", tmp_path))
    assert loaded.groups() == ("3", "4")


def test_a_folder_that_is_no_experiment_is_refused_and_left_as_it_was(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"^.*: not an arl-experiment folder \(no config.yaml, no report/\)$"):
        write(tmp_path)
    assert list(tmp_path.iterdir()) == []
