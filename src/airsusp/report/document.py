"""A small document model rendered to Markdown and to self-contained HTML.

The report is built once as a list of blocks and rendered twice, so
``report.md`` and ``report.html`` always say the same thing. Inline markup
in text: ``**bold**``, ``*italic*``, ```code``` and links ``[text](#anchor)`` to
a heading's anchor.
"""

from __future__ import annotations

import base64
import html
import re
from dataclasses import dataclass, field

__all__ = ["Bullets", "Document", "Figure", "Heading", "Paragraph", "Preformatted", "Quote",
           "Table", "render_html", "render_markdown"]


@dataclass(frozen=True)
class Heading:
    """A section heading (level 1-4), optionally with an anchor that links can name."""

    text: str
    level: int = 2
    anchor: str = ""


@dataclass(frozen=True)
class Preformatted:
    """Lines shown as they are, in a fixed-width font (equations)."""

    lines: tuple[str, ...]


@dataclass(frozen=True)
class Paragraph:
    """A paragraph of text."""

    text: str


@dataclass(frozen=True)
class Quote:
    """A quotation from the paper."""

    text: str


@dataclass(frozen=True)
class Bullets:
    """A bulleted list."""

    items: tuple[str, ...]


@dataclass(frozen=True)
class Table:
    """A table with a header row."""

    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]


@dataclass(frozen=True)
class Figure:
    """A figure: the PNG bytes (embedded in HTML) and the file name (linked in Markdown)."""

    file_name: str
    caption: str
    png: bytes = field(repr=False)


@dataclass
class Document:
    """An ordered list of blocks with a title."""

    title: str
    blocks: list = field(default_factory=list)

    def add(self, *blocks) -> None:
        """Append blocks."""
        self.blocks.extend(blocks)


_VERDICT_CLASS = {"confirmed": "ok", "contradicted": "bad", "partly": "mid",
                  "not evaluated": "na"}


_LINK = re.compile(r"\[([^\]]+)\]\(#([A-Za-z0-9_-]+)\)")


def _inline_html(text: str) -> str:
    escaped = html.escape(text, quote=False)
    escaped = _LINK.sub(r'<a href="#\2">\1</a>', escaped)
    escaped = re.sub(r"`([^`]+)`", r"<code>\1</code>", escaped)
    escaped = re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", escaped)
    escaped = re.sub(r"(?<![*\w])\*([^*\n]+)\*(?![*\w])", r"<em>\1</em>", escaped)
    for verdict, css in _VERDICT_CLASS.items():
        escaped = escaped.replace(f"<strong>{verdict}</strong>",
                                  f'<strong class="{css}">{verdict}</strong>')
    return escaped


def _cell_markdown(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def render_markdown(document: Document) -> str:
    """Markdown text of the document (figures linked by file name)."""
    out = [f"# {document.title}", ""]
    for block in document.blocks:
        if isinstance(block, Heading):
            if block.anchor:
                out += [f'<a id="{block.anchor}"></a>', ""]
            out += ["#" * block.level + " " + block.text, ""]
        elif isinstance(block, Preformatted):
            out += ["```", *block.lines, "```", ""]
        elif isinstance(block, Paragraph):
            out += [block.text, ""]
        elif isinstance(block, Quote):
            out += ["> " + block.text, ""]
        elif isinstance(block, Bullets):
            out += [f"- {item}" for item in block.items] + [""]
        elif isinstance(block, Table):
            out.append("| " + " | ".join(_cell_markdown(h) for h in block.header) + " |")
            out.append("|" + "|".join("---" for _ in block.header) + "|")
            out += ["| " + " | ".join(_cell_markdown(c) for c in row) + " |"
                    for row in block.rows]
            out.append("")
        elif isinstance(block, Figure):
            alt = block.file_name.rsplit(".", 1)[0]
            out += [f"![{alt}]({block.file_name})", "", f"*{block.caption}*", ""]
    return "\n".join(out).rstrip() + "\n"


_STYLE = """
body { font-family: -apple-system, Segoe UI, Helvetica, Arial, sans-serif; max-width: 62em;
       margin: 2em auto; padding: 0 1em; line-height: 1.45; color: #222; }
h1, h2, h3 { line-height: 1.2; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; }
table { border-collapse: collapse; margin: .8em 0; font-size: .92em; }
th, td { border: 1px solid #ccc; padding: .25em .6em; text-align: left; vertical-align: top; }
th { background: #f3f3f3; }
blockquote { border-left: 4px solid #bbb; margin: .6em 0; padding: .2em 1em; color: #444;
             font-style: italic; }
code { background: #f4f4f4; padding: 0 .25em; border-radius: 3px; font-size: .92em; }
pre { background: #f7f7f7; padding: .6em 1em; overflow-x: auto; font-size: .88em; }
figure { margin: 1em 0; } figure img { max-width: 100%; } figcaption { font-style: italic; }
.ok { color: #17692b; } .bad { color: #b3141b; } .mid { color: #a65c00; } .na { color: #666; }
"""


def render_html(document: Document) -> str:
    """Self-contained HTML: CSS inline, figures embedded as base64 PNG data URIs."""
    out = ["<!DOCTYPE html>", '<html lang="en">', "<head>", '<meta charset="utf-8">',
           f"<title>{html.escape(document.title)}</title>", f"<style>{_STYLE}</style>",
           "</head>", "<body>", f"<h1>{html.escape(document.title)}</h1>"]
    for block in document.blocks:
        if isinstance(block, Heading):
            level = min(max(block.level, 1), 6)
            anchor = f' id="{html.escape(block.anchor)}"' if block.anchor else ""
            out.append(f"<h{level}{anchor}>{_inline_html(block.text)}</h{level}>")
        elif isinstance(block, Preformatted):
            out.append("<pre>" + html.escape("\n".join(block.lines), quote=False) + "</pre>")
        elif isinstance(block, Paragraph):
            out.append(f"<p>{_inline_html(block.text)}</p>")
        elif isinstance(block, Quote):
            out.append(f"<blockquote>{_inline_html(block.text)}</blockquote>")
        elif isinstance(block, Bullets):
            out.append("<ul>" + "".join(f"<li>{_inline_html(i)}</li>" for i in block.items)
                       + "</ul>")
        elif isinstance(block, Table):
            head = "".join(f"<th>{_inline_html(h)}</th>" for h in block.header)
            body = "".join("<tr>" + "".join(f"<td>{_inline_html(c)}</td>" for c in row)
                           + "</tr>" for row in block.rows)
            out.append(f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>")
        elif isinstance(block, Figure):
            data = base64.b64encode(block.png).decode("ascii")
            caption = _inline_html(block.caption)
            alt = html.escape(block.file_name.rsplit(".", 1)[0])
            out.append(f'<figure><img alt="{alt}" '
                       f'src="data:image/png;base64,{data}"><figcaption>{caption}'
                       "</figcaption></figure>")
    out += ["</body>", "</html>"]
    return "\n".join(out) + "\n"
