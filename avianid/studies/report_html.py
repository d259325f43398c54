"""REPORT.html: the reproduction as one self-contained page (opens offline).

The statement table of REPORT.md, every figure inline (PNG as a data: URI) and links to
the HTML replays next to it (each replay is itself self-contained; embedding three WebGL
scenes in one page would make it slow to open).
"""

from __future__ import annotations

import base64
import html
from pathlib import Path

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


def report_html(rows, *, root: str | Path, figures: list[str], replays: list[str],
                timings_s: dict[str, float] | None = None,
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
    n = {k: sum(r.agrees is k for r in rows) for k in (True, False, None)}
    out.append(f"<p>{n[True]} statements agree, {n[False]} do not, {n[None]} not checkable "
               f"here (of {len(rows)}).</p>")
    section = None
    for r in rows:
        if r.section != section:
            if section is not None:
                out.append("</table>")
            section = r.section
            out.append(f"<h2>{esc(str(section))}</h2><table><tr><th>statement</th>"
                       "<th>paper</th><th>avianid</th><th>agrees</th><th>criterion</th></tr>")
        text, cls = _MARK[r.agrees]
        out.append(f"<tr><td>{esc(str(r.statement))}</td><td>{esc(str(r.paper))}</td>"
                   f"<td>{esc(str(r.toolkit))}</td><td class='{cls}'>{text}</td>"
                   f"<td>{esc(str(r.criterion))}</td></tr>")
    if section is not None:
        out.append("</table>")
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
                      timings_s: dict[str, float] | None = None) -> Path:
    """Write ``stage/REPORT.html`` from the reproduction's rows and its written ``files``
    (relative paths: ``*.png`` become inline figures, ``replays/*.html`` links)."""
    stage = Path(stage)
    figures = [f for f in files if f.endswith(".png")]
    replays = [f for f in files if f.startswith("replays/") and f.endswith(".html")]
    path = stage / "REPORT.html"
    path.write_text(report_html(rows, root=stage, figures=figures, replays=replays,
                                timings_s=timings_s), encoding="utf-8")
    return path


__all__ = ["report_html", "write_report_html"]
