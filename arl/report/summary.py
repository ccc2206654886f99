"""One HTML page of an experiment folder: its tables, loss curves, attention maps and a
driving clip or two, where the folder has them (``arl summary EXPERIMENT_DIR --open``).

What is shown is what arl-experiment and the stages wrote into the folder:

- every table of ``report/`` (arl-report's markdown, legend and notes with it);
- the pre-training loss curves (``report/*_loss*.png``, arl-report kind=loss);
- attention maps (``arl attention --out EXPERIMENT_DIR/attention.png``: any ``*attention*.png``);
- any other figure (``*.png``) in the folder;
- driving clips (``*.gif``, arl-drive with ``video=true``), the first of each drive run
  folder, at most ``MAX_CLIPS``.

Links are relative to the page (it sits in the experiment folder), so the folder can be
moved or copied whole. A small script at the page's end counts the pictures that loaded
(``#images-loaded``), which the test reads from a headless browser's DOM.
"""

from __future__ import annotations

import html
import json
import os
import re
from pathlib import Path

MAX_CLIPS = 4
MAX_FIGURES = 12


def _inline(text: str) -> str:
    """A markdown line's inline marks (bold, underline, code) as HTML, the rest escaped."""
    text = html.escape(text, quote=False)
    text = text.replace("&lt;u&gt;", "<u>").replace("&lt;/u&gt;", "</u>")
    text = re.sub(r"\*\*(.+?)\*\*", r"<strong>\1</strong>", text)
    return re.sub(r"`([^`]+)`", r"<code>\1</code>", text)


def markdown_html(md: str) -> str:
    """arl-report's markdown (titles, tables, legend paragraphs) as HTML: enough for
    the tables arl writes, not a general markdown renderer."""
    out, table = [], []

    def flush():
        if not table:
            return
        head, *body = [[c.strip() for c in line.strip().strip("|").split("|")] for line in table
                       if not set(line.strip()) <= set("|-: ")]
        out.append("<table>\n<thead><tr>" + "".join(f"<th>{_inline(c)}</th>" for c in head) + "</tr></thead>\n<tbody>\n"
                   + "".join("<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in row) + "</tr>\n" for row in body)
                   + "</tbody>\n</table>")
        table.clear()

    for line in md.splitlines():
        if line.startswith("|"):
            table.append(line)
            continue
        flush()
        if line.strip():
            cls = ' class="legend"' if line.startswith("Legend:") else ""
            out.append(f"<p{cls}>{_inline(line)}</p>")
    flush()
    return "\n".join(out)


def _rel(path: Path, root: Path) -> str:
    return Path(os.path.relpath(path, root)).as_posix()


def contents(exp: Path) -> dict[str, list[Path]]:
    """The folder's tables, loss curves, attention maps, other figures and clips."""
    exp = Path(exp)
    report = exp / "report"
    tables = sorted(report.glob("*.md")) if report.is_dir() else []
    pngs = sorted(p for p in exp.rglob("*.png") if p.is_file())
    loss = [p for p in pngs if p.parent == report and "_loss" in p.stem]
    attention = [p for p in pngs if "attention" in p.stem and p not in loss]
    figures = [p for p in pngs if p not in loss and p not in attention][:MAX_FIGURES]
    clips, seen = [], set()
    for gif in sorted(exp.rglob("*.gif")):
        run = gif.parent.parent if gif.parent.name == "videos" else gif.parent
        if run not in seen and len(clips) < MAX_CLIPS:
            seen.add(run)
            clips.append(gif)
    return {"tables": tables, "loss": loss, "attention": attention, "figures": figures, "clips": clips}


STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1200px; padding: 0 1em; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: right; }
th:first-child, td:first-child { text-align: left; }
thead { background: #f0f0f0; }
p.legend { font-size: 0.85em; color: #444; max-width: 70em; }
figure { display: inline-block; margin: 0.5em 1em 0.5em 0; vertical-align: top; }
figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.8em; color: #555; }
section { margin-bottom: 2em; }
"""

#: counts the pictures that loaded into #images-loaded (what a headless browser's DOM shows)
SCRIPT = """
window.addEventListener("load", function () {
  var imgs = Array.prototype.slice.call(document.images);
  var ok = imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length;
  var el = document.getElementById("images-loaded");
  el.setAttribute("data-loaded", ok);
  el.setAttribute("data-total", imgs.length);
  el.textContent = ok + " of " + imgs.length + " pictures loaded";
});
"""


def _figures(paths: list[Path], root: Path) -> str:
    return "\n".join(f'<figure><img src="{html.escape(_rel(p, root))}" alt="{html.escape(p.name)}">'
                     f"<figcaption>{html.escape(_rel(p, root))}</figcaption></figure>" for p in paths)


def _about(exp: Path) -> str:
    """A line from summary.json (arl-experiment's): the time the stages took."""
    path = exp / "summary.json"
    try:
        summary = json.loads(path.read_text())
    except (OSError, ValueError):
        return ""
    seconds = summary.get("seconds")
    stages = summary.get("stage_seconds") or {}
    if not isinstance(seconds, (int, float)):
        return ""
    return (f"<p>{len(stages)} stages, {seconds / 60:.0f} min over all invocations "
            f"(<code>summary.json</code>).</p>")


def page(exp: Path) -> str:
    exp = Path(exp)
    found = contents(exp)
    parts = [f"<h1>{html.escape(exp.resolve().name)}</h1>", _about(exp)]
    tables = "".join(f"<section><h3>{html.escape(p.name)}</h3>\n{markdown_html(p.read_text())}</section>\n"
                     for p in found["tables"])
    sections = [("Tables", tables),
                ("Pre-training loss curves", _figures(found["loss"], exp)),
                ("Attention maps", _figures(found["attention"], exp)),
                ("Other figures", _figures(found["figures"], exp)),
                ("Driving clips", _figures(found["clips"], exp))]
    for name, body in sections:
        if body:
            parts.append(f'<section id="{name.split()[0].lower()}"><h2>{name}</h2>\n{body}\n</section>')
    if not any(found.values()):
        parts.append("<p>Nothing to show yet: no report tables, figures or clips in this folder.</p>")
    parts.append('<p id="images-loaded" data-loaded="" data-total=""></p>')
    return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>{html.escape(exp.resolve().name)}: arl summary</title>\n<style>{STYLE}</style>\n</head>\n<body>\n"
            + "\n".join(p for p in parts if p) + f"\n<script>{SCRIPT}</script>\n</body>\n</html>\n")


def write(exp, open_it: bool = False) -> Path:
    """Write ``EXP/summary.html`` (its links relative to the folder) and, with
    ``open_it``, open it in the default browser."""
    exp = Path(exp)
    if not exp.is_dir():
        raise FileNotFoundError(f"{exp}: no such experiment folder")
    if not ((exp / "config.yaml").is_file() or (exp / "report").is_dir()):
        raise FileNotFoundError(f"{exp}: not an arl-experiment folder (no config.yaml, no report/)")
    out = exp / "summary.html"
    out.write_text(page(exp))
    if open_it:
        import webbrowser

        if not webbrowser.open(out.resolve().as_uri()):
            print(f"no browser to open it with here: open {out.resolve().as_uri()}")
    return out
