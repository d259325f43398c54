"""REPORT.html: the reproduction as one self-contained page (opens offline).

The statement table of REPORT.md, every figure inline (PNG as a data: URI) and links to
the HTML replays next to it (each replay is itself self-contained; embedding three WebGL
scenes in one page would make it slow to open).
"""

from __future__ import annotations

import base64
import html
from pathlib import Path

from .report_rows import verdict_summary

_MARK = {True: ("yes", "ok"), False: ("no", "bad"), None: ("n/a", "na")}

_STYLE = """
body { font-family: sans-serif; margin: 2em auto; max-width: 1100px; color: #222; }
table { border-collapse: collapse; width: 100%; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 4px 6px; vertical-align: top; }
th { background: #eee; } td.ok { background: #d9f2d9; } td.bad { background: #f6d2d2; }
td.na { background: #eee; } figure { display: inline-block; margin: 0.5em; }
figure img { max-width: 520px; border: 1px solid #ddd; }
.note { background: #fff4d6; padding: 0.6em; border: 1px solid #e6c96a; }
"""


def _markdown_html(lines: list[str]) -> list[str]:
    """HTML of the report's plain markdown blocks: '## ' headings, '|' tables (the row under
    the header, '|---|', dropped), paragraphs."""
    esc = html.escape
    out: list[str] = []
    table = False
    for line in lines:
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if all(set(c) <= set("-:") and c for c in cells):
                continue
            if not table:
                out.append("<table>")
                table = True
                out.append("<tr>" + "".join(f"<th>{esc(c)}</th>" for c in cells) + "</tr>")
                continue
            out.append("<tr>" + "".join(f"<td>{esc(c)}</td>" for c in cells) + "</tr>")
            continue
        if table:
            out.append("</table>")
            table = False
        if line.startswith("## "):
            out.append(f"<h2>{esc(line[3:])}</h2>")
        elif line.strip():
            out.append(f"<p>{esc(line)}</p>")
    if table:
        out.append("</table>")
    return out


def report_html(rows, *, root: str | Path, figures: list[str], replays: list[str],
                timings_s: dict[str, float] | None = None, extra_markdown: list[str] = (),
                title: str = "avianid reproduction of Parslew, Sivalingam & Crowther (2018)"
                ) -> str:
    """The page.  ``rows``: objects with ``section, statement, paper, toolkit, agrees,
    criterion`` (:class:`avianid.studies.reproduce.Row`); ``figures`` / ``replays``: paths
    relative to ``root`` (PNG figures are read and inlined; replays are linked)."""
    root = Path(root)
    esc = html.escape
    out = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{esc(title)}</title>",
           f"<style>{_STYLE}</style></head><body><h1>{esc(title)}</h1>",
           "<p class='note'><b>The bundled kinematics are reconstructions, not measurements.</b>"
           " Rows on those trials test the toolkit's mechanics with such kinematics; they do "
           "not validate the reconstructions as the birds' motion.</p>"]
    out.append("<p>Rows marked <i>fitted</i> state what the reconstructions were built to meet "
               "(their files' <code>target_*</code> keys): their agreement shows the fit held "
               "under the toolkit's mechanics, not an independent confirmation.</p>")
    out.append(f"<p>{esc(verdict_summary(rows))}.</p>")
    section = None
    for r in rows:
        if r.section != section:
            if section is not None:
                out.append("</table>")
            section = r.section
            out.append(f"<h2>{esc(str(section))}</h2><table><tr><th>statement</th>"
                       "<th>paper</th><th>avianid</th><th>agrees</th><th>criterion</th>"
                       "<th>cause</th></tr>")
        text, cls = _MARK[r.agrees]
        fitted = " <i>fitted</i>" if getattr(r, "fitted", False) else ""
        out.append(f"<tr><td>{esc(str(r.statement))}</td><td>{esc(str(r.paper))}</td>"
                   f"<td>{esc(str(r.toolkit))}</td><td class='{cls}'>{text}{fitted}</td>"
                   f"<td>{esc(str(r.criterion))}</td><td>{esc(str(getattr(r, 'cause', '')))}</td></tr>")
    if section is not None:
        out.append("</table>")
    out += _markdown_html(list(extra_markdown))
    out.append("<h2>Figures</h2>")
    for rel in figures:
        data = base64.b64encode((root / rel).read_bytes()).decode("ascii")
        out.append(f"<figure><img alt='{esc(rel)}' src='data:image/png;base64,{data}'>"
                   f"<figcaption>{esc(rel)}</figcaption></figure>")
    out.append("<h2>Replays</h2><ul>")
    out += [f"<li><a href='{esc(rel)}'>{esc(rel)}</a> (meshcat, opens offline)</li>"
            for rel in replays]
    out.append("</ul>")
    if timings_s:
        out.append("<h2>Timings</h2><ul>")
        out += [f"<li>{esc(k)}: {v:.1f} s</li>" for k, v in timings_s.items()]
        out.append("</ul>")
    out.append("</body></html>\n")
    return "\n".join(out)


def write_report_html(stage: str | Path, rows, files: list[str],
                      timings_s: dict[str, float] | None = None,
                      extra_markdown: list[str] = ()) -> Path:
    """Write ``stage/REPORT.html`` from the reproduction's rows and its written ``files``
    (relative paths: ``*.png`` become inline figures, ``replays/*.html`` links);
    ``extra_markdown``: REPORT.md's further sections (the friction-law table), as lines."""
    stage = Path(stage)
    figures = [f for f in files if f.endswith(".png")]
    replays = [f for f in files if f.startswith("replays/") and f.endswith(".html")]
    path = stage / "REPORT.html"
    path.write_text(report_html(rows, root=stage, figures=figures, replays=replays,
                                timings_s=timings_s, extra_markdown=extra_markdown),
                    encoding="utf-8")
    return path


__all__ = ["report_html", "write_report_html"]
