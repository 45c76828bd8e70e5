"""A small document model for the reproduction report, written as HTML and Markdown.

A report is a list of :class:`Section`; a section holds blocks: paragraphs (``str``),
:class:`Table`, :class:`Figure` and :class:`Equation`. The HTML is one self-contained file
(figures embedded as data URIs, no external references); the Markdown refers to the PNG
files beside it.
"""

from __future__ import annotations

import base64
import html
import re
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["Section", "Table", "Figure", "Equation", "write_html", "write_markdown"]


@dataclass
class Table:
    """A table of already formatted cells."""

    caption: str
    header: list[str]
    rows: list[list[str]]
    note: str = ""


@dataclass
class Figure:
    """A figure file (relative to the report directory) with its caption."""

    path: str
    caption: str


@dataclass
class Equation:
    """A displayed formula, as plain text (monospace)."""

    text: str


@dataclass
class Section:
    title: str
    blocks: list = field(default_factory=list)
    anchor: str = ""

    def __post_init__(self) -> None:
        if not self.anchor:
            self.anchor = re.sub(r"[^a-z0-9]+", "-", self.title.lower()).strip("-")

    def add(self, *blocks) -> "Section":
        self.blocks.extend(blocks)
        return self


_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;max-width:60rem;margin:2rem auto;
padding:0 1rem;color:#111827;line-height:1.5}
h1{font-size:1.6rem}h2{font-size:1.25rem;border-bottom:1px solid #e5e7eb;padding-bottom:.2rem;margin-top:2.2rem}
table{border-collapse:collapse;margin:1rem 0;font-size:.9rem}
th,td{border:1px solid #d1d5db;padding:.25rem .5rem;text-align:left;vertical-align:top}
th{background:#f3f4f6}td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
caption{caption-side:top;text-align:left;font-weight:600;padding-bottom:.3rem}
figure{margin:1.2rem 0}figure img{max-width:100%}figcaption{font-size:.9rem;color:#374151}
pre{background:#f9fafb;border:1px solid #e5e7eb;padding:.6rem;overflow-x:auto;font-size:.85rem}
.note{font-size:.85rem;color:#4b5563}nav ul{columns:2;list-style:none;padding-left:0}
"""


def _inline(text: str) -> str:
    """Escape text; `code` and **bold** are the only inline markup."""
    out = html.escape(text)
    out = re.sub(r"`([^`]+)`", r"<code>\1</code>", out)
    out = re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", out)
    return out


_NUMBER = re.compile(r"[-+−]?(\d[\d,]*\.?\d*|\.\d+)([eE][-+]?\d+)?\s*%?|[-–]")


def _html_cell(value) -> str:
    """A table cell; numbers are right-aligned, text is left-aligned."""
    text = str(value)
    css = ' class="num"' if _NUMBER.fullmatch(text.strip()) else ""
    return f"<td{css}>{_inline(text)}</td>"


def _html_block(block, base: Path) -> str:
    if isinstance(block, str):
        if block.startswith("- "):
            items = [line[2:] for line in block.splitlines() if line.startswith("- ")]
            return "<ul>" + "".join(f"<li>{_inline(i)}</li>" for i in items) + "</ul>"
        return f"<p>{_inline(block)}</p>"
    if isinstance(block, Equation):
        return f"<pre>{html.escape(block.text)}</pre>"
    if isinstance(block, Table):
        head = "".join(f"<th>{_inline(h)}</th>" for h in block.header)
        body = "".join("<tr>" + "".join(_html_cell(c) for c in row) + "</tr>"
                       for row in block.rows)
        note = f'<p class="note">{_inline(block.note)}</p>' if block.note else ""
        return (f"<table><caption>{_inline(block.caption)}</caption><thead><tr>{head}</tr></thead>"
                f"<tbody>{body}</tbody></table>{note}")
    if isinstance(block, Figure):
        data = base64.b64encode((base / block.path).read_bytes()).decode("ascii")
        return (f'<figure><img alt="{html.escape(block.caption)}" src="data:image/png;base64,{data}">'
                f"<figcaption>{_inline(block.caption)}</figcaption></figure>")
    raise TypeError(f"unknown block {type(block).__name__}")


def write_html(path: Path, title: str, sections: list[Section], *, intro: str = "") -> Path:
    """Write one self-contained HTML file (figures embedded) and return its path."""
    base = path.parent
    toc = "".join(f'<li><a href="#{s.anchor}">{_inline(s.title)}</a></li>' for s in sections)
    parts = [f"<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>{html.escape(title)}</title>",
             f"<style>{_CSS}</style></head><body><h1>{html.escape(title)}</h1>"]
    if intro:
        parts.append(f"<p>{_inline(intro)}</p>")
    parts.append(f"<nav><ul>{toc}</ul></nav>")
    for s in sections:
        parts.append(f'<section id="{s.anchor}"><h2>{_inline(s.title)}</h2>')
        parts.extend(_html_block(b, base) for b in s.blocks)
        parts.append("</section>")
    parts.append("</body></html>\n")
    path.write_text("\n".join(parts), encoding="utf-8")
    return path


def _md_cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _md_block(block) -> str:
    if isinstance(block, str):
        return block
    if isinstance(block, Equation):
        return "```\n" + block.text + "\n```"
    if isinstance(block, Table):
        lines = [f"**{block.caption}**", "",
                 "| " + " | ".join(_md_cell(h) for h in block.header) + " |",
                 "|" + "---|" * len(block.header)]
        lines += ["| " + " | ".join(_md_cell(c) for c in row) + " |" for row in block.rows]
        if block.note:
            lines += ["", f"*{block.note}*"]
        return "\n".join(lines)
    if isinstance(block, Figure):
        return f"![{block.caption}]({block.path})\n\n*{block.caption}*"
    raise TypeError(f"unknown block {type(block).__name__}")


def write_markdown(path: Path, title: str, sections: list[Section], *, intro: str = "") -> Path:
    """Write the Markdown twin of the report (figures referenced, not embedded)."""
    parts = [f"# {title}", ""]
    if intro:
        parts += [intro, ""]
    for s in sections:
        parts += [f"## {s.title}", ""]
        for b in s.blocks:
            parts += [_md_block(b), ""]
    path.write_text("\n".join(parts), encoding="utf-8")
    return path
