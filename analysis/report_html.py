"""The report's Markdown as a standalone HTML page, rendered by a maintained CommonMark parser.

Contract: ``markdown_to_html(text, title=None)`` renders ``text`` as CommonMark with GitHub's tables
(markdown-it-py: the report is mostly tables) and returns a complete document: ``<!DOCTYPE html>``, a
UTF-8 ``<meta charset>``, a ``<title>`` (the text of the first level-1 heading unless ``title`` is given),
a small embedded style (bordered, padded tables; images at most the page's width) and the body. Raw HTML
in ``text`` is not passed through: it is escaped and shown as text, as is every ``<`` and ``&`` (the
report writes paths such as ``results/benchmarks/<stage>/``, which a browser would otherwise take for a
tag). Links and image sources are kept as written: the page is written beside its Markdown file, so a
relative figure path resolves the same from both. Pure: text in, text out.
"""
from __future__ import annotations

import html

from markdown_it import MarkdownIt
from markdown_it.token import Token

#: CommonMark, raw HTML off, with the GFM table rule (a bar escaped as \| stays in its cell, code spans too)
_MARKDOWN = MarkdownIt("commonmark", {"html": False}).enable("table")

DEFAULT_TITLE = "ringshear report"

#: the page's style: readable width, bordered and padded tables, figures at most the page's width
STYLE = """\
body { font-family: system-ui, sans-serif; line-height: 1.4; max-width: 80em; margin: 1em auto; padding: 0 1em; }
table { border-collapse: collapse; margin: 0.5em 0 1em; }
th, td { border: 1px solid #999; padding: 2px 6px; text-align: left; vertical-align: top; }
th { background: #eee; }
img { width: 800px; max-width: 100%; height: auto; }
code { background: #f4f4f4; padding: 0 2px; }
"""


def _plain(inline: Token) -> str:
    """The text of an inline token without its markup (for the title)."""
    return "".join(t.content for t in inline.children or [] if t.type in ("text", "code_inline"))


def first_heading(tokens: list[Token]) -> str | None:
    """The plain text of the first level-1 heading of parsed ``tokens``, or None."""
    for i, tok in enumerate(tokens[:-1]):
        if tok.type == "heading_open" and tok.tag == "h1":
            return _plain(tokens[i + 1]) or None
    return None


def markdown_to_html(text: str, title: str | None = None) -> str:
    """``text`` (Markdown) as a standalone HTML document (module docstring)."""
    tokens = _MARKDOWN.parse(text)
    title = title or first_heading(tokens) or DEFAULT_TITLE
    body = _MARKDOWN.renderer.render(tokens, _MARKDOWN.options, {})
    return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
            f"<title>{html.escape(title, quote=False)}</title>\n<style>\n{STYLE}</style>\n</head>\n<body>\n"
            f"{body}</body>\n</html>\n")


__all__ = ["DEFAULT_TITLE", "STYLE", "first_heading", "markdown_to_html"]
